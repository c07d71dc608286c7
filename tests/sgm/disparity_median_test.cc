// The disparity median filter against cases with a known answer: planes and steps are kept, a spike
// goes, invalid pixels neither change nor count, the result does not depend on the thread count, and
// it equals sorting every window (random odd sizes, ties, invalid pixels, windows wider than the image).

#include "satstereo/sgm/disparity_median.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "satstereo/sgm/sgm.h"
#include "test_support.h"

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

// Each valid pixel: the (n / 2)-th of its window's n sorted valid values.
Image<float> SortedWindowMedian(const Image<float>& in, int radius) {
  Image<float> out = in.Clone();
  std::vector<float> window;
  for (int y = 0; y < in.height(); ++y) {
    for (int x = 0; x < in.width(); ++x) {
      if (!std::isfinite(in(x, y))) continue;
      window.clear();
      for (int yy = std::max(0, y - radius); yy <= std::min(in.height() - 1, y + radius); ++yy) {
        for (int xx = std::max(0, x - radius); xx <= std::min(in.width() - 1, x + radius); ++xx) {
          if (std::isfinite(in(xx, yy))) window.push_back(in(xx, yy));
        }
      }
      std::sort(window.begin(), window.end());
      out(x, y) = window[window.size() / 2];
    }
  }
  return out;
}

TEST(DisparityMedian, EqualsSortingEveryWindow) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-30.0f, 30.0f);
  std::uniform_int_distribution<int> coin(0, 5);
  for (const auto& [width, height] : {std::pair{97, 61}, {1, 13}, {13, 1}, {3, 2}, {45, 7}}) {
    for (int radius = 1; radius <= 5; ++radius) {
      for (const bool quantized : {false, true}) {
        Image<float> a(width, height);
        for (int y = 0; y < height; ++y) {
          for (int x = 0; x < width; ++x) {
            // Quarter-pixel values make ties, which must not confuse removing a value from the window.
            const float v = quantized ? std::round(u(rng) * 4.0f) / 4.0f : u(rng);
            a(x, y) = coin(rng) == 0 ? kNaN : (coin(rng) == 1 ? std::numeric_limits<float>::infinity() : v);
          }
        }
        const Image<float> expected = SortedWindowMedian(a, radius);
        Image<float> b = a.Clone();
        std::int64_t changed = 0;
        for (int y = 0; y < height; ++y) {
          for (int x = 0; x < width; ++x) changed += std::isfinite(a(x, y)) && expected(x, y) != a(x, y);
        }
        EXPECT_EQ(MedianFilterDisparity(b.view(), radius), changed) << width << " x " << height << " r " << radius;
        for (int y = 0; y < height; ++y) {
          for (int x = 0; x < width; ++x) {
            if (!std::isfinite(a(x, y))) {
              ASSERT_EQ(std::isnan(a(x, y)), std::isnan(b(x, y)));
            } else {
              ASSERT_EQ(b(x, y), expected(x, y))
                  << x << " " << y << " in " << width << " x " << height << " r " << radius;
            }
          }
        }
      }
    }
  }
}

TEST(DisparityMedian, OptionIsChecked) {
  SgmOptions o;
  o.median_radius = 16;
  EXPECT_TRUE(test::CheckRefuses(o, "median_radius"));
}

}  // namespace
}  // namespace satstereo
