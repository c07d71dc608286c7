#include "satstereo/core/error.h"

namespace satstereo {

int ExitCodeFor(ErrorCategory category) {
  switch (category) {
    case ErrorCategory::kInvalidInput: return 3;
    case ErrorCategory::kMissingRpc: return 4;
    case ErrorCategory::kDegenerateGeometry: return 5;
    case ErrorCategory::kNoOverlap: return 6;
    case ErrorCategory::kNumericalFailure: return 7;
    case ErrorCategory::kIo: return 8;
    case ErrorCategory::kOutOfMemoryBudget: return 9;
    case ErrorCategory::kCancelled: return 10;
  }
  return 1;
}

}  // namespace satstereo
