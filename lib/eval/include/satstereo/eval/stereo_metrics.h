#pragma once

// Pairwise (semantic) stereo metrics as the benchmarks define them: EPE and D1 (KITTI; D1 with
// "> 3 px", and the ">= 3 px" the US3D baseline's training code uses), Middlebury bad-pixel rates,
// and the DFC2019 Track 2 semantic scores: per-class IoU, mIoU, and the combined "mIoU-3" where a
// true positive also needs a disparity error below 3 px.
//
// Conventions: a ground-truth disparity is no-data when it is not finite or <= -999 (US3D writes
// -999); an estimate is missing when it is NaN. Labels are US3D / LAS codes; only ground (2), high
// vegetation (5), building (6), water (9) and bridge (17) are scored, every other code is
// "unlabeled" and its ground-truth pixels are left out of the semantic scores, as in DFC2019.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/core/schema.h"
#include "satstereo/eval/class_score.h"

namespace satstereo {

struct StereoEvalOptions {
  std::vector<double> bad_thresholds_px = {1, 2, 3};
  double d1_threshold_px = 3;
  std::vector<std::uint8_t> classes = {2, 5, 6, 9, 17};
  bool strict = false;
  std::optional<float> ground_truth_nodata;
  bool Check(std::string* why) const;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"bad_thresholds_px", "px", kAboveZero, kUnbounded, "Middlebury's bad-pixel rates: error > t", "bad"},
          o.bad_thresholds_px);
    visit(Field{"d1_threshold_px", "px", kAboveZero, kUnbounded, "D1 and the combined IoU's disparity test"},
          o.d1_threshold_px);
    visit(Field{"classes", "", 0, 255, "the label codes scored in the IoUs"}, o.classes);
    visit(Field{"strict", "", 0, 0,
                "off, DFC2019's rules: in the combined IoU a correct label with a wrong disparity drops out (neither "
                "a true positive nor a false negative), and water and pixels without ground-truth disparity need the "
                "label only; on: such a pixel is a miss, and water needs the disparity like any class"},
          o.strict);
    visit(Field{"ground_truth_nodata", "", -kUnbounded, kUnbounded,
                "another no-data value of the ground truth (0 in Middlebury files, or the raster's nodata)"},
          o.ground_truth_nodata);
  }
};

struct StereoMetrics {
  std::int64_t evaluated_pixels = 0;  // valid ground truth (and inside the mask)
  std::int64_t estimated_pixels = 0;  // of those, with an estimate
  double coverage = 0;                // estimated / evaluated
  double epe_px = 0;                  // mean |error| over the estimated pixels
  double d1 = 0;                      // share with error > 3 px or no estimate
  double d1_at_least = 0;             // share with error >= 3 px or no estimate (US3D baseline code)
  std::map<double, double> bad;       // threshold -> share with error > t or no estimate
  bool has_labels = false;
  std::map<std::uint8_t, ClassScore> classes, combined;
  double miou = 0;           // mean over the classes present (NaN IoUs skipped); NaN without labels
  double combined_miou = 0;  // the same for the combined IoU
  std::map<std::uint8_t, double> iou, combined_iou;  // classes' and combined's IoUs by code
  std::optional<std::int64_t> labelled_pixels;       // ground-truth pixels of a scored class (with labels)
  // Rows: the ground-truth classes (options.classes order); columns: the same, then "other".
  std::vector<std::vector<std::int64_t>> confusion;
  bool strict = false;  // the rules it was scored by (StereoEvalOptions::strict)

  // `satstereo eval stereo --json` (README). Without labels the per-class keys are left out and the
  // mIoUs are null; the classes' counts, has_labels and the confusion matrix are not keys.
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"epe", "px", 0, 0, "mean |error| over the estimated pixels"}, o.epe_px);
    visit(Field{"d1", "", 0, 0, "share with error > 3 px or no estimate"}, o.d1);
    visit(Field{"d1_at_least", "", 0, 0, "share with error >= 3 px or no estimate (US3D baseline code)"},
          o.d1_at_least);
    visit(Field{"coverage", "", 0, 0, "estimated / evaluated pixels"}, o.coverage);
    visit(Field{"bad_px", "", 0, 0, "by threshold t: share with error > t or no estimate"}, o.bad);
    visit(Field{"evaluated_pixels", "", 0, 0, "pixels with a valid ground truth (inside the mask)"},
          o.evaluated_pixels);
    visit(Field{"estimated_pixels", "", 0, 0, "of those, with an estimate"}, o.estimated_pixels);
    visit(Field{"strict", "", 0, 0, "the rules it was scored by"}, o.strict);
    visit(Field{"miou", "", 0, 0, "mean IoU over the classes present (null without labels)"}, o.miou);
    visit(Field{"combined_miou", "", 0, 0, "the same for the combined IoU (null without labels)"}, o.combined_miou);
    visit(WhenSet(Field{"iou", "", 0, 0, "IoU by label code"}), o.iou);
    visit(WhenSet(Field{"combined_iou", "", 0, 0, "combined IoU by label code"}), o.combined_iou);
    visit(WhenSet(Field{"labelled_pixels", "", 0, 0, "ground-truth pixels of a scored class"}), o.labelled_pixels);
  }
};

// Scores `disparity` against `ground_truth` (same size) over `mask` (non-zero = scored; empty = all),
// and, when both label images are given, the semantic and combined scores. Throws
// Error(kInvalidInput) when the sizes differ or the options are bad. `abs_error` (optional) gets
// |disparity - truth| where both exist, NaN elsewhere. Zero valid pixels give zero
// coverage and NaN errors, not an exception.
StereoMetrics EvaluateStereo(ImageView<const float> disparity, ImageView<const float> ground_truth,
                             ImageView<const std::uint8_t> mask = {}, ImageView<const std::uint8_t> labels = {},
                             ImageView<const std::uint8_t> ground_truth_labels = {},
                             const StereoEvalOptions& options = {}, Image<float>* abs_error = nullptr);

}  // namespace satstereo
