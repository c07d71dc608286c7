// Flat regions on a hand-made fused grid: which cells form a region, which regions are flattened, and
// the height they take.

#include "satstereo/mvs/flat_regions.h"

#include <gtest/gtest.h>

#include <cmath>

#include "satstereo/core/error.h"

namespace satstereo {
namespace {

// 8 x 6 cells of ground at 100 m, with a river of water (9) cells along rows 1 - 2 whose heights
// scatter (90 + column), joined by one diagonal step to a cell at (7, 3); an empty water cell in it;
// a pond of 2 water cells at (0, 5) - (1, 5); a building cell (6) inside the river.
FusedRasters Scene() {
  FusedRasters r;
  r.dsm = Image<float>(8, 6, 100.0f);
  r.labels = Image<std::uint8_t>(8, 6, 2);
  for (int x = 0; x < 7; ++x) {
    for (int y = 1; y <= 2; ++y) {
      r.labels(x, y) = 9;
      r.dsm(x, y) = 90.0f + x;
    }
  }
  r.labels(7, 3) = 9;
  r.dsm(7, 3) = 80.0f;
  r.dsm(3, 2) = std::numeric_limits<float>::quiet_NaN();
  r.labels(4, 1) = 6;
  r.dsm(4, 1) = 120.0f;
  r.labels(0, 5) = r.labels(1, 5) = 9;
  r.dsm(0, 5) = 70.0f;
  r.dsm(1, 5) = 71.0f;
  return r;
}

TEST(FlatRegions, EachLargeEnoughRegionTakesItsMedian) {
  FusedRasters r = Scene();
  FlatRegionOptions o;
  o.labels = {9};
  o.min_cells = 5;
  const FlatRegionSummary s = FlattenRegions(o, &r);
  // The river: 14 cells less the building, plus the diagonal one: 14. Its 13 heights: 90 - 96 in row
  // 1 without 94, 90 - 96 in row 2 without 93 (empty), and 80: sorted 80 90 90 91 91 92 92 | 93 ...
  ASSERT_EQ(s.regions, 1);
  EXPECT_EQ(s.cells, 14);
  ASSERT_EQ(s.heights.size(), 1u);
  EXPECT_FLOAT_EQ(s.heights[0], 92.0f);
  EXPECT_FLOAT_EQ(r.dsm(0, 1), 92.0f);
  EXPECT_FLOAT_EQ(r.dsm(6, 2), 92.0f);
  EXPECT_FLOAT_EQ(r.dsm(7, 3), 92.0f);   // joined by a corner
  EXPECT_TRUE(std::isnan(r.dsm(3, 2)));  // empty stays empty
  EXPECT_FLOAT_EQ(r.dsm(4, 1), 120.0f);  // the building is not water
  EXPECT_FLOAT_EQ(r.dsm(0, 0), 100.0f);  // nor the ground
  EXPECT_FLOAT_EQ(r.dsm(0, 5), 70.0f);   // the pond is too small
  EXPECT_EQ(r.labels(7, 3), 9);
  o.min_cells = 2;
  FusedRasters both = Scene();
  const FlatRegionSummary s2 = FlattenRegions(o, &both);
  EXPECT_EQ(s2.regions, 2);
  EXPECT_FLOAT_EQ(both.dsm(0, 5), 70.5f);
  EXPECT_FLOAT_EQ(both.dsm(1, 5), 70.5f);
}

TEST(FlatRegions, OffWithoutLabelsAndRefusesBadOptions) {
  FusedRasters r = Scene();
  EXPECT_EQ(FlattenRegions(FlatRegionOptions{}, &r).regions, 0);
  EXPECT_FLOAT_EQ(r.dsm(0, 1), 90.0f);
  FlatRegionOptions o;
  o.labels = {0};
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("0"), std::string::npos) << why;
  o.labels = {9};
  o.min_cells = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("min_cells"), std::string::npos) << why;
  EXPECT_THROW(FlattenRegions(o, &r), Error);
}

}  // namespace
}  // namespace satstereo
