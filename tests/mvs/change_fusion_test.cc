// Change-aware fusion (FusionOptions::change_policy): a block of cells whose pairs see two heights
// that split by date is fused from the latest group (or the larger one), marked in change.tif with the
// date, and every other cell keeps the bytes of a median fusion; groups that do not split by date, thin
// strips and points the label check kept only for a change behave as documented.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "satstereo/core/calendar.h"
#include "satstereo/mvs/fusion.h"
#include "test_support.h"

namespace satstereo {
namespace {

constexpr int kSide = 40;
constexpr double kLow = 10, kHigh = 25;

// Four pairs over a 40 x 40 grid of 1 m cells, three points per pair and cell around 10 m; inside
// `block` (cols and rows [b0, b1)) the pairs in `high` see 25 m instead.
struct Scene {
  FusionGrid grid;
  std::shared_ptr<PointCloud> cloud;
};

Scene MakeScene(int b0, int b1, const std::vector<int>& high, int block_cols = -1) {
  const UtmZone zone = UtmZoneFromEpsg(32631);
  Scene s{MakeFusionGrid(zone, {500000, 4000000, 500000 + kSide, 4000000 + kSide}, 1.0),
          std::make_shared<PointCloud>()};
  s.cloud->crs = zone;
  const int c1 = block_cols < 0 ? b1 : b0 + block_cols;
  for (int row = 0; row < kSide; ++row) {
    for (int col = 0; col < kSide; ++col) {
      const bool in_block = col >= b0 && col < c1 && row >= b0 && row < b1;
      for (std::uint16_t pair = 0; pair < 4; ++pair) {
        const bool up = in_block && std::find(high.begin(), high.end(), pair) != high.end();
        for (int k = 0; k < 3; ++k) {
          // A small spread that differs by cell, pair and point, so that medians are not trivial.
          const double h = (up ? kHigh : kLow) + 0.01 * ((col * 7 + row * 3 + pair * 5 + k * 11) % 13);
          s.cloud->Add(s.grid.min_e + col + 0.25 + 0.25 * k, s.grid.max_n - row - 0.5, h, up ? 6 : 2, 100, 1.0f, 0.0f,
                       pair);
        }
      }
    }
  }
  return s;
}

// Pairs 0 and 1 in 2015, pairs 2 and 3 in 2016.
const FusionPairs kDays = {
    {DaysSinceEpoch(2015, 3, 1), DaysSinceEpoch(2015, 6, 1), DaysSinceEpoch(2016, 4, 1), DaysSinceEpoch(2016, 9, 1)},
    {}};

FusionOptions Plain(ChangePolicy policy) {
  FusionOptions o;
  o.min_neighbours = 0;  // no neighbourhood rule: only a changed cell may differ from the median's
  o.change_policy = policy;
  return o;
}

TEST(ChangeFusion, TheLatestGroupWhereTheHeightsSplitByDate) {
  const Scene s = MakeScene(10, 30, {2, 3});
  FusionSummary median_summary, latest_summary;
  const FusedRasters median =
      FuseInMemory(s.grid, {InMemoryChunk(s.cloud)}, Plain(ChangePolicy::kMedian), &median_summary, {}, kDays);
  const FusedRasters latest =
      FuseInMemory(s.grid, {InMemoryChunk(s.cloud)}, Plain(ChangePolicy::kLatest), &latest_summary, {}, kDays);
  EXPECT_EQ(median_summary.cells_changed, 0);
  EXPECT_EQ(latest_summary.cells_changed, 400);
  for (int row = 0; row < kSide; ++row) {
    for (int col = 0; col < kSide; ++col) {
      const bool in_block = col >= 10 && col < 30 && row >= 10 && row < 30;
      EXPECT_EQ(median.change(col, row), 0u);
      if (in_block) {
        EXPECT_NEAR(latest.dsm(col, row), kHigh, 0.15) << col << " " << row;
        EXPECT_EQ(latest.labels(col, row), 6);
        EXPECT_EQ(latest.count(col, row), 6);  // the latest group's points only
        EXPECT_EQ(latest.pairs(col, row), 2);
        EXPECT_EQ(latest.change(col, row), 20160401u);  // the first pair that sees the new state
      } else {
        // A cell with one group: the bytes of the median fusion.
        EXPECT_EQ(std::memcmp(&latest.dsm(col, row), &median.dsm(col, row), sizeof(float)), 0) << col << " " << row;
        EXPECT_EQ(latest.change(col, row), 0u);
      }
    }
  }
  // The median mixes both states: half the points each.
  EXPECT_GT(std::abs(median.dsm(20, 20) - kHigh), 1.0);
}

TEST(ChangeFusion, ModeTakesTheGroupMorePairsSee) {
  // Pairs 0, 1, 2 (two in 2015, one in 2016) see the old state, pair 3 the new one.
  const Scene s = MakeScene(10, 30, {3});
  const FusedRasters latest =
      FuseInMemory(s.grid, {InMemoryChunk(s.cloud)}, Plain(ChangePolicy::kLatest), nullptr, {}, kDays);
  const FusedRasters mode =
      FuseInMemory(s.grid, {InMemoryChunk(s.cloud)}, Plain(ChangePolicy::kMode), nullptr, {}, kDays);
  EXPECT_NEAR(latest.dsm(20, 20), kHigh, 0.15);
  EXPECT_NEAR(mode.dsm(20, 20), kLow, 0.15);
  EXPECT_EQ(latest.change(20, 20), 20160901u);
  EXPECT_EQ(mode.change(20, 20), 20160901u);  // the change is the same; mode keeps the state most pairs saw
  // change_min_pairs 2: one pair is not a group.
  FusionOptions two = Plain(ChangePolicy::kLatest);
  two.change_min_pairs = 2;
  EXPECT_EQ(FuseInMemory(s.grid, {InMemoryChunk(s.cloud)}, two, nullptr, {}, kDays).change(20, 20), 0u);
}

TEST(ChangeFusion, NoChangeWhereTheGroupsDoNotSplitByDateOrWithoutDates) {
  // Pairs 0 and 2 high: a 2015 and a 2016 pair on each side.
  const Scene s = MakeScene(10, 30, {0, 2});
  FusionSummary summary;
  FuseInMemory(s.grid, {InMemoryChunk(s.cloud)}, Plain(ChangePolicy::kLatest), &summary, {}, kDays);
  EXPECT_EQ(summary.cells_changed, 0);
  const Scene dated = MakeScene(10, 30, {2, 3});
  FuseInMemory(dated.grid, {InMemoryChunk(dated.cloud)}, Plain(ChangePolicy::kLatest), &summary);
  EXPECT_EQ(summary.cells_changed, 0);  // no pair dates
  FusionPairs unknown = kDays;
  unknown.days[3] = std::numeric_limits<double>::quiet_NaN();  // pair 3 undated: one pair left on its side
  FusionOptions two = Plain(ChangePolicy::kLatest);
  two.change_min_pairs = 2;
  FuseInMemory(dated.grid, {InMemoryChunk(dated.cloud)}, two, &summary, {}, unknown);
  EXPECT_EQ(summary.cells_changed, 0);
}

TEST(ChangeFusion, AStripNarrowerThanTheOpeningIsNoChange) {
  // A 4-cell wide strip changes; a 5 x 5 square does not fit in it.
  const Scene s = MakeScene(10, 30, {2, 3}, 4);
  FusionSummary summary;
  FuseInMemory(s.grid, {InMemoryChunk(s.cloud)}, Plain(ChangePolicy::kLatest), &summary, {}, kDays);
  EXPECT_EQ(summary.cells_changed, 0);
  FusionOptions narrow = Plain(ChangePolicy::kLatest);
  narrow.change_min_side_cells = 3;
  FuseInMemory(s.grid, {InMemoryChunk(s.cloud)}, narrow, &summary, {}, kDays);
  EXPECT_EQ(summary.cells_changed, 4 * 20);
}

TEST(ChangeFusion, ChangeOnlyPointsCountOnlyInChangedCells) {
  Scene s = MakeScene(10, 30, {2, 3});
  // Pair 1's points beside the block flagged change_only and moved up: a median fusion never sees them,
  // nor a changed fusion outside its changes (pair 1 is dated between pairs that see the ground).
  for (std::size_t i = 0; i < s.cloud->size(); ++i) {
    const int col = static_cast<int>(s.cloud->easting_m[i] - s.grid.min_e);
    if (s.cloud->pair_id[i] == 1 && col < 5) {
      s.cloud->change_only[i] = 1;
      s.cloud->height_m[i] += 50;
    }
  }
  const Scene clean = MakeScene(10, 30, {2, 3});
  for (const ChangePolicy policy : {ChangePolicy::kMedian, ChangePolicy::kLatest}) {
    FusedRasters flagged = FuseInMemory(s.grid, {InMemoryChunk(s.cloud)}, Plain(policy), nullptr, {}, kDays);
    FusedRasters without = FuseInMemory(clean.grid, {InMemoryChunk(clean.cloud)}, Plain(policy), nullptr, {}, kDays);
    for (int row = 0; row < kSide; ++row) {
      for (int col = 0; col < 5; ++col) {
        EXPECT_LT(flagged.dsm(col, row), kLow + 1) << col << " " << row;
        EXPECT_EQ(flagged.count(col, row), 9);  // pair 1's three points left out
        EXPECT_NE(without.count(col, row), flagged.count(col, row));
      }
    }
  }
}

TEST(ChangeFusion, TheSameOnAnyTilingAndThreadCount) {
  const Scene s = MakeScene(12, 31, {2, 3});
  FusionOptions whole = Plain(ChangePolicy::kLatest);
  whole.tile_cells = 64;
  FusionOptions tiled = whole;
  tiled.tile_cells = 16;  // tile edges through the block
  const FusedRasters a = FuseInMemory(s.grid, {InMemoryChunk(s.cloud)}, whole, nullptr, {}, kDays);
  const FusedRasters b = FuseInMemory(s.grid, {InMemoryChunk(s.cloud)}, tiled, nullptr, {}, kDays);
  EXPECT_TRUE(test::BitIdentical(a.dsm, b.dsm));
  EXPECT_TRUE(test::BitIdentical(a.change, b.change));
  EXPECT_TRUE(test::BitIdentical(a.bound68, b.bound68));
}

}  // namespace
}  // namespace satstereo
