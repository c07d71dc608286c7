// Multi-view stereo on a synthetic city with ground truth: triangulation of the true disparity, fusion
// of several pairs (true disparities, then SGM), labels, co-registration, hole filling, determinism.

#include "satstereo/mvs/fusion.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <tuple>

#include "satstereo/eval/construction_site.h"
#include "satstereo/eval/dsm_metrics.h"
#include "satstereo/io/image_metadata.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/mvs/fusion_files.h"
#include "satstereo/mvs/label_consistency.h"
#include "satstereo/mvs/pair_selection.h"
#include "satstereo/mvs/triangulation.h"
#include "satstereo/rectify/ground_truth_disparity.h"
#include "satstereo/rectify/rectification.h"
#include "satstereo/rectify/resample.h"
#include "satstereo/sgm/sgm.h"
#include "satstereo/synth/dataset.h"
#include "test_support.h"

namespace satstereo {
namespace {

// A plane with one point per cell, a one-cell hole, a 2 x 2 hole and no points in the last column:
// the holes take the median of their neighbours' points (on a plane, its height at the centre), the
// column beside the data stays empty (3 neighbours of 8), and min_neighbours = 0 turns it off.
TEST(NeighbourRasterization, FillsGapsInsideTheDataNotBesideIt) {
  const UtmZone zone = UtmZoneFromEpsg(32631);
  const FusionGrid grid = MakeFusionGrid(zone, {500000, 4000000, 500010, 4000010}, 1.0);
  ASSERT_EQ(grid.width, 10);
  ASSERT_EQ(grid.height, 10);
  const auto plane = [&](int col, int row) { return 100.0 + 2.0 * col - 0.5 * row; };
  auto cloud = std::make_shared<PointCloud>();
  cloud->crs = zone;
  for (int row = 0; row < 10; ++row) {
    for (int col = 0; col < 9; ++col) {
      if ((col == 4 && row == 4) || (col >= 6 && col <= 7 && row >= 2 && row <= 3)) continue;
      cloud->Add(grid.min_e + col + 0.5, grid.max_n - row - 0.5, plane(col, row), 6, 100, 1.0f, 0.0f, 0);
    }
  }
  FusionSummary summary;
  const FusedRasters fused = FuseInMemory(grid, {InMemoryChunk(cloud)}, {}, &summary);
  EXPECT_NEAR(fused.dsm(4, 4), plane(4, 4), 1e-4);
  EXPECT_EQ(fused.count(4, 4), 0);
  EXPECT_EQ(fused.labels(4, 4), 6);
  for (int row = 2; row <= 3; ++row) {
    for (int col = 6; col <= 7; ++col) {
      EXPECT_TRUE(std::isfinite(fused.dsm(col, row))) << col << " " << row;
      EXPECT_NEAR(fused.dsm(col, row), plane(col, row), 2.1) << col << " " << row;  // one-sided neighbours
    }
  }
  for (int row = 0; row < 10; ++row) EXPECT_TRUE(std::isnan(fused.dsm(9, row))) << row;
  EXPECT_EQ(summary.cells_from_neighbours, 5);
  EXPECT_EQ(summary.cells_valid, 90 - 5 + 5);
  EXPECT_EQ(fused.count(3, 4), 1);  // cells with points keep their own

  FusionOptions off;
  off.min_neighbours = 0;
  FusionSummary plain;
  const FusedRasters unfilled = FuseInMemory(grid, {InMemoryChunk(cloud)}, off, &plain);
  EXPECT_TRUE(std::isnan(unfilled.dsm(4, 4)));
  EXPECT_EQ(plain.cells_from_neighbours, 0);
  EXPECT_EQ(plain.cells_valid, 85);
}

// The ortho image is the median intensity of each cell's own points, whatever their order or
// pairs; a cell without points is NaN; the rasters written describe their bands.
TEST(Ortho, IsTheMedianIntensityOfTheCellsPoints) {
  const UtmZone zone = UtmZoneFromEpsg(32631);
  const FusionGrid grid = MakeFusionGrid(zone, {500000, 4000000, 500004, 4000004}, 1.0);
  auto cloud = std::make_shared<PointCloud>();
  cloud->crs = zone;
  const auto add = [&](int col, int row, double h, float intensity, std::uint16_t pair) {
    cloud->Add(grid.min_e + col + 0.5, grid.max_n - row - 0.5, h, 6, intensity, 1.0f, 0.0f, pair);
  };
  // Cell (1, 1): intensities 700, 50, 300 from three pairs; the median is 300, not the mean 350,
  // nor the intensity of the median height (50).
  add(1, 1, 10.0, 700, 0);
  add(1, 1, 11.0, 50, 1);
  add(1, 1, 12.0, 300, 2);
  add(2, 3, 5.0, 1234, 0);
  FusionOptions options;
  options.min_neighbours = 0;
  FusionSummary summary;
  const FusedRasters fused = FuseInMemory(grid, {InMemoryChunk(cloud)}, options, &summary);
  EXPECT_EQ(fused.ortho(1, 1), 300.0f);
  EXPECT_EQ(fused.ortho(2, 3), 1234.0f);
  EXPECT_TRUE(std::isnan(fused.ortho(0, 0)));

  test::TempDir dir;
  WriteFusedRasters(dir.path(), grid, fused);
  const RasterDataset ortho(dir.File("ortho.tif"));
  EXPECT_EQ(ortho.Read<float>()(1, 1), 300.0f);
  const ImageMetadata dsm = ReadImageMetadata(dir.File("dsm.tif"));
  ASSERT_EQ(dsm.band_descriptions.size(), 1u);
  EXPECT_NE(dsm.band_descriptions[0].find("WGS 84 ellipsoid"), std::string::npos) << dsm.band_descriptions[0];
  EXPECT_EQ(dsm.band_units, std::vector<std::string>{"m"});
}

// One point per cell on a plane, with one cell's point 30 m off (a gross error) and one cell holding 6
// points of another label 2 m higher: with support_below 6, the single-point cells take the median of
// their 3 x 3 neighbourhood (the outlier is voted down and does not spread), the 6-point cell keeps
// its own median, and labels and counts stay the cells' own; with 0 every cell keeps its own point.
TEST(HeightSupport, SparseCellsTakeTheirNeighbourhoodsMedian) {
  const UtmZone zone = UtmZoneFromEpsg(32631);
  const FusionGrid grid = MakeFusionGrid(zone, {500000, 4000000, 500009, 4000009}, 1.0);
  const auto plane = [](int col, int row) { return 20.0 + 0.5 * col + 0.25 * row; };
  auto cloud = std::make_shared<PointCloud>();
  cloud->crs = zone;
  for (int row = 0; row < 9; ++row) {
    for (int col = 0; col < 9; ++col) {
      const double e = grid.min_e + col + 0.5, n = grid.max_n - row - 0.5;
      if (col == 6 && row == 6) {
        for (int i = 0; i < 6; ++i) cloud->Add(e, n, plane(col, row) + 2.0 + 0.1 * i, 5, 100, 1.0f, 0.0f, 0);
        continue;
      }
      cloud->Add(e, n, plane(col, row) + (col == 3 && row == 3 ? 30.0 : 0.0), 2, 100, 1.0f, 0.0f, 0);
    }
  }
  FusionOptions o;
  o.support_below = 6;
  const FusedRasters fused = FuseInMemory(grid, {InMemoryChunk(cloud)}, o);
  // The outlier is voted down by its 8 neighbours, and does not spread: in its window and its
  // neighbours' it is the largest value, which moves the median by one step of the plane (0.25 m).
  EXPECT_NEAR(fused.dsm(3, 3), plane(3, 3) + 0.25, 1e-4);
  EXPECT_EQ(fused.count(3, 3), 1);
  for (const auto& [col, row] : {std::pair{2, 2}, std::pair{4, 3}, std::pair{3, 4}, std::pair{4, 4}}) {
    EXPECT_LE(std::abs(fused.dsm(col, row) - plane(col, row)), 0.25 + 1e-4) << col << " " << row;
  }
  // Away from both, a 3 x 3 window of a plane is symmetric: its median is the centre's height.
  for (const auto& [col, row] : {std::pair{1, 6}, std::pair{7, 1}, std::pair{4, 7}}) {
    EXPECT_NEAR(fused.dsm(col, row), plane(col, row), 1e-4) << col << " " << row;
  }
  EXPECT_NEAR(fused.dsm(6, 6), plane(6, 6) + 2.25, 1e-4);  // its own 6 points: median of +2.0 .. +2.5
  EXPECT_EQ(fused.labels(6, 6), 5);
  EXPECT_EQ(fused.count(6, 6), 6);
  // Beside it a 1-point cell sees 8 plane points and those 6: its median is still on the plane side.
  EXPECT_EQ(fused.labels(5, 6), 2);
  EXPECT_LT(std::abs(fused.dsm(5, 6) - plane(5, 6)), 1.0);

  o.support_below = 0;
  const FusedRasters own = FuseInMemory(grid, {InMemoryChunk(cloud)}, o);
  EXPECT_NEAR(own.dsm(3, 3), plane(3, 3) + 30.0, 1e-4);
  EXPECT_NEAR(own.dsm(2, 2), plane(2, 2), 1e-4);
}

// Ground sloping 5 cm per cell east (3 ground points a cell), a 10 x 10 building at 65 m, and east of it
// what a census window's fattening leaves: 3 columns of ground-labelled points at roof height (two per
// cell beside one true ground point), then a column of them alone. The ground filter drops exactly
// those, so the 3 columns take the ground's height and the last is empty; the roof keeps its height.
// Off, or where there are too few ground points for a terrain, nothing is dropped.
TEST(GroundFilter, DropsGroundPointsAtRoofHeightBesideABuilding) {
  const UtmZone zone = UtmZoneFromEpsg(32631);
  const FusionGrid grid = MakeFusionGrid(zone, {500000, 4000000, 500030, 4000030}, 0.5);
  ASSERT_EQ(grid.width, 60);
  const auto ground = [](int col) { return 50.0 + 0.05 * col; };
  const auto building = [](int col, int row) { return col >= 20 && col < 30 && row >= 20 && row < 30; };
  auto cloud = std::make_shared<PointCloud>();
  cloud->crs = zone;
  int fattened = 0;
  for (int row = 0; row < 60; ++row) {
    for (int col = 0; col < 60; ++col) {
      const double e = grid.min_e + 0.5 * col + 0.25, n = grid.max_n - 0.5 * row - 0.25;
      if (building(col, row)) {
        for (int i = 0; i < 3; ++i) cloud->Add(e, n, 65.0, 6, 100, 1.0f, 0.0f, 0);
        continue;
      }
      const bool beside = row >= 20 && row < 30 && col >= 30 && col <= 33;
      if (beside) {
        for (int i = 0; i < 2; ++i, ++fattened) cloud->Add(e, n, 65.0 - 0.1 * i, 2, 100, 1.0f, 0.0f, 1);
        if (col < 33) cloud->Add(e, n, ground(col), 2, 100, 1.0f, 0.0f, 2);
        continue;
      }
      for (int i = 0; i < 3; ++i) cloud->Add(e, n, ground(col), 2, 100, 1.0f, 0.0f, static_cast<std::uint16_t>(i));
    }
  }
  FusionOptions o;
  o.min_neighbours = 0;
  o.ground_labels = {2};
  o.ground_max_above_m = 1.0;
  o.tile_cells = 16;  // the terrain crosses tiles
  FusionSummary summary;
  const FusedRasters fused = FuseInMemory(grid, {InMemoryChunk(cloud)}, o, &summary);
  EXPECT_EQ(summary.ground_points_dropped, fattened);
  for (int row = 20; row < 30; ++row) {
    for (int col = 20; col < 30; ++col) EXPECT_FLOAT_EQ(fused.dsm(col, row), 65.0f) << col << " " << row;
    for (int col = 30; col < 33; ++col) EXPECT_NEAR(fused.dsm(col, row), ground(col), 1e-4) << col << " " << row;
    EXPECT_TRUE(std::isnan(fused.dsm(33, row))) << row;
  }
  EXPECT_NEAR(fused.dsm(45, 45), ground(45), 1e-4);

  o.ground_labels.clear();
  FusionSummary off;
  const FusedRasters unfiltered = FuseInMemory(grid, {InMemoryChunk(cloud)}, o, &off);
  EXPECT_EQ(off.ground_points_dropped, 0);
  EXPECT_NEAR(unfiltered.dsm(31, 25), 65.0 - 0.1, 1e-4);  // 2 of its 3 points at roof height

  // Only the building and its fattened strip: no terrain, nothing dropped.
  auto sparse = std::make_shared<PointCloud>();
  sparse->crs = zone;
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    if (cloud->height_m[i] > 60) {
      sparse->Add(cloud->easting_m[i], cloud->northing_m[i], cloud->height_m[i], cloud->label[i], 100, 1.0f, 0.0f, 0);
    }
  }
  o.ground_labels = {2};
  FusionSummary none;
  FuseInMemory(grid, {InMemoryChunk(sparse)}, o, &none);
  EXPECT_EQ(none.ground_points_dropped, 0);
}

// One cell with 2 confident ground points (50, 51 m) and 3 weak building points at roof height
// (64 - 66 m, a wall's points thrown beside it): the vote says ground, and height_from_label takes
// the ground points' median where the median of all five is a roof's. Unlabelled points are unchanged.
TEST(HeightFromLabel, TakesTheHeightOfTheCellsLabel) {
  const UtmZone zone = UtmZoneFromEpsg(32631);
  const FusionGrid grid = MakeFusionGrid(zone, {500000, 4000000, 500001, 4000001}, 1.0);
  ASSERT_EQ(grid.width, 1);
  auto cloud = std::make_shared<PointCloud>(), unlabelled = std::make_shared<PointCloud>();
  cloud->crs = unlabelled->crs = zone;
  const double e = grid.min_e + 0.5, n = grid.max_n - 0.5;
  for (const auto& [h, label, confidence] :
       {std::tuple{50.0, 2, 1.0f}, std::tuple{51.0, 2, 1.0f}, std::tuple{64.0, 6, 0.3f}, std::tuple{65.0, 6, 0.3f},
        std::tuple{66.0, 6, 0.3f}}) {
    cloud->Add(e, n, h, static_cast<std::uint8_t>(label), 100, confidence, 0.0f, 0);
    unlabelled->Add(e, n, h, kNoLabel, 100, confidence, 0.0f, 0);
  }
  FusionOptions o;
  o.label_fusion = LabelFusion::kWeightedVote;
  const FusedRasters all = FuseInMemory(grid, {InMemoryChunk(cloud)}, o);
  EXPECT_EQ(all.labels(0, 0), 2);
  EXPECT_FLOAT_EQ(all.dsm(0, 0), 64.0f);
  o.height_from_label = true;
  const FusedRasters by_label = FuseInMemory(grid, {InMemoryChunk(cloud)}, o);
  EXPECT_EQ(by_label.labels(0, 0), 2);
  EXPECT_FLOAT_EQ(by_label.dsm(0, 0), 50.5f);
  EXPECT_FLOAT_EQ(by_label.mad(0, 0), 0.5f);
  EXPECT_EQ(by_label.count(0, 0), 5);  // the count stays the cell's
  EXPECT_FLOAT_EQ(FuseInMemory(grid, {InMemoryChunk(unlabelled)}, o).dsm(0, 0), 64.0f);
}

// Two cells with the same ten points, 1 - 10 m, labelled tree in one and building in the other: with
// canopy_labels {5} the crown takes the 0.8 quantile (8.2 m, between the 8th and 9th of ten) and the
// roof keeps the median (5.5 m); without height_from_label the rule has no labelled heights to use.
TEST(Canopy, CrownsTakeAnUpperQuantileOfTheirPoints) {
  const UtmZone zone = UtmZoneFromEpsg(32631);
  const FusionGrid grid = MakeFusionGrid(zone, {500000, 4000000, 500002, 4000001}, 1.0);
  ASSERT_EQ(grid.width, 2);
  auto cloud = std::make_shared<PointCloud>();
  cloud->crs = zone;
  for (int k = 10; k >= 1; --k) {
    cloud->Add(grid.min_e + 0.5, grid.max_n - 0.5, k, 5, 100, 1.0f, 0.0f, 0);
    cloud->Add(grid.min_e + 1.5, grid.max_n - 0.5, k, 6, 100, 1.0f, 0.0f, 0);
  }
  FusionOptions o;
  o.height_from_label = true;
  o.canopy_labels = {5};
  const FusedRasters fused = FuseInMemory(grid, {InMemoryChunk(cloud)}, o);
  EXPECT_EQ(fused.labels(0, 0), 5);
  EXPECT_FLOAT_EQ(fused.dsm(0, 0), 8.2f);
  EXPECT_FLOAT_EQ(fused.mad(0, 0), 2.7f);  // |h - 8.2| over 1..10: (2.2 + 3.2) / 2
  EXPECT_FLOAT_EQ(fused.dsm(1, 0), 5.5f);
  o.canopy_quantile = 1.0;
  EXPECT_FLOAT_EQ(FuseInMemory(grid, {InMemoryChunk(cloud)}, o).dsm(0, 0), 10.0f);
  o.canopy_quantile = 0.0;
  EXPECT_FLOAT_EQ(FuseInMemory(grid, {InMemoryChunk(cloud)}, o).dsm(0, 0), 1.0f);
  o.height_from_label = false;
  o.canopy_quantile = 0.8;
  EXPECT_FLOAT_EQ(FuseInMemory(grid, {InMemoryChunk(cloud)}, o).dsm(0, 0), 5.5f);
  o.canopy_quantile = 1.5;
  EXPECT_TRUE(test::CheckRefuses(o, "canopy_quantile"));
}

// Pair agreement: a cell with two pairs at 10 m (one point each) and a third at 20 m (five points)
// takes 10 m; with it off, the median of all seven points is 20 m. Two pairs that disagree, or all
// pairs agreeing, change nothing.
TEST(PairAgreement, APairThatNoOtherPairConfirmsIsLeftOut) {
  const UtmZone zone = UtmZoneFromEpsg(32631);
  const FusionGrid grid = MakeFusionGrid(zone, {500000, 4000000, 500003, 4000001}, 1.0);
  ASSERT_EQ(grid.width, 3);
  auto cloud = std::make_shared<PointCloud>();
  cloud->crs = zone;
  const auto add = [&](int cell, double h, std::uint16_t pair) {
    cloud->Add(grid.min_e + cell + 0.5, grid.max_n - 0.5, h, 2, 100, 1.0f, 0.0f, pair);
  };
  add(0, 10.0, 0);
  add(0, 10.4, 1);
  for (int k = 0; k < 5; ++k) add(0, 20.0 + 0.1 * k, 2);
  add(1, 10.0, 0);  // two pairs 10 m apart: no agreement, both kept
  add(1, 20.0, 1);
  add(1, 20.5, 1);
  for (int k = 0; k < 3; ++k) add(2, 30.0 + 0.2 * k, static_cast<std::uint16_t>(k));  // all agree
  FusionOptions o;
  const FusedRasters plain = FuseInMemory(grid, {InMemoryChunk(cloud)}, o);
  EXPECT_FLOAT_EQ(plain.dsm(0, 0), 20.1f);
  o.pair_agreement_m = 1.0;
  const FusedRasters agreed = FuseInMemory(grid, {InMemoryChunk(cloud)}, o);
  EXPECT_FLOAT_EQ(agreed.dsm(0, 0), 10.2f);  // the median of 10 and 10.4
  EXPECT_EQ(agreed.count(0, 0), 7);          // the cell's points and pairs stay its own
  EXPECT_EQ(agreed.pairs(0, 0), 3);
  EXPECT_FLOAT_EQ(agreed.dsm(1, 0), plain.dsm(1, 0));
  EXPECT_FLOAT_EQ(agreed.dsm(2, 0), plain.dsm(2, 0));
  o.pair_agreement_m = 0.3;  // 10 and 10.4 no longer agree
  EXPECT_FLOAT_EQ(FuseInMemory(grid, {InMemoryChunk(cloud)}, o).dsm(0, 0), 20.1f);
  o.pair_agreement_m = -1;
  EXPECT_TRUE(test::CheckRefuses(o, "pair_agreement_m"));
}

// A 12 x 12 block of data in a 20 x 20 grid, heights rising east, with a 4 x 4 hole (a building's
// occlusion shadow) and the rest empty: the hole takes the lowest cell that encloses it (the one west
// of its row, or the lowest diagonal end) and that cell's label; nothing beyond the block's edges or
// corners is filled, however close; a hole wider than max_hole_cells stays.
TEST(HoleFilling, FillsEnclosedHolesNotBeyondTheEdges) {
  const UtmZone zone = UtmZoneFromEpsg(32631);
  const FusionGrid grid = MakeFusionGrid(zone, {500000, 4000000, 500020, 4000020}, 1.0);
  const auto height = [](int col, int row) { return 50.0 + 1.0 * col + 0.25 * row; };
  const auto in_hole = [](int col, int row) { return col >= 6 && col <= 9 && row >= 6 && row <= 9; };
  auto cloud = std::make_shared<PointCloud>();
  cloud->crs = zone;
  for (int row = 2; row < 14; ++row) {
    for (int col = 2; col < 14; ++col) {
      if (in_hole(col, row)) continue;
      cloud->Add(grid.min_e + col + 0.5, grid.max_n - row - 0.5, height(col, row), col < 6 ? 2 : 6, 100, 1.0f, 0.0f, 0);
    }
  }
  FusionOptions o;
  o.min_neighbours = 0;
  o.fill_holes = true;
  o.max_hole_cells = 5;
  FusionSummary summary;
  const FusedRasters fused = FuseInMemory(grid, {InMemoryChunk(cloud)}, o, &summary);
  EXPECT_EQ(summary.cells_filled, 16);
  for (int row = 0; row < 20; ++row) {
    for (int col = 0; col < 20; ++col) {
      const bool data = col >= 2 && col < 14 && row >= 2 && row < 14;
      if (!data) {
        ASSERT_TRUE(std::isnan(fused.dsm(col, row))) << col << " " << row;
        continue;
      }
      if (!in_hole(col, row)) {
        ASSERT_EQ(fused.filled(col, row), 0);
        continue;
      }
      ASSERT_EQ(fused.filled(col, row), 1) << col << " " << row;
      ASSERT_EQ(fused.count(col, row), 0);
      // Heights rise east and south: the lowest end is the row's west end (column 5) or, nearer the
      // top, the north-west diagonal's, whichever is lower; both carry label 2.
      double lowest = height(5, row);
      for (int step = 1; step <= 5; ++step) {
        if (!in_hole(col - step, row - step)) {
          lowest = std::min(lowest, height(col - step, row - step));
          break;
        }
      }
      ASSERT_NEAR(fused.dsm(col, row), lowest, 1e-4) << col << " " << row;
      ASSERT_EQ(fused.labels(col, row), 2);
    }
  }
  // Within 1 cell, a cell of the hole sees valid cells on both sides of one line at most (its corner).
  o.max_hole_cells = 1;
  const FusedRasters narrow = FuseInMemory(grid, {InMemoryChunk(cloud)}, o, &summary);
  EXPECT_EQ(summary.cells_filled, 0);
  EXPECT_TRUE(std::isnan(narrow.dsm(7, 7)));
}

// One rectified pair of the synthetic set and its clouds.
struct PairData {
  int first = 0, second = 0;
  std::shared_ptr<PointCloud> truth;  // from the true disparity, true labels
  std::shared_ptr<PointCloud> sgm;    // from SGM, true labels
};

class SyntheticCity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    SynthOptions o;
    o.preset = "tiny";
    o.aoi_m = 160;
    o.views = 5;
    o.seed = 7;
    const SynthSummary summary = GenerateDataset(o, dir_->path());
    std::ifstream manifest_file(dir_->File("manifest.json"));
    const nlohmann::json manifest = nlohmann::json::parse(manifest_file);
    const UtmZone zone = UtmZoneFromEpsg(std::stoi(manifest["scene"]["crs"].get<std::string>().substr(5)));
    const double hmin = manifest["scene"]["height_range_m"][0].get<double>() - 2;
    const double hmax = manifest["scene"]["height_range_m"][1].get<double>() + 2;

