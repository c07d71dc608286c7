#pragma once

// One class's semantic score (DFC2019): its counts and its IoU, plain or combined.

#include <cstdint>

namespace satstereo {

struct ClassScore {
  std::int64_t true_positives = 0, false_positives = 0, false_negatives = 0;
  double iou = 0;  // NaN when the class is in neither map
};

}  // namespace satstereo
