#include "cli_support.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>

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
      ->check(kInputFile);
}

namespace {

// The whole number `text` holds, or false (fractions, exponents, trailing text, overflow).
bool ParseWhole(const std::string& text, long long* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *value = std::strtoll(text.c_str(), &end, 10);
  return errno == 0 && end && *end == '\0';
}

}  // namespace

const CLI::Validator kPositiveFinite(
    [](std::string& text) -> std::string {
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (text.empty() || !end || *end != '\0' || !std::isfinite(v) || !(v > 0)) {
        return "must be a finite number > 0, got " + text;
      }
      return "";
    },
    "POSITIVE");

const CLI::Validator kThreadCount(
    [](std::string& text) -> std::string {
      long long v = 0;
      if (!ParseWhole(text, &v) || v < 0 || v > std::numeric_limits<int>::max()) {
        return "must be a whole number of threads >= 0 (0: all), got " + text;
      }
      return "";
    },
    "THREADS");

const CLI::Validator kInputFile(
    [](std::string& text) -> std::string {
      std::error_code ec;
      if (std::filesystem::is_directory(text, ec)) return std::string(kMissingInputFile) + text + " is a folder";
      if (!std::filesystem::exists(text, ec)) return std::string(kMissingInputFile) + text;
      return "";
    },
    "FILE");

CLI::Validator WholeNumberAtLeast(long long min) {
  return CLI::Validator(
      [min](std::string& text) -> std::string {
        long long v = 0;
        if (!ParseWhole(text, &v) || v < min || v > std::numeric_limits<int>::max()) {
          return "must be a whole number >= " + std::to_string(min) + ", got " + text;
        }
        return "";
      },
      "INT>=" + std::to_string(min));
}

namespace {
void StderrLog(LogLevel level, const char* message, void* /*user*/) {
  std::fprintf(stderr, "satstereo: %s: %s\n", EnumName(level), message);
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