    // The fusion grid is the AOI's; the truth (a larger scene) is cropped to it.
    const auto& aoi = manifest["scene"]["aoi_utm"];
    grid_ = new FusionGrid(MakeFusionGrid(zone, {aoi[0], aoi[1], aoi[2], aoi[3]}, 0.5));
    const RasterDataset truth(dir_->File("gt/dsm.tif"));
    const auto gt = *truth.geotransform();
    const PixelWindow crop{static_cast<int>(std::lround((grid_->min_e - gt[0]) / gt[1])),
                           static_cast<int>(std::lround((gt[3] - grid_->max_n) / gt[1])), grid_->width, grid_->height};
    truth_ = new Image<float>(truth.Read<float>(1, crop));
    truth_labels_ = new Image<std::uint8_t>(RasterDataset(dir_->File("gt/labels.tif")).Read<std::uint8_t>(1, crop));

    // The pairs pair selection keeps (all of them in range), as the pipeline would.
    views_ = new std::vector<ViewInfo>;
    view_labels_ = new std::vector<Image<std::uint8_t>>;
    std::vector<ViewInfo>& views = *views_;
    for (const SynthView& v : summary.views) {
      view_labels_->push_back(RasterDataset(dir_->File(v.labels)).Read<std::uint8_t>(1));
      ViewInfo info;
      info.name = v.name;
      info.rpc = ReadImageRpc(dir_->File(v.image));
      info.width = v.width;
      info.height = v.height;
      info.time_days = DaysSinceEpoch(v.time.year, v.time.month, v.time.day, v.time.hour, v.time.minute, v.time.second);
      info.sun_azimuth_deg = v.sun.azimuth_deg;
      info.sun_elevation_deg = v.sun.elevation_deg;
      views.push_back(info);
    }
    double lon0, lat0, lon1, lat1;
    UtmToGeodetic({grid_->min_e, grid_->max_n - grid_->height * grid_->resolution_m}, zone, &lon0, &lat0);
    UtmToGeodetic({grid_->min_e + grid_->width * grid_->resolution_m, grid_->max_n}, zone, &lon1, &lat1);
    const PairSelection selection = SelectPairs(views, {lon0, lon1, lat0, lat1, hmin, hmax});
    for (const PairFigures& f : selection.pairs) {
      std::printf("pair %d-%d: angle %.1f, incidences %.1f %.1f, overlap %.2f, gap %.0f d, cost %.2f: %s\n", f.first,
                  f.second, f.intersection_deg, f.incidence_first_deg, f.incidence_second_deg, f.overlap,
                  f.gap_days.value_or(-1), f.cost, f.reason.c_str());
    }
    const DsmSurface dsm(dir_->File("gt/dsm.tif"));
    pairs_ = new std::vector<PairData>;
    for (const int k : selection.selected) {
      const PairFigures& f = selection.pairs[static_cast<std::size_t>(k)];
      const SynthView& a = summary.views[static_cast<std::size_t>(f.first)];
      const SynthView& b = summary.views[static_cast<std::size_t>(f.second)];
      const RpcModel& left = views[static_cast<std::size_t>(f.first)].rpc;
      const RpcModel& right = views[static_cast<std::size_t>(f.second)].rpc;
      const PixelWindow tile{8, 8, a.width - 16, a.height - 16};
      const Rectification r = ComputeRectification(left, right, tile, hmin, hmax, {}, b.width, b.height);
      const RasterDataset left_image(dir_->File(a.image)), right_image(dir_->File(b.image));
      Image<std::uint8_t> left_mask, right_mask;
      const Image<std::uint16_t> l = ResampleBicubic(left_image, r.left_map, r.width, r.height, &left_mask);
      const Image<std::uint16_t> rr = ResampleBicubic(right_image, r.right_map, r.width, r.height, &right_mask);
      const Image<std::uint8_t> labels =
          ResampleNearest(RasterDataset(dir_->File(a.labels)), r.left_map, r.width, r.height);
      StereoGeometry geometry{&left, &right, r.left_map, r.right_map, r.min_h_m, r.max_h_m};
      const auto id = static_cast<std::uint16_t>(pairs_->size());
      Image<float> intensity(l.width(), l.height());
      for (int y = 0; y < l.height(); ++y) {
        for (int x = 0; x < l.width(); ++x) intensity(x, y) = l(x, y);
      }
      TriangulationLayers layers;
      layers.labels = labels.view();
      layers.intensity = intensity.view();

      PairData p{f.first, f.second, nullptr, nullptr};
      const GroundTruthDisparity gt_disparity = DisparityFromDsm(r, left, right, dsm);
      p.truth =
          std::make_shared<PointCloud>(TriangulateDisparity(geometry, gt_disparity.disparity.view(), zone, id, layers));

      SgmOptions sgm;
      sgm.min_disparity = r.min_disparity;
      sgm.max_disparity = r.max_disparity;
      sgm.refine_radius = 2;
      const DisparityMaps maps = MatchStereo(l.view(), rr.view(), sgm, left_mask.view(), right_mask.view());
      layers.confidence = maps.confidence.view();
      TriangulationSummary ts;
      p.sgm = std::make_shared<PointCloud>(TriangulateDisparity(geometry, maps.left.view(), zone, id, layers, {}, &ts));
      std::printf("pair %d-%d: SGM %s; %lld points\n", f.first, f.second, maps.summary.BriefReport().c_str(),
                  static_cast<long long>(ts.triangulated));
      pairs_->push_back(p);
    }
  }
  static void TearDownTestSuite() {
    delete pairs_;
    delete view_labels_;
    delete views_;
    delete truth_labels_;
    delete truth_;
    delete grid_;
    delete dir_;
  }

  static std::vector<CloudChunk> Chunks(bool sgm, const std::vector<int>& which = {}) {
    std::vector<CloudChunk> chunks;
    for (std::size_t i = 0; i < pairs_->size(); ++i) {
      if (!which.empty() && std::find(which.begin(), which.end(), static_cast<int>(i)) == which.end()) continue;
      chunks.push_back(InMemoryChunk(sgm ? (*pairs_)[i].sgm : (*pairs_)[i].truth));
    }
    return chunks;
  }

  static DsmMetrics Evaluate(const FusedRasters& fused, bool register_dsm) {
    DsmEvalOptions o;
    o.register_dsm = register_dsm;
    o.max_shift_m = 2;
    return EvaluateDsmOnGrid(fused.dsm.view(), truth_->view(), {grid_->resolution_m, grid_->resolution_m}, o,
                             fused.labels.view(), truth_labels_->view());
  }
  // Not registered, against another truth on the grid, with labels.
  [[gnu::noinline]] static DsmMetrics EvaluateAgainst(const FusedRasters& fused, const Image<float>& truth) {
    DsmEvalOptions o;
    o.register_dsm = false;
    return EvaluateDsmOnGrid(fused.dsm.view(), truth.view(), {grid_->resolution_m, grid_->resolution_m}, o,
                             fused.labels.view(), truth_labels_->view());
  }
  // Heights only, not registered. Not inlined: GCC 12 then sees the default label list of
  // DsmEvalOptions as maybe uninitialized (a false -Wmaybe-uninitialized).
  [[gnu::noinline]] static DsmMetrics EvaluateHeights(const Image<float>& dsm) {
    DsmEvalOptions o;
    o.register_dsm = false;
    return EvaluateDsmOnGrid(dsm.view(), truth_->view(), {grid_->resolution_m, grid_->resolution_m}, o);
  }

  static test::TempDir* dir_;
  static FusionGrid* grid_;
  static Image<float>* truth_;
  static Image<std::uint8_t>* truth_labels_;
  static std::vector<PairData>* pairs_;
  static std::vector<ViewInfo>* views_;
  static std::vector<Image<std::uint8_t>>* view_labels_;  // each view's whole label image
};

