// satstereo rpc {project, localize, fit, check}: the RPC camera model from the command line.

#include <vector>

#include "command.h"

namespace satstereo::cli {

namespace {

class RpcCommand : public Command {
 public:
  RpcCommand() {
    children_.push_back(MakeRpcProjectCommand());
    children_.push_back(MakeRpcLocalizeCommand());
    children_.push_back(MakeRpcFitCommand());
    children_.push_back(MakeRpcCheckCommand());
  }

  CLI::App* Register(CLI::App* app) override {
    CLI::App* command = app->add_subcommand("rpc", "RPC camera model: project, localize, fit a 3x4 projection, check");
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
  std::vector<std::unique_ptr<Command>> children_;
  std::vector<std::pair<CLI::App*, Command*>> registered_;
};

}  // namespace

std::unique_ptr<Command> MakeRpcCommand() { return std::make_unique<RpcCommand>(); }

}  // namespace satstereo::cli
