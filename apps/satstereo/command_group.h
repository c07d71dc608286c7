#pragma once

#include <memory>
#include <string>
#include <vector>

#include "command.h"

namespace satstereo::cli {

// A subcommand made of subcommands (`satstereo rpc project`, `satstereo eval dsm`): registers its
// children under its name and runs the one that was parsed.
std::unique_ptr<Command> MakeCommandGroup(std::string name, std::string description,
                                          std::vector<std::unique_ptr<Command>> children);

}  // namespace satstereo::cli
