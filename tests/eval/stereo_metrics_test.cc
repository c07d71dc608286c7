// Stereo metrics on a constructed case whose every figure is computed by hand below, and on
// Middlebury Cones against its own ground truth.

#include "satstereo/eval/stereo_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "satstereo/core/error.h"
#include "satstereo/eval/dsm_metrics.h"
#include "satstereo/io/raster_dataset.h"
#include "test_support.h"

namespace satstereo {
namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

template <typename T>
Image<T> Make(int w, int h, std::initializer_list<T> values) {
  Image<T> image(w, h);
  auto it = values.begin();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) image(x, y) = *it++;
  return image;
}

// 4 x 3 pixels. Ground truth: 10 valid pixels (one NaN, one US3D -999). Estimates: errors 0.5, 3,
// (none), 1 / 0, 6 / 0, 0.5, 2.5, (none).
struct Case {
  Image<float> gt = Make<float>(4, 3, {10, 10, 10, 10, 20, 20, kNan, -999, 5, 5, 5, 5});
  Image<float> d = Make<float>(4, 3, {10.5f, 13, kNan, 9, 20, 26, 7, 7, 5, 4.5f, 7.5f, kNan});
  Image<std::uint8_t> gt_labels = Make<std::uint8_t>(4, 3, {2, 2, 6, 6, 6, 6, 9, 65, 5, 5, 9, 2});
  Image<std::uint8_t> labels = Make<std::uint8_t>(4, 3, {2, 6, 6, 6, 6, 6, 9, 6, 5, 2, 9, 9});
};

TEST(StereoMetrics, HandComputedDisparityScores) {
  const Case c;
  const StereoMetrics m = EvaluateStereo(c.d.view(), c.gt.view());
  EXPECT_EQ(m.evaluated_pixels, 10);
  EXPECT_EQ(m.estimated_pixels, 8);
  EXPECT_DOUBLE_EQ(m.coverage, 0.8);
  EXPECT_DOUBLE_EQ(m.epe_px, 13.5 / 8);  // (0.5 + 3 + 1 + 0 + 6 + 0 + 0.5 + 2.5) / 8
  EXPECT_DOUBLE_EQ(m.d1, 0.3);           // the 6 px error and the two missing estimates
  EXPECT_DOUBLE_EQ(m.d1_at_least, 0.4);  // plus the error of exactly 3 px
  EXPECT_DOUBLE_EQ(m.bad.at(1), 0.5);    // 3, 6, 2.5 (1.0 is not > 1) and the two missing
  EXPECT_DOUBLE_EQ(m.bad.at(2), 0.5);
  EXPECT_DOUBLE_EQ(m.bad.at(3), 0.3);
  EXPECT_FALSE(m.has_labels);
  // A mask keeps the first row only: errors 0.5, 3, missing, 1.
  const Image<std::uint8_t> first_row = Make<std::uint8_t>(4, 3, {1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0});
  const StereoMetrics r = EvaluateStereo(c.d.view(), c.gt.view(), first_row.view());
  EXPECT_EQ(r.evaluated_pixels, 4);
  EXPECT_DOUBLE_EQ(r.epe_px, 4.5 / 3);
  EXPECT_DOUBLE_EQ(r.d1, 0.25);
}

TEST(StereoMetrics, HandComputedIouAndCombinedIouInBothModes) {
  const Case c;
  const StereoMetrics m = EvaluateStereo(c.d.view(), c.gt.view(), {}, c.labels.view(), c.gt_labels.view());
  ASSERT_TRUE(m.has_labels);
  EXPECT_EQ(m.labelled_pixels, 11);  // the 65 is out
  // Ground (2): TP (0,0); FP (1,2); FN (1,0), (3,2).
  EXPECT_EQ(m.classes.at(2).true_positives, 1);
  EXPECT_EQ(m.classes.at(2).false_positives, 1);
  EXPECT_EQ(m.classes.at(2).false_negatives, 2);
  EXPECT_DOUBLE_EQ(m.classes.at(2).iou, 0.25);
  EXPECT_DOUBLE_EQ(m.classes.at(5).iou, 0.5);
  EXPECT_DOUBLE_EQ(m.classes.at(6).iou, 0.8);  // 4 TP, FP (1,0); the prediction over the 65 is not counted
  EXPECT_DOUBLE_EQ(m.classes.at(9).iou, 2.0 / 3);
  EXPECT_TRUE(std::isnan(m.classes.at(17).iou));  // absent from both: left out of the mean
  EXPECT_DOUBLE_EQ(m.miou, (0.25 + 0.5 + 0.8 + 2.0 / 3) / 4);
  // Combined, DFC2019 rules: building pixels (2,0) (no estimate) and (1,1) (6 px off) are not true
  // positives and not counted otherwise; water needs no disparity.
  EXPECT_EQ(m.combined.at(6).true_positives, 2);
  EXPECT_EQ(m.combined.at(6).false_negatives, 0);
  EXPECT_DOUBLE_EQ(m.combined.at(6).iou, 2.0 / 3);
  EXPECT_DOUBLE_EQ(m.combined.at(9).iou, 2.0 / 3);
  EXPECT_DOUBLE_EQ(m.combined_miou, (0.25 + 0.5 + 2.0 / 3 + 2.0 / 3) / 4);
  // Strict: those two are misses.
  StereoEvalOptions strict;
  strict.strict = true;
  const StereoMetrics s = EvaluateStereo(c.d.view(), c.gt.view(), {}, c.labels.view(), c.gt_labels.view(), strict);
  EXPECT_EQ(s.combined.at(6).false_negatives, 2);
  EXPECT_DOUBLE_EQ(s.combined.at(6).iou, 0.4);
  EXPECT_DOUBLE_EQ(s.combined_miou, (0.25 + 0.5 + 0.4 + 2.0 / 3) / 4);
  EXPECT_DOUBLE_EQ(s.miou, m.miou);  // the plain IoU has no disparity in it
}

