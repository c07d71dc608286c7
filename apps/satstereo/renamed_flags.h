#pragma once

// Flags renamed since they were first taken (for what they hold, or for their field's key): the old
// name still works for one version, with a warning naming the new one.

#include <string>
#include <vector>

namespace satstereo::cli {

// The command line with each old flag of its subcommand (argv[1]) replaced by its new name ("--old" and
// "--old=VALUE"), a warning on stderr for each.
std::vector<std::string> WithRenamedFlags(int argc, const char* const* argv);

}  // namespace satstereo::cli
