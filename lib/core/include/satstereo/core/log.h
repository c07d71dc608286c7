#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "satstereo/core/schema.h"

namespace satstereo {

enum class LogLevel { kDebug, kInfo, kWarning, kError };

template <>
struct EnumNames<LogLevel> {
  static constexpr EnumEntry<LogLevel> kValues[] = {{LogLevel::kDebug, "debug"},
                                                    {LogLevel::kInfo, "info"},
                                                    {LogLevel::kWarning, "warning"},
                                                    {LogLevel::kError, "error"}};
};

// The application's log sink. The library never writes to stdout or stderr itself: without a sink,
// messages are dropped. The callback may be called from several threads at once (calls are serialized).
using LogFunc = void (*)(LogLevel level, const char* message, void* user);

// Installs the sink (nullptr removes it) and the lowest level passed to it. Thread-safe.
void SetLogCallback(LogFunc func, void* user, LogLevel min_level = LogLevel::kInfo);

// Sends one message to the sink, if any and if at or above the minimum level.
void Log(LogLevel level, std::string_view message);
inline void LogDebug(std::string_view m) { Log(LogLevel::kDebug, m); }
inline void LogInfo(std::string_view m) { Log(LogLevel::kInfo, m); }
inline void LogWarning(std::string_view m) { Log(LogLevel::kWarning, m); }

// Collects what this thread logs at or above `min_level` while it lives, whether or not a sink takes
// it (a job's own log, whatever the console's level): "level: message" lines appended to `lines`.
// Nested captures stack; each thread has its own.
class ScopedLogCapture {
 public:
  explicit ScopedLogCapture(std::vector<std::string>* lines, LogLevel min_level = LogLevel::kInfo);
  ~ScopedLogCapture();
  ScopedLogCapture(const ScopedLogCapture&) = delete;
  ScopedLogCapture& operator=(const ScopedLogCapture&) = delete;

 private:
  std::vector<std::string>* previous_lines_;
  LogLevel previous_level_;
};

}  // namespace satstereo
