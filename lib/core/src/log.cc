#include "satstereo/core/log.h"

#include <mutex>
#include <string>

namespace satstereo {

namespace {
struct LogSink {
  std::mutex mutex;
  LogFunc func = nullptr;
  void* user = nullptr;
  LogLevel min_level = LogLevel::kInfo;
};
LogSink& Sink() {
  static LogSink sink;
  return sink;
}
}  // namespace

void SetLogCallback(LogFunc func, void* user, LogLevel min_level) {
  LogSink& sink = Sink();
  std::lock_guard<std::mutex> lock(sink.mutex);
  sink.func = func;
  sink.user = user;
  sink.min_level = min_level;
}

void Log(LogLevel level, std::string_view message) {
  LogSink& sink = Sink();
  std::lock_guard<std::mutex> lock(sink.mutex);
  if (sink.func == nullptr || level < sink.min_level) return;
  const std::string text(message);
  sink.func(level, text.c_str(), sink.user);
}

}  // namespace satstereo
