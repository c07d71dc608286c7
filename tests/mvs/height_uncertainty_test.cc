// The height uncertainty model: its features from the fused rasters, the compiled-in coefficients with
// their provenance, the bounds of every cell with a height, and max_uncertainty_m.

#include "satstereo/mvs/height_uncertainty.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "satstereo/core/error.h"
#include "test_support.h"

namespace satstereo {
namespace {

TEST(HeightUncertainty, FeaturesOfACell) {
  const UncertaintyFeatures x = CellUncertaintyFeatures({12, 4, 0.45f, 6, false}, 1.0);
  EXPECT_EQ(x[0], 1);
  EXPECT_NEAR(x[1], std::log(0.5), 1e-7);
  EXPECT_DOUBLE_EQ(x[2], 0.25);
  EXPECT_NEAR(x[3], std::log(12.0), 1e-12);
  EXPECT_EQ(x[4] + x[5] + x[6] + x[8], 0);
  EXPECT_EQ(x[7], 1);  // building
  EXPECT_NEAR(x[9], std::log(2.0), 1e-12);
  EXPECT_NEAR(x[10], std::log(kUncertaintyOffsetM), 1e-12);  // no relief given
  // Filled: no spread, no points; from the neighbours: no points of its own.
  const UncertaintyFeatures filled = CellUncertaintyFeatures({0, 0, std::nanf(""), 2, true}, 0.5);
  EXPECT_NEAR(filled[1], std::log(kUncertaintyOffsetM), 1e-12);
  EXPECT_EQ(filled[2], 1);
  EXPECT_EQ(filled[4], 1);
  EXPECT_EQ(filled[5], 0);
  EXPECT_EQ(CellUncertaintyFeatures({0, 3, 0.2f, 2, false}, 0.5)[5], 1);
}

TEST(HeightUncertainty, TheCompiledModelHasItsProvenance) {
  const HeightUncertaintyModel& m = HeightUncertaintyModel::Fitted();
  EXPECT_FALSE(m.fitted_on.empty());
  EXPECT_EQ(m.commit.size(), 40u);
  EXPECT_EQ(m.command, "scripts/fit_uncertainty.sh");
  // Wider with less agreement and fewer pairs, as any reading of the errors has it.
  const auto bound = [&](float spread, int pairs) {
    return HeightUncertaintyModel::Bound(m.bound68, CellUncertaintyFeatures({pairs * 4, pairs, spread, 2, false}, 0.5));
  };
  EXPECT_LT(bound(0.05f, 6), bound(1.0f, 6));
  EXPECT_LT(bound(0.2f, 6), bound(0.2f, 1));
}

TEST(HeightUncertainty, RefusesAModelOfOtherFeatures) {
  const std::string good = R"({"offset_m": 0.05, "features": ["intercept", "log_spread", "inverse_pairs",
    "log_points", "filled", "neighbours", "vegetation", "building", "water", "log_resolution", "log_relief", "log_inverse_base_to_height"],
    "bound68": [0,0,0,0,0,0,0,0,0,0,0,0], "bound90": [1,0,0,0,0,0,0,0,0,0,0,0],
    "provenance": {"scenes": ["a"], "commit": "c", "command": "x"}})";
  const HeightUncertaintyModel m = HeightUncertaintyModel::FromJsonText(good);
  EXPECT_FLOAT_EQ(HeightUncertaintyModel::Bound(m.bound68, CellUncertaintyFeatures({1, 1, 0, 0, false}, 0.5)),
                  1 - kUncertaintyOffsetM);
  std::string renamed = good;
  renamed.replace(renamed.find("water"), 5, "river");
  EXPECT_TRUE(test::ThrowsError([&] { HeightUncertaintyModel::FromJsonText(renamed); }, ErrorCategory::kInvalidInput,
                                {"feature 8", "river", "water"}));
  EXPECT_TRUE(test::ThrowsError([&] { HeightUncertaintyModel::FromJsonText("{}"); }, ErrorCategory::kInvalidInput,
                                {"uncertainty model"}));
}

