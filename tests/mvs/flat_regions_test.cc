// Flat regions on a hand-made fused grid: which cells form a region, which regions are flattened, and
// the height they take.

#include "satstereo/mvs/flat_regions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "satstereo/core/error.h"
#include "test_support.h"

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
  EXPECT_TRUE(test::CheckRefuses(o, "0"));
  o.labels = {9};
  o.min_cells = 0;
  EXPECT_TRUE(test::CheckRefuses(o, "min_cells"));
  EXPECT_THROW(FlattenRegions(o, &r), Error);
}

// A random grid with regions of two listed labels that wind across tile edges and corners.
FusedRasters RandomScene(int width, int height, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  FusedRasters r;
  r.dsm = Image<float>(width, height);
  r.labels = Image<std::uint8_t>(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      // Blobs from two sines, thin enough that diagonal-only contacts occur.
      const float a = std::sin(x * 0.21f + seed) + std::cos(y * 0.17f - seed) + 0.3f * u(rng);
      r.labels(x, y) = a > 0.9f ? 9 : a < -1.2f ? 17 : 2;
      r.dsm(x, y) = u(rng) < 0.05f ? std::numeric_limits<float>::quiet_NaN() : 50.0f + 20.0f * u(rng);
    }
  }
  return r;
}

FusedRasters Window(const FusedRasters& r, int col0, int row0, int width, int height) {
  FusedRasters t;
  t.col0 = col0;
  t.row0 = row0;
  t.dsm = Image<float>(width, height);
  t.labels = Image<std::uint8_t>(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      t.dsm(x, y) = r.dsm(col0 + x, row0 + y);
      t.labels(x, y) = r.labels(col0 + x, row0 + y);
    }
  }
  return t;
}

TEST(TiledFlatRegions, EqualsTheWholeGridToTheBitOnOddTilings) {
  FlatRegionOptions o;
  o.labels = {9, 17};
  o.min_cells = 30;
  for (const unsigned seed : {1u, 2u, 3u}) {
    for (const int tile : {7, 16, 33}) {
      const int width = 101, height = 77;  // odd: the last row and column of tiles are cut
      FusedRasters whole = RandomScene(width, height, seed);
      std::vector<FusedRasters> tiles;
      for (int row0 = 0; row0 < height; row0 += tile) {
        for (int col0 = 0; col0 < width; col0 += tile) {
          tiles.push_back(Window(whole, col0, row0, std::min(tile, width - col0), std::min(tile, height - row0)));
        }
      }
      const FlatRegionSummary expected = FlattenRegions(o, &whole);
      ASSERT_GT(expected.regions, 2) << "the scene must hold regions to flatten";
      TiledFlatRegions tiled(o, width);
      for (std::size_t i = tiles.size(); i-- > 0;) tiled.Scan(tiles[i]);  // any order
      tiled.Join();
      int refined = 0;
      for (const FusedRasters& t : tiles) {
        if (tiled.NeedsRefine(t.col0, t.row0)) {
          tiled.Refine(t);
          ++refined;
        }
      }
      EXPECT_GT(refined, 0);
      EXPECT_LE(refined, static_cast<int>(tiles.size()));
      const FlatRegionSummary got = tiled.Resolve();
      EXPECT_EQ(got.regions, expected.regions);
      EXPECT_EQ(got.cells, expected.cells);
      EXPECT_EQ(got.heights, expected.heights);
      for (FusedRasters& t : tiles) {
        tiled.Apply(&t);
        for (int y = 0; y < t.dsm.height(); ++y) {
          for (int x = 0; x < t.dsm.width(); ++x) {
            const float a = t.dsm(x, y), b = whole.dsm(t.col0 + x, t.row0 + y);
            ASSERT_EQ(std::memcmp(&a, &b, sizeof(float)), 0)
                << "seed " << seed << " tile " << tile << " cell " << t.col0 + x << ", " << t.row0 + y;
          }
        }
      }
    }
  }
}

TEST(TiledFlatRegions, ResolveWithoutRefineIsRefused) {
  FlatRegionOptions o;
  o.labels = {9, 17};
  o.min_cells = 30;
  const FusedRasters whole = RandomScene(101, 77, 1);
  TiledFlatRegions tiled(o, 101);
  tiled.Scan(whole);
  tiled.Join();
  ASSERT_TRUE(tiled.NeedsRefine(0, 0));
  EXPECT_THROW(tiled.Resolve(), Error);
  EXPECT_THROW(tiled.Scan(whole), Error);  // the regions are joined: no more tiles
}

}  // namespace
}  // namespace satstereo