test::TempDir* SyntheticCity::dir_ = nullptr;
FusionGrid* SyntheticCity::grid_ = nullptr;
Image<float>* SyntheticCity::truth_ = nullptr;
Image<std::uint8_t>* SyntheticCity::truth_labels_ = nullptr;
std::vector<PairData>* SyntheticCity::pairs_ = nullptr;
std::vector<ViewInfo>* SyntheticCity::views_ = nullptr;
std::vector<Image<std::uint8_t>>* SyntheticCity::view_labels_ = nullptr;

TEST_F(SyntheticCity, TrueDisparityReproducesTheTrueDsm) {
  ASSERT_GE(pairs_->size(), 3u);
  for (std::size_t i = 0; i < pairs_->size(); ++i) {
    const FusedRasters fused = FuseInMemory(*grid_, Chunks(false, {static_cast<int>(i)}));
    const DsmMetrics m = Evaluate(fused, false);
    std::printf("pair %d-%d, true disparity: %lld points, median |dZ| %.4f m, completeness %.3f\n", (*pairs_)[i].first,
                (*pairs_)[i].second, static_cast<long long>((*pairs_)[i].truth->size()), m.median_abs_dz_m,
                m.completeness);
    EXPECT_LT(m.median_abs_dz_m, 0.05);
  }
}

