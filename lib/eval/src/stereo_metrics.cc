#include "satstereo/eval/stereo_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "satstereo/core/error.h"
#include "semantic_tally.h"

namespace satstereo {

bool StereoEvalOptions::Check(std::string* why) const { return internal::CheckEvalOptions(*this, why); }

namespace {

constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();

bool GroundTruthValid(float d) { return std::isfinite(d) && d > -999.0f; }

}  // namespace

StereoMetrics EvaluateStereo(ImageView<const float> disparity, ImageView<const float> ground_truth,
                             ImageView<const std::uint8_t> mask, ImageView<const std::uint8_t> labels,
                             ImageView<const std::uint8_t> ground_truth_labels, const StereoEvalOptions& options,
                             Image<float>* abs_error) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "stereo evaluation: " + why);
  auto same_size = [&](int w, int h, const char* what) {
    if (w != ground_truth.width || h != ground_truth.height) {
      throw Error(ErrorCategory::kInvalidInput, std::string("stereo evaluation: the ") + what + " is " +
                                                    std::to_string(w) + " x " + std::to_string(h) +
                                                    ", the ground truth " + std::to_string(ground_truth.width) + " x " +
                                                    std::to_string(ground_truth.height));
    }
  };
  same_size(disparity.width, disparity.height, "disparity");
  if (!mask.empty()) same_size(mask.width, mask.height, "mask");
  if (labels.empty() != ground_truth_labels.empty()) {
    throw Error(ErrorCategory::kInvalidInput, "stereo evaluation: give both label images or neither");
  }
  StereoMetrics m;
  m.has_labels = !labels.empty();
  if (m.has_labels) {
    same_size(labels.width, labels.height, "label image");
    same_size(ground_truth_labels.width, ground_truth_labels.height, "ground-truth label image");
  }
  std::map<double, std::int64_t> bad;
  std::int64_t d1 = 0, d1_at_least = 0;
  double error_sum = 0;
  std::int64_t labelled = 0;
  internal::SemanticTally tally(options.classes, options.strict);
  const double t = options.d1_threshold_px;
  if (abs_error != nullptr) *abs_error = Image<float>(ground_truth.width, ground_truth.height, kNanF);
  for (int y = 0; y < ground_truth.height; ++y) {
    for (int x = 0; x < ground_truth.width; ++x) {
      if (!mask.empty() && mask(x, y) == 0) continue;
      const float g = ground_truth(x, y), d = disparity(x, y);
      const bool gt_valid = GroundTruthValid(g) && !(options.ground_truth_nodata && g == *options.ground_truth_nodata);
      const bool estimated = std::isfinite(d);  // NaN and +-inf: no estimate
      const double error = gt_valid && estimated ? std::abs(static_cast<double>(d) - g) : 0.0;
      if (abs_error != nullptr && gt_valid && estimated) (*abs_error)(x, y) = static_cast<float>(error);
      if (gt_valid) {
        ++m.evaluated_pixels;
        if (estimated) {
          ++m.estimated_pixels;
          error_sum += error;
        }
        d1 += !estimated || error > t;
        d1_at_least += !estimated || error >= t;
        for (double b : options.bad_thresholds_px) bad[b] += !estimated || error > b;
      }
      if (!m.has_labels) continue;
      const std::uint8_t truth = ground_truth_labels(x, y), predicted = labels(x, y);
      if (!tally.Scored(truth)) continue;  // unlabeled ground truth: out of every semantic count
      ++labelled;
      tally.Add(truth, predicted, gt_valid, estimated && error < t);
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double n = static_cast<double>(m.evaluated_pixels);
  m.coverage = m.evaluated_pixels == 0 ? 0.0 : m.estimated_pixels / n;
  m.epe_px = m.estimated_pixels == 0 ? nan : error_sum / static_cast<double>(m.estimated_pixels);
  m.d1 = m.evaluated_pixels == 0 ? nan : d1 / n;
  m.d1_at_least = m.evaluated_pixels == 0 ? nan : d1_at_least / n;
  for (double b : options.bad_thresholds_px) m.bad[b] = m.evaluated_pixels == 0 ? nan : bad[b] / n;
  m.strict = options.strict;
  if (m.has_labels) {
    tally.Finish(&m.classes, &m.combined, &m.miou, &m.combined_miou);
    m.iou = internal::IouByClass(m.classes);
    m.combined_iou = internal::IouByClass(m.combined);
    m.labelled_pixels = labelled;
    m.confusion = tally.confusion();
  } else {
    m.miou = m.combined_miou = nan;
  }
  return m;
}

}  // namespace satstereo
