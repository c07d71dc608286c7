#pragma once

#include <stdexcept>
#include <string>

#include "satstereo/core/schema.h"

namespace satstereo {

// What kind of user or data problem an Error reports. Each category has its own CLI exit code,
// so scripts can tell a bad input from a full disk without parsing messages.
enum class ErrorCategory {
  kInvalidInput,        // bad option value, unreadable format, absurd size, NaN where a number is needed
  kMissingRpc,          // the image has no RPC, or the RPC is incomplete
  kDegenerateGeometry,  // same image twice, no baseline, singular fit
  kNoOverlap,           // AOI outside the image, images that do not overlap
  kNumericalFailure,    // an iteration did not converge, a solve failed
  kIo,                  // missing file, unwritable directory, truncated or corrupt file, disk full
  kOutOfMemoryBudget,   // the work does not fit in the memory budget
  kCancelled,           // the progress callback asked to stop
};

// Stable names of the categories ("invalid input", "I/O", ...): EnumName(category).
template <>
struct EnumNames<ErrorCategory> {
  static constexpr EnumEntry<ErrorCategory> kValues[] = {{ErrorCategory::kInvalidInput, "invalid input"},
                                                         {ErrorCategory::kMissingRpc, "missing RPC"},
                                                         {ErrorCategory::kDegenerateGeometry, "degenerate geometry"},
                                                         {ErrorCategory::kNoOverlap, "no overlap"},
                                                         {ErrorCategory::kNumericalFailure, "numerical failure"},
                                                         {ErrorCategory::kIo, "I/O"},
                                                         {ErrorCategory::kOutOfMemoryBudget, "out of memory budget"},
                                                         {ErrorCategory::kCancelled, "cancelled"}};
};

// Exit code of the CLI for a category: 3 .. 10 (0 = success, 1 = unexpected internal error,
// 2 = command-line usage error). Documented in README.md; do not renumber.
int ExitCodeFor(ErrorCategory category);

// The one exception type for anything a user or a file can cause. The message names the file or the
// value and what was expected: "img_03.ntf: RPC LINE_SCALE is 0 (must be > 0)".
class Error : public std::runtime_error {
 public:
  Error(ErrorCategory category, const std::string& message) : std::runtime_error(message), category_(category) {}
  ErrorCategory category() const { return category_; }

 private:
  ErrorCategory category_;
};

}  // namespace satstereo
