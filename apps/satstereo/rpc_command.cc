// satstereo rpc {project, localize, fit, check}: the RPC camera model from the command line.

#include <vector>

#include "command.h"
#include "command_group.h"

namespace satstereo::cli {

std::unique_ptr<Command> MakeRpcCommand() {
  std::vector<std::unique_ptr<Command>> children;
  children.push_back(MakeRpcProjectCommand());
  children.push_back(MakeRpcLocalizeCommand());
  children.push_back(MakeRpcFitCommand());
  children.push_back(MakeRpcCheckCommand());
  return MakeCommandGroup("rpc", "RPC camera model: project, localize, fit a 3x4 projection, check",
                          std::move(children));
}

}  // namespace satstereo::cli
