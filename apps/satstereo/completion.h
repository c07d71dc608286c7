#pragma once

// Bash completion of satstereo, made from the parser itself: every subcommand (and theirs) and every
// option name, so that it cannot drift from the commands. `satstereo --bash-completion` prints it;
// `cmake --install` puts it in share/bash-completion/completions/satstereo.

#include <CLI/CLI.hpp>
#include <string>

namespace satstereo::cli {

std::string BashCompletion(const CLI::App& app);

}  // namespace satstereo::cli
