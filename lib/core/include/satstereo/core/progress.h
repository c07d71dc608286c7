#pragma once

#include <string>

namespace satstereo {

// Progress callback shaped like GDALProgressFunc: fraction in [0, 1], a short message, the user's
// pointer. Returning 0 asks the computation to stop; it then throws Error(kCancelled).
using ProgressFunc = int (*)(double fraction, const char* message, void* user);

// A callback plus its user pointer, and the sub-range [begin, end] of the caller's progress that this
// piece of work covers, so that nested stages report one monotonic fraction.
class Progress {
 public:
  Progress() = default;
  Progress(ProgressFunc func, void* user) : func_(func), user_(user) {}

  // Reports `fraction` of this piece of work. Throws Error(kCancelled) naming `message` when the
  // callback returns 0. Without a callback it does nothing.
  void Report(double fraction, const char* message) const;

  // Reports the end of work that is complete: a stop asked now comes too late to undo anything, so the
  // callback's 0 is not a cancellation (an interrupt during a run's last rename is not exit 10).
  void Done(const char* message) const;

  // The progress of a sub-step covering [begin, end] of this one (fractions of this one).
  Progress Sub(double begin, double end) const;

  bool has_callback() const { return func_ != nullptr; }

 private:
  ProgressFunc func_ = nullptr;
  void* user_ = nullptr;
  double begin_ = 0.0;
  double end_ = 1.0;
};

}  // namespace satstereo