TEST_F(SyntheticCity, FusedTrueLabelsMatchTheTruth) {
  const FusedRasters fused = FuseInMemory(*grid_, Chunks(false));
  const DsmMetrics m = Evaluate(fused, false);
  FusionOptions vote;
  vote.label_fusion = LabelFusion::kWeightedVote;
  const DsmMetrics v = Evaluate(FuseInMemory(*grid_, Chunks(false), vote), false);
  std::printf(
      "%zu pairs, true disparities and labels: mIoU %.3f (weighted vote %.3f), combined mIoU %.3f, "
      "median |dZ| %.4f m, completeness %.3f\n",
      pairs_->size(), m.miou, v.miou, m.combined_miou, m.median_abs_dz_m, m.completeness);
  EXPECT_GE(m.miou, 0.9);
  EXPECT_GE(v.miou, 0.9);
}

// Each SGM pair alone against all of them fused: completeness rises above the best pair's, and on the
// cells each pair measured, the fused heights are closer to the truth than that pair's own.
TEST_F(SyntheticCity, FusingSgmPairsBeatsEverySinglePair) {
  const FusedRasters all = FuseInMemory(*grid_, Chunks(true));
  const DsmMetrics fused = Evaluate(all, false);
  double best_completeness = 0;
  for (std::size_t i = 0; i < pairs_->size(); ++i) {
    const FusedRasters one = FuseInMemory(*grid_, Chunks(true, {static_cast<int>(i)}));
    const DsmMetrics m = Evaluate(one, false);
    // The fused DSM on this pair's cells only.
    Image<float> fused_there = all.dsm.Clone();
    for (int y = 0; y < grid_->height; ++y) {
      for (int x = 0; x < grid_->width; ++x) {
        if (std::isnan(one.dsm(x, y))) fused_there(x, y) = NAN;
      }
    }
    const DsmMetrics there = EvaluateHeights(fused_there);
    std::printf("pair %d-%d, SGM: completeness %.3f, median |dZ| %.3f m; fused on its cells: %.3f m\n",
                (*pairs_)[i].first, (*pairs_)[i].second, m.completeness, m.median_abs_dz_m, there.median_abs_dz_m);
    EXPECT_LT(there.median_abs_dz_m, m.median_abs_dz_m);
    best_completeness = std::max(best_completeness, m.completeness);
  }
  std::printf("%zu SGM pairs fused: completeness %.3f (best pair %.3f), median |dZ| %.3f m, RMSE %.3f m\n",
              pairs_->size(), fused.completeness, best_completeness, fused.median_abs_dz_m, fused.rmse_m);
  EXPECT_GT(fused.completeness, best_completeness + 0.1);
}

