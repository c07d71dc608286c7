// The calibration of height bounds and the quantile regression the model is fitted with, on samples
// whose quantiles are known in closed form.

#include "satstereo/eval/uncertainty_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "satstereo/core/error.h"
#include "satstereo/eval/uncertainty_fit.h"
#include "test_support.h"

namespace satstereo {
namespace {

// Errors uniform on [0, 1) in steps of 1 / n, each with bounds 0.68 and 0.9: exactly calibrated.
TEST(UncertaintyCalibration, SharesWithinTheBoundsAndTheDeciles) {
  std::vector<UncertaintySample> samples;
  const int n = 10000;
  for (int i = 0; i < n; ++i) {
    UncertaintySample s;
    s.abs_error_m = static_cast<float>(i) / n;
    s.bound68_m = 0.68f;
    s.bound90_m = 0.9f;
    samples.push_back(s);
  }
  UncertaintyCalibration c = CalibrateUncertainty(samples);
  EXPECT_EQ(c.cells, n);
  EXPECT_NEAR(c.within68, 0.68, 1e-3);
  EXPECT_NEAR(c.within90, 0.90, 1e-3);
  EXPECT_NEAR(c.median_abs_error_m, 0.5, 1e-3);
  ASSERT_EQ(c.deciles.size(), 10u);
  // Equal bounds: the deciles are slices of the errors in order.
  EXPECT_NEAR(c.deciles[0].observed68_m, 0.068, 1e-3);
  EXPECT_NEAR(c.deciles[9].observed90_m, 0.99, 1e-3);
  EXPECT_FLOAT_EQ(c.deciles[4].predicted68_m, 0.68f);
  // Bounds twice too wide: every error within.
  for (UncertaintySample& s : samples) s.bound68_m = 2;
  EXPECT_EQ(CalibrateUncertainty(samples).within68, 1.0);
  EXPECT_EQ(CalibrateUncertainty({}).cells, 0);
}

// log(|e| + offset) = 0.2 + 0.5 x + u with u uniform on [-1, 1]: its tau quantile is
// 0.2 + 2 tau - 1 + 0.5 x.
TEST(UncertaintyFit, RecoversKnownQuantiles) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1, 1), x(0, 3);
  UncertaintyScene scene;
  scene.name = "analytic";
  for (int i = 0; i < 40000; ++i) {
    UncertaintySample s;
    s.features[0] = 1;
    s.features[1] = x(rng);
    s.abs_error_m = static_cast<float>(std::exp(0.2 + 0.5 * s.features[1] + u(rng)) - kUncertaintyOffsetM);
    scene.samples.push_back(s);
  }
  for (const double tau : {0.68, 0.9}) {
    const UncertaintyFeatures b = FitQuantileRegression({scene}, tau);
    EXPECT_NEAR(b[0], 0.2 + 2 * tau - 1, 0.03) << tau;
    EXPECT_NEAR(b[1], 0.5, 0.02) << tau;
    for (std::size_t k = 2; k < b.size(); ++k) EXPECT_NEAR(b[k], 0.0, 1e-3) << k;  // features always 0
  }
  const HeightUncertaintyModel m = FitHeightUncertainty({scene});
  std::vector<UncertaintySample> samples = scene.samples;
  ApplyModel(m, &samples);
  const UncertaintyCalibration c = CalibrateUncertainty(samples);
  EXPECT_NEAR(c.within68, 0.68, 0.01);
  EXPECT_NEAR(c.within90, 0.90, 0.01);
  EXPECT_EQ(m.fitted_on, std::vector<std::string>{"analytic"});
  // The file it writes is what the library reads.
  const HeightUncertaintyModel back = HeightUncertaintyModel::FromJsonText(HeightUncertaintyModelJson(m, {scene}));
  for (std::size_t k = 0; k < back.bound68.size(); ++k) EXPECT_NEAR(back.bound68[k], m.bound68[k], 1e-6);
  EXPECT_TRUE(test::ThrowsError([] { FitQuantileRegression({}, 0.5); }, ErrorCategory::kInvalidInput, {"no samples"}));
}

}  // namespace
}  // namespace satstereo
