// The streamed median against MedianInPlace (nth_element on the values held), to the bit.

#include "satstereo/core/streamed_median.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <span>
#include <vector>

#include "satstereo/core/order_statistics.h"

namespace satstereo {
namespace {

double Streamed(const std::vector<float>& values, int parts) {
  // Counted in `parts` medians of batches of 1, 2, 3, ... values, merged, then refined in reverse
  // order in batches of 7.
  std::vector<StreamedMedian> pieces(static_cast<std::size_t>(parts));
  std::size_t batch = 1;
  for (std::size_t i = 0, p = 0; i < values.size(); i += batch, ++batch, ++p) {
    const std::size_t n = std::min(batch, values.size() - i);
    pieces[p % pieces.size()].Count(std::span<const float>(values.data() + i, n));
  }
  StreamedMedian median;
  for (const StreamedMedian& p : pieces) median.Merge(p);
  std::vector<float> reversed(values.rbegin(), values.rend());
  for (std::size_t i = 0; i < reversed.size(); i += 7) {
    median.Refine(std::span<const float>(reversed.data() + i, std::min<std::size_t>(7, reversed.size() - i)));
  }
  return median.Median();
}

void ExpectBitEqual(std::vector<float> values, int parts) {
  const double got = Streamed(values, parts);
  const double expected = MedianInPlace(&values);
  EXPECT_EQ(std::memcmp(&got, &expected, sizeof(double)), 0) << got << " against " << expected;
}

TEST(StreamedMedian, SmallCountsByHand) {
  EXPECT_DOUBLE_EQ(Streamed({7}, 1), 7.0);
  EXPECT_DOUBLE_EQ(Streamed({4, 1}, 1), 2.5);
  EXPECT_DOUBLE_EQ(Streamed({5, 1, 4, 2, 3}, 2), 3.0);
  EXPECT_DOUBLE_EQ(Streamed({4, 1, 3, 2}, 3), 2.5);
  EXPECT_DOUBLE_EQ(Streamed({-3, -1, -2}, 1), -2.0);
  EXPECT_DOUBLE_EQ(Streamed({-1.5f, 2.5f}, 1), 0.5);
}

TEST(StreamedMedian, EqualsMedianInPlaceOnRandomSets) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = 1 + rng() % 3000;
    std::vector<float> values(n);
    // Water-like (a narrow range, where the two middle values often share a high half), wide, signed,
    // and with many repeats.
    const int kind = trial % 4;
    std::uniform_real_distribution<float> narrow(11.0f, 11.3f), wide(-500.0f, 9000.0f);
    for (float& v : values) {
      v = kind == 0   ? narrow(rng)
          : kind == 1 ? wide(rng)
          : kind == 2 ? wide(rng) * 1e-6f
                      : static_cast<float>(rng() % 5);
    }
    ExpectBitEqual(values, 1 + trial % 5);
  }
}

TEST(StreamedMedian, MiddleValuesInDifferentHighHalves) {
  // 1 and 1000 differ in their high 16 bits: the two middle ranks fall in two bins.
  ExpectBitEqual({1.0f, 1000.0f, 0.5f, 2000.0f}, 1);
  ExpectBitEqual({-1000.0f, 1.0f}, 2);
}

TEST(StreamedMedian, MedianBeforeBothPassesIsRefused) {
  StreamedMedian m;
  EXPECT_THROW(m.Median(), std::logic_error);
  const std::vector<float> values{1.0f, 2.0f};
  m.Count(values);
  EXPECT_THROW(m.Median(), std::logic_error);
  m.Refine(std::span<const float>(values.data(), 1));
  EXPECT_THROW(m.Median(), std::logic_error);
  EXPECT_THROW(m.Count(values), std::logic_error);  // the first pass is over
  m.Refine(std::span<const float>(values.data() + 1, 1));
  EXPECT_DOUBLE_EQ(m.Median(), 1.5);
}

}  // namespace
}  // namespace satstereo