// The SGM pairs' ground cells beside the buildings carry ground-labelled points at roof height; the
// ground filter drops them, and the ground's completeness rises without costing the buildings.
TEST_F(SyntheticCity, GroundFilterMendsTheGroundBesideBuildings) {
  FusionOptions o;
  o.fill_holes = true;
  const DsmMetrics plain = Evaluate(FuseInMemory(*grid_, Chunks(true), o), false);
  o.ground_labels = {2};
  o.ground_max_above_m = 1.0;
  FusionSummary summary;
  const DsmMetrics filtered = Evaluate(FuseInMemory(*grid_, Chunks(true), o, &summary), false);
  const auto ground = [](const DsmMetrics& m) { return m.per_class.at(2).completeness; };
  const auto buildings = [](const DsmMetrics& m) { return m.per_class.at(6).completeness; };
  std::printf("ground filter: %lld points dropped; ground %.3f -> %.3f, buildings %.3f -> %.3f, all %.3f -> %.3f\n",
              static_cast<long long>(summary.ground_points_dropped), ground(plain), ground(filtered), buildings(plain),
              buildings(filtered), plain.completeness, filtered.completeness);
  EXPECT_GT(summary.ground_points_dropped, 0);
  EXPECT_GT(ground(filtered), ground(plain) + 0.01);
  EXPECT_GT(buildings(filtered), buildings(plain) - 0.005);
  EXPECT_GT(filtered.completeness, plain.completeness);
}

