#include "satstereo/core/progress.h"

#include <algorithm>

#include "satstereo/core/error.h"

namespace satstereo {

void Progress::Report(double fraction, const char* message) const {
  if (func_ == nullptr) return;
  const double clamped = std::clamp(fraction, 0.0, 1.0);
  const double global = begin_ + (end_ - begin_) * clamped;
  if (func_(global, message != nullptr ? message : "", user_) == 0) {
    throw Error(ErrorCategory::kCancelled, std::string("cancelled by the progress callback") +
                                               (message != nullptr && *message ? " during " : "") +
                                               (message != nullptr ? message : ""));
  }
}

void Progress::Done(const char* message) const {
  if (func_ == nullptr) return;
  (void)func_(end_, message != nullptr ? message : "", user_);  // too late to stop: not a cancellation
}

Progress Progress::Sub(double begin, double end) const {
  Progress sub = *this;
  const double span = end_ - begin_;
  sub.begin_ = begin_ + span * std::clamp(begin, 0.0, 1.0);
  sub.end_ = begin_ + span * std::clamp(end, 0.0, 1.0);
  return sub;
}

}  // namespace satstereo
