#pragma once

// The stages' wall clock, for the seconds their summaries and the report give.

#include <chrono>

namespace satstereo::internal {

using StageClock = std::chrono::steady_clock;

inline double SecondsSince(StageClock::time_point start) {
  return std::chrono::duration<double>(StageClock::now() - start).count();
}

}  // namespace satstereo::internal
