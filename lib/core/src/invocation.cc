#include "satstereo/core/invocation.h"

#include <chrono>

#include "satstereo/core/calendar.h"

namespace satstereo {

namespace {

std::string& StoredInvocation() {
  static std::string command_line;
  return command_line;
}

}  // namespace

std::string ShellQuoted(const std::string& text) {
  const bool safe = !text.empty() && text.find_first_not_of(
                                         "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                         "0123456789@%+=:,./_-") == std::string::npos;
  if (safe) return text;
  std::string quoted = "'";
  for (const char c : text) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

void SetInvocation(int argc, const char* const* argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    if (i > 0) line += ' ';
    line += ShellQuoted(argv[i]);
  }
  StoredInvocation() = line;
}

const std::string& Invocation() { return StoredInvocation(); }

std::string UtcTimeNow() { return IsoDateTimeOfDays(UnixSecondsNow() / 86400.0); }

double UnixSecondsNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace satstereo
