#include "satstereo/core/log.h"

#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

namespace satstereo {
namespace {

struct Sink {
  std::vector<std::pair<LogLevel, std::string>> lines;
};

void Collect(LogLevel level, const char* message, void* user) {
  static_cast<Sink*>(user)->lines.emplace_back(level, message);
}

TEST(Log, MessagesReachTheInstalledSinkAboveItsLevel) {
  Sink sink;
  SetLogCallback(&Collect, &sink, LogLevel::kInfo);
  LogDebug("hidden");
  LogInfo("fitted 3x4 projection");
  LogWarning("few matches");
  SetLogCallback(nullptr, nullptr);
  LogWarning("after removal");
  ASSERT_EQ(sink.lines.size(), 2u);
  EXPECT_EQ(sink.lines[0].first, LogLevel::kInfo);
  EXPECT_EQ(sink.lines[0].second, "fitted 3x4 projection");
  EXPECT_EQ(sink.lines[1].first, LogLevel::kWarning);
}

TEST(Log, CallsFromManyThreadsAreSerialized) {
  Sink sink;  // not thread-safe itself: the library must serialize calls
  SetLogCallback(&Collect, &sink, LogLevel::kDebug);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([] {
      for (int i = 0; i < 500; ++i) LogDebug("tick");
    });
  }
  for (auto& t : threads) t.join();
  SetLogCallback(nullptr, nullptr);
  EXPECT_EQ(sink.lines.size(), 2000u);
}

// A job's own log: what its thread logs at the capture's level, with no sink installed (-q), nested
// captures stacked, and another thread's messages not taken.
TEST(Log, ACaptureTakesThisThreadsMessagesWhateverTheSink) {
  SetLogCallback(nullptr, nullptr);
  std::vector<std::string> outer, inner;
  {
    const ScopedLogCapture capture(&outer);
    LogInfo("one");
    LogDebug("below the capture's level");
    {
      const ScopedLogCapture nested(&inner, LogLevel::kDebug);
      LogDebug("two");
    }
    std::thread([] { LogWarning("another thread's"); }).join();
    LogWarning("three");
  }
  LogInfo("after");
  EXPECT_EQ(outer, (std::vector<std::string>{"info: one", "warning: three"}));
  EXPECT_EQ(inner, std::vector<std::string>{"debug: two"});
}

}  // namespace
}  // namespace satstereo
