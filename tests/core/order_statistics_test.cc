// Medians and quantiles against values computed by hand (and R's default quantile, type 7).

#include "satstereo/core/order_statistics.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace satstereo
