#include "satstereo/core/error.h"

namespace satstereo {

const char* ErrorCategoryName(ErrorCategory category) {
  switch (category) {
    case ErrorCategory::kInvalidInput: return "invalid input";
    case ErrorCategory::kMissingRpc: return "missing RPC";
    case ErrorCategory::kDegenerateGeometry: return "degenerate geometry";
    case ErrorCategory::kNoOverlap: return "no overlap";
    case ErrorCategory::kNumericalFailure: return "numerical failure";
    case ErrorCategory::kIo: return "I/O";
    case ErrorCategory::kOutOfMemoryBudget: return "out of memory budget";
    case ErrorCategory::kCancelled: return "cancelled";
  }
  return "unknown";
}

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
