#pragma once

// An exception must not leave an OpenMP structured block: the runtime terminates the program (a Python
// interpreter with it). A parallel loop runs each iteration's work through LoopFailure::Run, which keeps
// what it throws, and rethrows it once the region has ended.

#include <atomic>
#include <exception>
#include <mutex>

#include "satstereo/core/non_copyable.h"

namespace satstereo {

class LoopFailure : NonCopyable {
 public:
  // Runs `work` unless an iteration has failed already; keeps the first exception thrown (of any type).
  template <typename Work>
  void Run(Work&& work) noexcept {
    if (failed()) return;
    try {
      work();
    } catch (...) {
      Keep(std::current_exception());
    }
  }

  bool failed() const { return failed_.load(std::memory_order_acquire); }

  // Rethrows the exception kept, if any (call it after the parallel region).
  void Rethrow() const {
    if (first_) std::rethrow_exception(first_);
  }

 private:
  void Keep(std::exception_ptr e) noexcept {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!first_) first_ = std::move(e);
    failed_.store(true, std::memory_order_release);
  }

  std::mutex mutex_;
  std::exception_ptr first_;
  std::atomic<bool> failed_{false};
};

}  // namespace satstereo
