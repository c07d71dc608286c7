#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace satstereo::cli {

// Options every subcommand has (README: every subcommand has them).
struct CommonOptions {
  bool quiet = false;  // -q: no progress and no log lines on stderr
  bool json = false;   // --json: one JSON object on stdout
};

// Adds -q/--quiet and, when `with_json`, --json to a subcommand.
void AddCommonOptions(CLI::App* command, CommonOptions* options, bool with_json = true);

// Adds --rpc FILE: an external RPC file to use instead of the image's own (every image-taking command).
void AddRpcOption(CLI::App* command, std::string* rpc_file);

// Validators whose messages say what is expected (CLI11's own print the range of a double to 300
// digits, and let NaN through).
// A finite number > 0 (not nan, not inf).
extern const CLI::Validator kPositiveFinite;
// A whole number >= 0, 0 meaning all the hardware threads; above MaxThreadCount() it is capped with a
// warning where it is applied (UseThreads).
extern const CLI::Validator kThreadCount;
// A whole number >= `min`.
CLI::Validator WholeNumberAtLeast(long long min);
// An existing file (not a folder). A missing input is an I/O error (exit 8, README), not a usage
// error: its message holds kMissingInputFile, by which main() tells it from the other validators.
extern const CLI::Validator kInputFile;
inline constexpr const char* kMissingInputFile = "input file not found: ";

// Routes the library's log messages to stderr (warnings and errors even with -q).
void InstallStderrLog(bool quiet);

// A progress callback drawing "message  42%" on stderr when it is a terminal, and one line per
// message change otherwise. Pass it with a pointer to a ProgressLine.
struct ProgressLine {
  bool quiet = false;
  std::string last_message;
  int last_percent = -1;
};
int StderrProgress(double fraction, const char* message, void* user);

}  // namespace satstereo::cli