bool SameRasters(const FusedRasters& a, const FusedRasters& b) {
  const auto same = [](const auto& x, const auto& y) {
    if (x.width() != y.width() || x.height() != y.height()) return false;
    for (int r = 0; r < x.height(); ++r) {
      if (std::memcmp(x.row(r), y.row(r), sizeof(*x.row(r)) * static_cast<std::size_t>(x.width())) != 0) {
        return false;
      }
    }
    return true;
  };
  return same(a.dsm, b.dsm) && same(a.labels, b.labels) && same(a.count, b.count) && same(a.pairs, b.pairs) &&
         same(a.mad, b.mad) && same(a.filled, b.filled);
}

TEST_F(SyntheticCity, FusionIgnoresPairOrderAndThreadCount) {
  FusionOptions o;
  o.tile_cells = 64;  // several tiles
  o.co_register = true;
  o.fill_holes = true;
  o.label_fusion = LabelFusion::kWeightedVote;
  o.ground_labels = {2};  // its terrain must not depend on the tiling either
  std::vector<CloudChunk> forward = Chunks(true), backward = Chunks(true);
  std::reverse(backward.begin(), backward.end());
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  FusionSummary summary;
  const FusedRasters a = FuseInMemory(*grid_, forward, o, &summary);
  EXPECT_GT(summary.ground_points_dropped, 0);
  omp_set_num_threads(std::max(2, threads));
  const FusedRasters b = FuseInMemory(*grid_, backward, o);
  o.tile_cells = 512;  // one tile
  const FusedRasters c = FuseInMemory(*grid_, backward, o);
  omp_set_num_threads(threads);
  EXPECT_TRUE(SameRasters(a, b));
  EXPECT_TRUE(SameRasters(a, c)) << "the output tiling changed the result";
}

// A pair moved by (+1.5, -1.0, +0.7) m is put back by the co-registration to the median DSM.
TEST_F(SyntheticCity, CoRegistrationFindsAShiftedPair) {
  std::vector<CloudChunk> chunks = Chunks(false);
  auto moved = std::make_shared<PointCloud>(*(*pairs_)[0].truth);
  for (std::size_t i = 0; i < moved->size(); ++i) {
    moved->easting_m[i] += 1.5;
    moved->northing_m[i] -= 1.0;
    moved->height_m[i] += 0.7;
  }
  chunks[0] = InMemoryChunk(moved);
  FusionOptions o;
  o.co_register = true;
  FusionSummary summary;
  const FusedRasters fused = FuseInMemory(*grid_, chunks, o, &summary);
  ASSERT_EQ(summary.shifts.size(), pairs_->size());
  const PairShift& s = summary.shifts[0];
  std::printf("recovered shift of the moved pair: %+.3f %+.3f %+.3f m (%lld cells)\n", s.dx_m, s.dy_m, s.dz_m,
              static_cast<long long>(s.cells));
  EXPECT_TRUE(s.applied);
  EXPECT_NEAR(s.dx_m, -1.5, 0.15);
  EXPECT_NEAR(s.dy_m, 1.0, 0.15);
  EXPECT_NEAR(s.dz_m, 0.7, 0.1);
  for (std::size_t k = 1; k < summary.shifts.size(); ++k) {
    EXPECT_LT(std::hypot(summary.shifts[k].dx_m, summary.shifts[k].dy_m), 0.3);
  }
  EXPECT_LT(Evaluate(fused, false).median_abs_dz_m, 0.05);
}