TEST(StereoMetrics, BadInputsAndEmptyCoverage) {
  const Case c;
  const Image<float> small(3, 3, 1.0f);
  EXPECT_THROW(EvaluateStereo(small.view(), c.gt.view()), Error);
  EXPECT_THROW(EvaluateStereo(c.d.view(), c.gt.view(), {}, c.labels.view(), {}), Error);
  // No valid ground truth at all: zero coverage and NaN errors, reported, not thrown.
  const Image<float> nothing(4, 3, kNan);
  const StereoMetrics m = EvaluateStereo(c.d.view(), nothing.view());
  EXPECT_EQ(m.evaluated_pixels, 0);
  EXPECT_EQ(m.coverage, 0.0);
  EXPECT_TRUE(std::isnan(m.epe_px));
  EXPECT_TRUE(std::isnan(m.d1));
  // Infinite disparities are no estimate either (they counted as coverage, with a null EPE).
  const float inf = std::numeric_limits<float>::infinity();
  const Image<float> infinite(4, 3, inf);
  const StereoMetrics i = EvaluateStereo(infinite.view(), c.gt.view());
  EXPECT_EQ(i.evaluated_pixels, 10);
  EXPECT_EQ(i.estimated_pixels, 0);
  EXPECT_EQ(i.coverage, 0.0);
  EXPECT_DOUBLE_EQ(i.d1, 1.0);
  Image<float> one_infinite = c.d.Clone();
  one_infinite(0, 0) = -inf;
  EXPECT_EQ(EvaluateStereo(one_infinite.view(), c.gt.view()).estimated_pixels, 7);
}

TEST(StereoMetrics, MiddleburyConesAgainstItselfAndShiftedByOneAndAHalfPixels) {
  SATSTEREO_DATA_OR_SKIP(dir, "middlebury_cones_pandora");
  const Image<float> gt = RasterDataset(dir + "/Cones_LEFT_GT.tif").Read<float>(1);
  Image<std::uint8_t> non_occluded = RasterDataset(dir + "/Occlusion_LEFT.png").Read<std::uint8_t>(1);
  for (int y = 0; y < non_occluded.height(); ++y)
    for (int x = 0; x < non_occluded.width(); ++x) non_occluded(x, y) = non_occluded(x, y) == 1;
  const StereoMetrics same = EvaluateStereo(gt.view(), gt.view(), non_occluded.view());
  ASSERT_GT(same.evaluated_pixels, 100000);
  EXPECT_EQ(same.coverage, 1.0);
  EXPECT_EQ(same.epe_px, 0.0);
  for (const auto& [t, rate] : same.bad) EXPECT_EQ(rate, 0.0) << t;
  Image<float> shifted(gt.width(), gt.height());
  for (int y = 0; y < gt.height(); ++y)
    for (int x = 0; x < gt.width(); ++x) shifted(x, y) = gt(x, y) + 1.5f;
  const StereoMetrics off = EvaluateStereo(shifted.view(), gt.view(), non_occluded.view());
  EXPECT_EQ(off.bad.at(1), 1.0);  // every pixel is 1.5 px off: bad at 1 px, good at 2 and 3
  EXPECT_EQ(off.bad.at(2), 0.0);
  EXPECT_EQ(off.bad.at(3), 0.0);
  EXPECT_NEAR(off.epe_px, 1.5, 1e-9);
}

// The evaluation options' field lists (the eval commands' flags) hold every member.
TEST(FieldLists, HoldEveryEvaluationOption) {
  EXPECT_EQ(FieldCount<StereoEvalOptions>(), MemberCount<StereoEvalOptions>());
  EXPECT_EQ(FieldCount<DsmEvalOptions>(), MemberCount<DsmEvalOptions>());
}

}  // namespace
}  // namespace satstereo