// A 20 x 20 grid, two pairs: the left half agree to the centimetre, the right half disagree by metres.
struct Grid {
  FusionGrid grid;
  std::shared_ptr<PointCloud> cloud;
};
Grid TwoHalves() {
  const UtmZone zone = UtmZoneFromEpsg(32631);
  Grid g{MakeFusionGrid(zone, {500000, 4000000, 500020, 4000020}, 1.0), std::make_shared<PointCloud>()};
  g.cloud->crs = zone;
  for (int row = 0; row < 20; ++row) {
    for (int col = 0; col < 20; ++col) {
      if (col == 3 && row == 3) continue;  // one empty cell
      for (std::uint16_t pair = 0; pair < 2; ++pair) {
        const double h = 10 + (col >= 10 ? 4.0 * pair : 0.01 * pair);
        g.cloud->Add(g.grid.min_e + col + 0.5, g.grid.max_n - row - 0.5, h, 2, 100, 1.0f, 0.0f, pair);
      }
    }
  }
  return g;
}

TEST(HeightUncertainty, EveryCellWithAHeightGetsItsBounds) {
  const Grid g = TwoHalves();
  FusionOptions o;
  o.min_neighbours = 0;
  const FusedRasters r = FuseInMemory(g.grid, {InMemoryChunk(g.cloud)}, o);
  const HeightUncertaintyModel& m = HeightUncertaintyModel::Fitted();
  for (int row = 0; row < 20; ++row) {
    for (int col = 0; col < 20; ++col) {
      if (std::isnan(r.dsm(col, row))) {
        EXPECT_TRUE(std::isnan(r.bound68(col, row)) && std::isnan(r.bound90(col, row)));
        continue;
      }
      const UncertaintyFeatures x =
          CellUncertaintyFeatures({r.count(col, row), r.pairs(col, row), r.mad(col, row), r.labels(col, row), false,
                                   CellRelief(r.dsm.view(), col, row)},
                                  1.0);
      EXPECT_EQ(r.bound68(col, row), HeightUncertaintyModel::Bound(m.bound68, x));
      EXPECT_GE(r.bound90(col, row), r.bound68(col, row));
    }
  }
  EXPECT_TRUE(std::isnan(r.dsm(3, 3)));
  EXPECT_LT(r.bound68(5, 5), r.bound68(15, 5));  // agreement narrows the bound
}

TEST(HeightUncertainty, MaxUncertaintyKeepsTheCellsBelowIt) {
  const Grid g = TwoHalves();
  FusionOptions o;
  o.min_neighbours = 0;
  const FusedRasters all = FuseInMemory(g.grid, {InMemoryChunk(g.cloud)}, o);
  const float threshold = 0.5f * (all.bound68(5, 5) + all.bound68(15, 5));
  o.max_uncertainty_m = threshold;
  FusionSummary summary;
  const FusedRasters kept = FuseInMemory(g.grid, {InMemoryChunk(g.cloud)}, o, &summary);
  std::int64_t over = 0;
  for (int row = 0; row < 20; ++row) {
    for (int col = 0; col < 20; ++col) {
      if (std::isnan(all.dsm(col, row))) continue;
      const bool keep = all.bound68(col, row) < threshold;
      over += !keep;
      EXPECT_EQ(std::isfinite(kept.dsm(col, row)), keep) << col << " " << row;
      EXPECT_EQ(kept.bound68(col, row), all.bound68(col, row));  // the bounds say why
    }
  }
  EXPECT_EQ(over, 220);  // the right half, and the left half's column beside it (its relief: the step to it)
  EXPECT_EQ(summary.cells_over_uncertainty, over);
  EXPECT_EQ(summary.cells_valid, 399 - over);
}

}  // namespace
}  // namespace satstereo