TEST_F(SyntheticCity, FilledHolesAreFlaggedAndOnlyWhereThereWasNothing) {
  const FusedRasters plain = FuseInMemory(*grid_, Chunks(true, {0}));
  FusionOptions o;
  o.fill_holes = true;
  FusionSummary summary;
  const FusedRasters filled = FuseInMemory(*grid_, Chunks(true, {0}), o, &summary);
  std::int64_t flagged = 0, wrong = 0, close = 0;
  for (int y = 0; y < grid_->height; ++y) {
    for (int x = 0; x < grid_->width; ++x) {
      if (!filled.filled(x, y)) {
        // Untouched cells keep their value (both NaN or equal).
        const float p = plain.dsm(x, y), f = filled.dsm(x, y);
        wrong += !(p == f || (std::isnan(p) && std::isnan(f)));
        continue;
      }
      ++flagged;
      wrong += !std::isnan(plain.dsm(x, y)) || filled.count(x, y) != 0;
      close += std::abs(filled.dsm(x, y) - (*truth_)(x, y)) < 1.0;
    }
  }
  std::printf("hole filling: %lld cells filled, %.1f %% of them within 1 m of the truth\n",
              static_cast<long long>(flagged), 100.0 * close / std::max<std::int64_t>(1, flagged));
  EXPECT_GT(flagged, 0);
  EXPECT_EQ(flagged, summary.cells_filled);
  EXPECT_EQ(wrong, 0);
  for (int y = 0; y < grid_->height; ++y) {
    for (int x = 0; x < grid_->width; ++x) ASSERT_EQ(plain.filled(x, y), 0);
  }
}

// Chunks loaded on demand: each is read only for the output tiles it touches, and the result is the
// in-memory one.
TEST_F(SyntheticCity, StreamedChunksLoadOnlyWhereNeeded) {
  // Split every pair's cloud into quarters by easting / northing, as processing tiles would.
  std::vector<CloudChunk> chunks;
  auto loads = std::make_shared<std::atomic<int>>(0);
  const MapBounds all = grid_->Bounds();
  const double mid_e = 0.5 * (all.min_e + all.max_e), mid_n = 0.5 * (all.min_n + all.max_n);
  for (const PairData& p : *pairs_) {
    for (int q = 0; q < 4; ++q) {
      auto part = std::make_shared<PointCloud>();
      part->crs = p.sgm->crs;
      for (std::size_t i = 0; i < p.sgm->size(); ++i) {
        const bool east = p.sgm->easting_m[i] >= mid_e, north = p.sgm->northing_m[i] >= mid_n;
        if (east + 2 * north != q) continue;
        part->Add(p.sgm->easting_m[i], p.sgm->northing_m[i], p.sgm->height_m[i], p.sgm->label[i], p.sgm->intensity[i],
                  p.sgm->confidence[i], p.sgm->residual_m[i], p.sgm->pair_id[i]);
      }
      CloudChunk c;
      c.bounds = BoundsOf(*part);
      c.load = [part, loads] {
        ++*loads;
        return std::shared_ptr<const PointCloud>(part);
      };
      chunks.push_back(c);
    }
  }
  FusionOptions o;
  o.tile_cells = (grid_->width + 3) / 4;  // 4 x 4 output tiles
  const FusedRasters streamed = FuseInMemory(*grid_, chunks, o);
  const FusedRasters in_memory = FuseInMemory(*grid_, Chunks(true), o);
  EXPECT_TRUE(SameRasters(streamed, in_memory));
  // Each quarter touches its own 2 x 2 output tiles and, through the one-cell halo of the neighbour
  // rasterization, the 5 tiles along its seams: 9 of the 16.
  std::printf("streamed fusion: %d loads for %zu chunks and 16 tiles\n", loads->load(), chunks.size());
  EXPECT_LE(loads->load(), static_cast<int>(chunks.size()) * 9);
}

TEST_F(SyntheticCity, WritesTheFusionFiles) {
  FusionSummary summary;
  const FusedRasters fused = FuseInMemory(*grid_, Chunks(true), {}, &summary);
  test::TempDir out;
  WriteFusedRasters(out.path(), *grid_, fused);
  std::vector<const PointCloud*> clouds;
  for (const PairData& p : *pairs_) clouds.push_back(p.sgm.get());
  WriteCloudPly(out.File("cloud.ply"), clouds);
  EXPECT_EQ(out.List(), (std::vector<std::string>{"cloud.ply", "count.tif", "dsm.tif", "labels.qml", "labels.tif",
                                                  "labels.tif.aux.xml", "ortho.tif", "spread.tif", "uncertainty.tif"}));
  const RasterDataset dsm(out.File("dsm.tif"));
  EXPECT_NE(dsm.crs_wkt().find(std::to_string(grid_->crs.Epsg())), std::string::npos);
  EXPECT_TRUE(std::isnan(*dsm.nodata()));
  EXPECT_EQ(*dsm.geotransform(), grid_->Geotransform());
  const Image<float> back = dsm.Read<float>();
  EXPECT_EQ(0, std::memcmp(back.row(grid_->height / 2), fused.dsm.row(grid_->height / 2),
                           sizeof(float) * static_cast<std::size_t>(grid_->width)));
  const RasterDataset count(out.File("count.tif"));
  EXPECT_EQ(count.band_count(), 2);
  EXPECT_EQ(count.pixel_type(1), PixelType::kUInt16);
  std::ifstream ply(out.File("cloud.ply"), std::ios::binary);
  std::string header, line;
  while (std::getline(ply, line) && line != "end_header") header += line + "\n";
  std::size_t points = 0;
  for (const PairData& p : *pairs_) points += p.sgm->size();
  EXPECT_NE(
      header.find("element vertex " + std::string(15 - std::to_string(points).size(), '0') + std::to_string(points)),
      std::string::npos)
      << header;
  EXPECT_NE(header.find("property uint8 scalar_label"), std::string::npos);
  EXPECT_NE(header.find("property float scalar_confidence"), std::string::npos);
  EXPECT_NE(header.find("comment crs EPSG:" + std::to_string(grid_->crs.Epsg())), std::string::npos);
  // The points carry the rectified left image's values (11-bit) and the matcher's confidence.
  const PointCloud& c = *(*pairs_)[0].sgm;
  const auto [lo, hi] = std::minmax_element(c.intensity.begin(), c.intensity.end());
  EXPECT_GE(*lo, 0.0f);
  EXPECT_LE(*hi, 2047.0f);
  EXPECT_GT(*hi, 100.0f);
  const auto [clo, chi] = std::minmax_element(c.confidence.begin(), c.confidence.end());
  EXPECT_GE(*clo, 0.0f);
  EXPECT_LE(*chi, 1.0f);
  EXPECT_LT(*clo, *chi);
}

