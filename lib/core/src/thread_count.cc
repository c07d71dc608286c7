#include "satstereo/core/thread_count.h"

#include <algorithm>
#include <thread>

namespace satstereo {

int MaxThreadCount() {
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::max(64, 4 * hardware);
}

int UsableThreadCount(int requested, std::string* note) {
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (requested <= 0) return hardware;
  const int cap = MaxThreadCount();
  if (requested <= cap) return requested;
  if (note) {
    *note = std::to_string(requested) + " threads asked: capped at " + std::to_string(cap) +
            " (4 per hardware thread, " + std::to_string(hardware) + " here, and at least 64)";
  }
  return cap;
}

}  // namespace satstereo
