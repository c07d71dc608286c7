#pragma once

// The semantic scores both evaluations share (DFC2019 Tracks 2 and 3): per-class IoU, the combined
// IoU whose true positives also need the measurement (disparity or height) right, the confusion
// matrix, and the means over the classes present.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "satstereo/core/check.h"
#include "satstereo/core/schema.h"
#include "satstereo/eval/class_score.h"

namespace satstereo::internal {

// Check() of both evaluations' options: a class to score, and every field in its range.
template <typename Options>
bool CheckEvalOptions(const Options& options, std::string* why) {
  if (options.classes.empty()) return CheckFailed(why, "no class to score");
  return CheckFieldRanges(options, why);
}

// Each class's IoU, by code (the JSON's "iou" and "combined_iou").
std::map<std::uint8_t, double> IouByClass(const std::map<std::uint8_t, ClassScore>& scores);

class SemanticTally {
 public:
  SemanticTally(const std::vector<std::uint8_t>& classes, bool strict);
  bool Scored(std::uint8_t label) const;
  // One pixel of a scored ground-truth class. `measured`: the truth has a disparity / height there;
  // `within`: the estimate is within the threshold. DFC2019: an unmeasured pixel or water needs the
  // label only; a right label with a wrong measurement is not a true positive and not a miss
  // (strict: water needs the measurement, and such a pixel is a miss).
  void Add(std::uint8_t truth, std::uint8_t predicted, bool measured, bool within);
  // IoUs (NaN for a class in neither map) and the means over the classes present.
  void Finish(std::map<std::uint8_t, ClassScore>* plain, std::map<std::uint8_t, ClassScore>* combined, double* miou,
              double* combined_miou) const;
  const std::vector<std::vector<std::int64_t>>& confusion() const { return confusion_; }

 private:
  std::size_t IndexOf(std::uint8_t label) const;
  std::vector<std::uint8_t> classes_;
  bool strict_;
  std::vector<ClassScore> plain_, combined_;
  std::vector<std::vector<std::int64_t>> confusion_;
};

}  // namespace satstereo::internal
