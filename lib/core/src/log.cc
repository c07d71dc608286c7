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
thread_local std::vector<std::string>* captured_lines = nullptr;
thread_local LogLevel captured_level = LogLevel::kInfo;
}  // namespace

ScopedLogCapture::ScopedLogCapture(std::vector<std::string>* lines, LogLevel min_level)
    : previous_lines_(captured_lines), previous_level_(captured_level) {
  captured_lines = lines;
  captured_level = min_level;
}

ScopedLogCapture::~ScopedLogCapture() {
  captured_lines = previous_lines_;
  captured_level = previous_level_;
}

void SetLogCallback(LogFunc func, void* user, LogLevel min_level) {
  LogSink& sink = Sink();
  std::lock_guard<std::mutex> lock(sink.mutex);
  sink.func = func;
  sink.user = user;
  sink.min_level = min_level;
}

void Log(LogLevel level, std::string_view message) {
  if (captured_lines != nullptr && level >= captured_level) {
    captured_lines->push_back(std::string(EnumName(level)) + ": " + std::string(message));
  }
  LogSink& sink = Sink();
  std::lock_guard<std::mutex> lock(sink.mutex);
  if (sink.func == nullptr || level < sink.min_level) return;
  const std::string text(message);
  sink.func(level, text.c_str(), sink.user);
}

}  // namespace satstereo
