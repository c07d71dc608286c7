// The plan's heights: SIFT's robust heights as a hint, confirmed or widened by each height window's
// dense match, so that they hold the scene (its truth) within the margin; each window's own heights,
// which a job whose tile has too few SIFT matches of its own takes instead of the run's.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>

#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/pipeline/pipeline.h"
#include "test_support.h"

namespace satstereo {
namespace {

namespace fs = std::filesystem;

class PlanHeights : public test::TinyCitySuite {
 protected:
  static PipelineConfig Config() {
    PipelineConfig c;
    for (int v = 0; v < 3; ++v) c.images.push_back(CityFile("view_0" + std::to_string(v) + ".ntf"));
    c.tile_size_px = 96;  // several tiles: each job measures its own heights
    return c;
  }
  static std::array<double, 2> Truth() {
    const nlohmann::json m = nlohmann::json::parse(std::ifstream(CityFile("manifest.json")));
    return m.at("scene").at("height_range_m").get<std::array<double, 2>>();
  }
};

TEST_F(PlanHeights, TheyHoldTheScenesHeightsWithinTheMargin) {
  const PipelineConfig c = Config();
  const RunPlan plan = MakePlan(c);
  const auto truth = Truth();
  std::printf("[ figures  ] plan %.1f - %.1f m, truth %.1f - %.1f m: %s\n", plan.min_h, plan.max_h, truth[0], truth[1],
              plan.height_source.c_str());
  EXPECT_LE(plan.min_h, truth[0]);
  EXPECT_GE(plan.max_h, truth[1]);
  // The dense heights' extremes lie within a few metres of the truth's, plus the margin.
  EXPECT_GE(plan.min_h, truth[0] - c.height_margin_m - 5.0);
  EXPECT_LE(plan.max_h, truth[1] + c.height_margin_m + 5.0);
  EXPECT_NE(plan.height_source.find("dense matching"), std::string::npos) << plan.height_source;
  ASSERT_FALSE(plan.height_windows.empty());
  for (const HeightWindow& w : plan.height_windows) {
    EXPECT_GE(w.min_h, plan.min_h);
    EXPECT_LE(w.max_h, plan.max_h);
    EXPECT_LT(w.box[0], w.box[2]);
    EXPECT_LT(w.box[1], w.box[3]);
    EXPECT_GT(w.matches, 100);  // dense heights, not a handful of SIFT matches
  }
  // plan.json keeps the windows.
  test::TempDir dir;
  WritePlanFile(plan, dir.File("plan.json"));
  const RunPlan read = ReadPlanFile(dir.File("plan.json"));
  ASSERT_EQ(read.height_windows.size(), plan.height_windows.size());
  EXPECT_EQ(read.height_windows[0].box, plan.height_windows[0].box);
  EXPECT_DOUBLE_EQ(read.height_windows[0].max_h, plan.height_windows[0].max_h);
}

TEST(NeighbourHeights, TheWindowsOverTheTileElseTheNearestWithinThePlans) {
  RunPlan plan;
  plan.min_h = -10;
  plan.max_h = 90;
  EXPECT_EQ(NeighbourHeights(plan, {0, 0, 10, 10}), (std::array<double, 2>{-10, 90}));  // no windows
  plan.height_windows = {
      {{0, 0, 100, 100}, 0, 30, 500}, {{80, 0, 200, 100}, 5, 60, 500}, {{500, 500, 600, 600}, -20, 120, 500}};
  EXPECT_EQ(NeighbourHeights(plan, {10, 10, 50, 50}), (std::array<double, 2>{0, 30}));
  EXPECT_EQ(NeighbourHeights(plan, {90, 10, 95, 50}), (std::array<double, 2>{0, 60}));        // both overlap
  EXPECT_EQ(NeighbourHeights(plan, {300, 0, 320, 20}), (std::array<double, 2>{5, 60}));       // the nearest
  EXPECT_EQ(NeighbourHeights(plan, {520, 520, 540, 540}), (std::array<double, 2>{-10, 90}));  // clipped
}

// A tile where SIFT finds too few matches takes the heights of the plan's windows around it, not the
// run's whole range.
TEST_F(PlanHeights, AJobWithoutSiftHeightsTakesTheWindowsAroundItsTile) {
  PipelineConfig c = Config();
  c.pairs = {{0, 1}};
  std::mutex mutex;
  std::vector<std::array<double, 2>> asked;
  PipelineHooks no_sift;
  no_sift.rectify = [&](const PipelineJob& job, const TileRectifyRequest& request) {
    if (!request.has_height_range) {
      throw Error(ErrorCategory::kNoOverlap, "rectify: only 3 consistent SIFT matches (the test's)");
    }
    {
      const std::lock_guard<std::mutex> lock(mutex);
      asked.push_back({request.min_h, request.max_h});
    }
    const std::string left = c.images[job.first], right = c.images[job.second];
    return RectifyTile(RasterDataset(left), RasterDataset(right), ReadImageRpc(left), ReadImageRpc(right), request);
  };
  test::TempDir out;
  const PipelineSummary s = RunPipeline(c, out.File("run"), {}, no_sift);
  ASSERT_GT(s.done, 1);
  const RunPlan plan = ReadPlanFile(PlanPath(out.File("run")));
  ASSERT_EQ(static_cast<int>(asked.size()), s.done);
  std::set<std::array<double, 2>> expected;
  for (const PlannedJob& job : plan.jobs) expected.insert(NeighbourHeights(plan, job.core_map));
  for (const auto& range : asked) EXPECT_TRUE(expected.count(range)) << range[0] << " - " << range[1];
  const nlohmann::json report = nlohmann::json::parse(std::ifstream(s.report));
  for (const auto& t : report["tiles"]) {
    if (t["status"] != "done") continue;
    const std::string source = t["details"]["height_range_source"];
    EXPECT_NE(source.find("the heights of the plan's windows around the tile"), std::string::npos) << source;
    EXPECT_NE(source.find("the test's"), std::string::npos) << source;
  }
}

}  // namespace
}  // namespace satstereo