// Label consistency (label_consistency.h) on each SGM pair's building points, against the other views'
// rendered label images: the points that stand more than 1 m off the ground beside a building are
// dropped far more often than the roof's good points, the true-disparity points almost never, and the
// fused DSM (the pipeline's semantic fusion) gains ground near the buildings. The views' dates are
// given: the construction site's roof, which the views before it was built see as ground, is kept
// (flagged change_only, which a median fusion does not use), and the fused figures leave the site out.
TEST_F(SyntheticCity, LabelConsistencyDropsBuildingPointsBesideBuildings) {
  LabelConsistencyOptions check;
  check.labels = {6};
  // Building points by where they land: beside the building more than 1 m off the truth, or on a
  // roof within 1 m of it; off the construction site, whose truth is the finished building that the
  // views before its date did not see.
  const ConstructionSite site = ReadConstructionSite(dir_->File("manifest.json"));
  struct Tally {
    std::int64_t beside = 0, roof = 0;
  };
  const auto tally = [&](const PointCloud& c) {
    Tally t;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (c.label[i] != 6 || InsideConstructionSite(site, c.easting_m[i], c.northing_m[i])) continue;
      const int col = static_cast<int>(std::floor((c.easting_m[i] - grid_->min_e) / grid_->resolution_m));
      const int row = static_cast<int>(std::floor((grid_->max_n - c.northing_m[i]) / grid_->resolution_m));
      if (col < 0 || row < 0 || col >= grid_->width || row >= grid_->height) continue;
      const bool near = std::abs(c.height_m[i] - (*truth_)(col, row)) < 1.0;
      t.beside += (*truth_labels_)(col, row) == 2 && !near;
      t.roof += (*truth_labels_)(col, row) == 6 && near;
    }
    return t;
  };
  Tally before, after;
  std::int64_t truth_checked = 0, truth_dropped = 0, truth_kept_for_change = 0;
  std::vector<CloudChunk> checked;
  for (const PairData& p : *pairs_) {
    std::vector<LabelledView> others;
    for (std::size_t v = 0; v < views_->size(); ++v) {
      if (static_cast<int>(v) != p.first) {
        others.push_back({&(*views_)[v].rpc, (*view_labels_)[v].view(), 0, 0, *(*views_)[v].time_days});
      }
    }
    const std::array<double, 2> days = {*(*views_)[static_cast<std::size_t>(p.first)].time_days,
                                        *(*views_)[static_cast<std::size_t>(p.second)].time_days};
    PointCloud truth = *p.truth, sgm = *p.sgm;
    std::vector<std::uint8_t> kept;
    const LabelConsistencySummary t = FilterByLabelConsistency(others, check, &truth, &kept, &days);
    for (std::size_t i = 0; i < kept.size(); ++i) {
      const PointCloud& c = *p.truth;
      if (c.label[i] != 6 || InsideConstructionSite(site, c.easting_m[i], c.northing_m[i])) continue;
      ++truth_checked;
      truth_dropped += kept[i] == 0;
    }
    truth_kept_for_change += t.kept_for_change;
    const Tally b = tally(sgm);
    FilterByLabelConsistency(others, check, &sgm, nullptr, &days);
    const Tally a = tally(sgm);
    before.beside += b.beside;
    before.roof += b.roof;
    after.beside += a.beside;
    after.roof += a.roof;
    checked.push_back(InMemoryChunk(std::make_shared<const PointCloud>(std::move(sgm))));
  }
  FusionOptions o;
  o.label_fusion = LabelFusion::kWeightedVote;
  o.ground_labels = {2};
  o.height_from_label = true;
  // The fused figures without the site: a median fusion takes neither state there.
  Image<float> truth_without_site = truth_->Clone();
  for (int y = 0; y < grid_->height; ++y) {
    for (int x = 0; x < grid_->width; ++x) {
      const double e = grid_->min_e + (x + 0.5) * grid_->resolution_m,
                   n = grid_->max_n - (y + 0.5) * grid_->resolution_m;
      if (InsideConstructionSite(site, e, n)) truth_without_site(x, y) = std::numeric_limits<float>::quiet_NaN();
    }
  }
  const DsmMetrics plain = EvaluateAgainst(FuseInMemory(*grid_, Chunks(true), o), truth_without_site);
  const DsmMetrics consistent = EvaluateAgainst(FuseInMemory(*grid_, checked, o), truth_without_site);
  const double beside_kept = static_cast<double>(after.beside) / before.beside;
  const double roof_kept = static_cast<double>(after.roof) / before.roof;
  std::printf(
      "label consistency: building points beside buildings %lld -> %lld (%.3f kept), on roofs within 1 m %lld -> "
      "%lld (%.4f kept); true-disparity points dropped %lld of %lld (%lld kept for a change); fused "
      "completeness %.4f -> %.4f, ground %.4f -> %.4f, buildings %.4f -> %.4f\n",
      static_cast<long long>(before.beside), static_cast<long long>(after.beside), beside_kept,
      static_cast<long long>(before.roof), static_cast<long long>(after.roof), roof_kept,
      static_cast<long long>(truth_dropped), static_cast<long long>(truth_checked),
      static_cast<long long>(truth_kept_for_change), plain.completeness, consistent.completeness,
      plain.per_class.at(2).completeness, consistent.per_class.at(2).completeness, plain.per_class.at(6).completeness,
      consistent.per_class.at(6).completeness);
  // Measured: 0.210 of the points beside buildings kept, 0.9901 of the roofs', 2.0 % of the true
  // points dropped (those of the label images' edges), 5474 of the site's kept for the change; off the
  // site, ground 0.6396 -> 0.6423, buildings 0.9396 -> 0.9284 (the edge cells that ground points then
  // win), completeness 0.6532 -> 0.6521 on this 5-view city (before the site was bare in the early
  // views: 0.9354 -> 0.9285). The 12-view city of scripts/measure_pipeline.sh gains (README, Pipeline).
  EXPECT_LT(beside_kept, 0.3);
  EXPECT_GT(roof_kept, 0.985);
  EXPECT_LT(static_cast<double>(truth_dropped) / truth_checked, 0.025);
  EXPECT_GT(truth_kept_for_change, 1000);  // the site's roof
  EXPECT_GT(consistent.per_class.at(2).completeness, plain.per_class.at(2).completeness + 0.002);
  EXPECT_GT(consistent.per_class.at(6).completeness, plain.per_class.at(6).completeness - 0.015);
}

}  // namespace
}  // namespace satstereo
