// The disparity median filter against cases with a known answer: planes and steps are kept, a spike
// goes, invalid pixels neither change nor count, and the result does not depend on the thread count.

#include "satstereo/sgm/disparity_median.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>
#include <random>

#include "satstereo/sgm/sgm.h"

namespace satstereo {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

TEST(DisparityMedian, KeepsPlanesAndStepsRemovesASpike) {
  // A plane: every interior window is symmetric about its centre, so the median is the centre.
  Image<float> plane(31, 17);
  for (int y = 0; y < plane.height(); ++y)
    for (int x = 0; x < plane.width(); ++x) plane(x, y) = -12.0f + 0.25f * x - 0.5f * y;
  const Image<float> original = plane.Clone();
  MedianFilterDisparity(plane.view(), 2);
  for (int y = 2; y < plane.height() - 2; ++y)
    for (int x = 2; x < plane.width() - 2; ++x) ASSERT_EQ(plane(x, y), original(x, y)) << x << " " << y;

  // A vertical step: beside it a 3 x 3 window has 6 pixels of its own side.
  Image<float> step(20, 9);
  for (int y = 0; y < step.height(); ++y)
    for (int x = 0; x < step.width(); ++x) step(x, y) = x < 10 ? 3.0f : 8.5f;
  step(4, 4) = 40.0f;  // a spike
  EXPECT_EQ(MedianFilterDisparity(step.view(), 1), 1);
  for (int y = 0; y < step.height(); ++y)
    for (int x = 0; x < step.width(); ++x) ASSERT_EQ(step(x, y), x < 10 ? 3.0f : 8.5f) << x << " " << y;
}

TEST(DisparityMedian, InvalidPixelsNeitherChangeNorCount) {
  Image<float> d(7, 5, kNaN);
  d(3, 2) = 1.0f;  // valid, with valid neighbours 5, 6 and NaN elsewhere: median of {1, 5, 6} is 5
  d(4, 2) = 5.0f;
  d(3, 3) = 6.0f;
  MedianFilterDisparity(d.view(), 1);
  EXPECT_EQ(d(3, 2), 5.0f);
  int valid = 0;
  for (int y = 0; y < d.height(); ++y)
    for (int x = 0; x < d.width(); ++x) valid += std::isfinite(d(x, y));
  EXPECT_EQ(valid, 3);
  // Radius 0: nothing happens.
  Image<float> e = d.Clone();
  EXPECT_EQ(MedianFilterDisparity(e.view(), 0), 0);
  EXPECT_EQ(e(3, 2), d(3, 2));
}

TEST(DisparityMedian, IndependentOfTheThreadCount) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-20.0f, 20.0f);
  Image<float> a(97, 61);
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) a(x, y) = (x * 7 + y * 3) % 11 == 0 ? kNaN : u(rng);
  Image<float> b = a.Clone();
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto changed_a = MedianFilterDisparity(a.view(), 2);
  omp_set_num_threads(2);
  const auto changed_b = MedianFilterDisparity(b.view(), 2);
  omp_set_num_threads(threads);
  EXPECT_EQ(changed_a, changed_b);
  EXPECT_GT(changed_a, 0);
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      if (std::isnan(a(x, y))) {
        ASSERT_TRUE(std::isnan(b(x, y)));
      } else {
        ASSERT_EQ(a(x, y), b(x, y));
      }
    }
}

TEST(DisparityMedian, OptionIsChecked) {
  SgmOptions o;
  o.median_radius = 16;
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("median_radius"), std::string::npos);
}

}  // namespace
}  // namespace satstereo
