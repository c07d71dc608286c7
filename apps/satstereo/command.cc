#include "command.h"

#include <utility>

namespace satstereo::cli {

LeafCommand::LeafCommand(std::string name, std::string description)
    : name_(std::move(name)), description_(std::move(description)) {}

CLI::App* LeafCommand::Register(CLI::App* app) {
  CLI::App* command = app->add_subcommand(name_, description_);
  AddOptions(command);
  AddCommonOptions(command, &common_);
  return command;
}

void LeafCommand::Run() {
  InstallStderrLog(common_.quiet);
  Execute();
}

}  // namespace satstereo::cli
