#include "cli_support.h"

#include <unistd.h>

#include <cstdio>

#include "satstereo/core/log.h"

namespace satstereo::cli {

void AddCommonOptions(CLI::App* command, CommonOptions* options, bool with_json) {
  command->add_flag("-q,--quiet", options->quiet, "No progress or informational messages on stderr");
  if (with_json) command->add_flag("--json", options->json, "Print one machine-readable JSON object on stdout");
}

void AddRpcOption(CLI::App* command, std::string* rpc_file) {
  command
      ->add_option("--rpc", *rpc_file,
                   "External RPC file used instead of the image's own (_RPC.TXT, IKONOS/WHU text, .RPB, OSSIM "
                   ".geom, DIMAP RPC_*.XML, DigitalGlobe .XML, rpcm JSON)")
      ->check(CLI::ExistingFile);
}

namespace {
void StderrLog(LogLevel level, const char* message, void* /*user*/) {
  std::fprintf(stderr, "satstereo: %s: %s\n", LogLevelName(level), message);
}
}  // namespace

void InstallStderrLog(bool quiet) { SetLogCallback(&StderrLog, nullptr, quiet ? LogLevel::kWarning : LogLevel::kInfo); }

int StderrProgress(double fraction, const char* message, void* user) {
  auto* line = static_cast<ProgressLine*>(user);
  if (line == nullptr || line->quiet) return 1;
  const int percent = static_cast<int>(fraction * 100.0 + 0.5);
  const std::string text = message != nullptr ? message : "";
  if (isatty(STDERR_FILENO)) {
    if (percent != line->last_percent || text != line->last_message) {
      std::fprintf(stderr, "\r%-50.50s %3d%%%s", text.c_str(), percent, percent >= 100 ? "\n" : "");
    }
  } else if (text != line->last_message) {
    std::fprintf(stderr, "satstereo: %3d%% %s\n", percent, text.c_str());
  }
  line->last_percent = percent;
  line->last_message = text;
  return 1;
}

}  // namespace satstereo::cli
