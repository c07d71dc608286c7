// Medians and quantiles against values computed by hand (and R's default quantile, type 7).

#include "satstereo/core/order_statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace satstereo {
namespace {

TEST(OrderStatistics, MedianOfOddAndEvenCounts) {
  std::vector<float> odd{5, 1, 4, 2, 3};
  EXPECT_DOUBLE_EQ(MedianInPlace(&odd), 3.0);
  std::vector<float> even{4, 1, 3, 2};
  EXPECT_DOUBLE_EQ(MedianInPlace(&even), 2.5);
  std::vector<float> one{7};
  EXPECT_DOUBLE_EQ(MedianInPlace(&one), 7.0);
}

TEST(OrderStatistics, QuantilesInterpolateBetweenOrderStatistics) {
  std::vector<float> ten{10, 9, 8, 7, 6, 5, 4, 3, 2, 1};
  EXPECT_NEAR(QuantileInPlace(&ten, 0.8), 8.2, 1e-12);  // R: quantile(1:10, 0.8)
  EXPECT_DOUBLE_EQ(QuantileInPlace(&ten, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(QuantileInPlace(&ten, 1.0), 10.0);
  EXPECT_DOUBLE_EQ(QuantileInPlace(&ten, 0.5), 5.5);
  std::vector<float> four{4, 2, 3, 1};
  EXPECT_DOUBLE_EQ(QuantileInPlace(&four, 0.25), 1.75);  // R: quantile(1:4, 0.25)
}

// The sorted shortcuts against MedianInPlace on the same values, to the bit: odd and even counts,
// ties, centres inside and outside the values.
TEST(OrderStatistics, SortedMedianAndDeviationAreMedianInPlaces) {
  std::mt19937 rng(23);
  std::uniform_int_distribution<int> count(1, 40), step(0, 3);
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<float> v(static_cast<std::size_t>(count(rng)));
    float x = -5.0f + 0.37f * step(rng);
    for (float& value : v) value = x += 0.25f * step(rng) + 0.013f * (trial % 7);  // sorted, with ties
    std::vector<float> copy = v;
    const double median = MedianInPlace(&copy);
    ASSERT_EQ(MedianOfSorted(v), median) << trial;
    for (const double centre : {median, median + 0.3, static_cast<double>(v.front()) - 1, v.back() + 2.5}) {
      std::vector<float> deviation;
      for (const float h : v) deviation.push_back(static_cast<float>(std::abs(h - centre)));
      ASSERT_EQ(MedianDeviationOfSorted(v, centre), MedianInPlace(&deviation)) << trial << " " << centre;
    }
  }
}

}  // namespace
}  // namespace satstereo
