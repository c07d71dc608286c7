#include "command_group.h"

#include <utility>

namespace satstereo::cli {

namespace {

class CommandGroup : public Command {
 public:
  CommandGroup(std::string name, std::string description, std::vector<std::unique_ptr<Command>> children)
      : name_(std::move(name)), description_(std::move(description)), children_(std::move(children)) {}

  CLI::App* Register(CLI::App* app) override {
    CLI::App* command = app->add_subcommand(name_, description_);
    command->require_subcommand(1);
    for (auto& child : children_) registered_.emplace_back(child->Register(command), child.get());
    return command;
  }

  void Run() override {
    for (auto& [sub, child] : registered_) {
      if (sub->parsed()) child->Run();
    }
  }

 private:
  std::string name_, description_;
  std::vector<std::unique_ptr<Command>> children_;
  std::vector<std::pair<CLI::App*, Command*>> registered_;
};

}  // namespace

std::unique_ptr<Command> MakeCommandGroup(std::string name, std::string description,
                                          std::vector<std::unique_ptr<Command>> children) {
  return std::make_unique<CommandGroup>(std::move(name), std::move(description), std::move(children));
}

}  // namespace satstereo::cli
