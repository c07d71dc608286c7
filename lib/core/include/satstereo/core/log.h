#pragma once

#include <string_view>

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

}  // namespace satstereo
