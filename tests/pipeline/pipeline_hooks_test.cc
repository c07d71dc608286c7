// The pipeline's replaceable stages (PipelineHooks) on a synthetic three-view set: another matcher
// (OpenCV's StereoSGBM) called for every job with the labels' prior, precomputed rectifications that
// give the same DSM as satstereo's own, and a custom pair list.

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/pipeline/pipeline.h"
#include "satstereo/sgm/opencv_sgbm.h"
#include "test_support.h"

namespace satstereo {
namespace {

namespace fs = std::filesystem;

class PipelineHooksTest : public test::TinyCitySuite {
 protected:
  static PipelineConfig Config() {
    PipelineConfig c;
    for (int v = 0; v < 3; ++v) {
      c.images.push_back(CityFile("view_0" + std::to_string(v) + ".ntf"));
      c.labels.push_back(CityFile("view_0" + std::to_string(v) + "_labels.tif"));
    }
    c.write_cloud = false;
    return c;
  }
  static nlohmann::json Report(const PipelineSummary& s) { return nlohmann::json::parse(std::ifstream(s.report)); }
};

// Images are move-only: a deep copy.
RectifiedTile CopyOf(const RectifiedTile& t) {
  RectifiedTile c;
  c.rect = t.rect;
  c.left = t.left.Clone();
  c.right = t.right.Clone();
  c.left_mask = t.left_mask.Clone();
  c.right_mask = t.right_mask.Clone();
  c.left_labels = t.left_labels.Clone();
  c.height_range_source = t.height_range_source;
  c.pointing = t.pointing;
  c.image_matches = t.image_matches;
  return c;
}

Image<float> ReadDsm(const std::string& run) {
  return RasterDataset((fs::path(run) / "dsm.tif").string()).Read<float>(1);
}

TEST_F(PipelineHooksTest, AnotherMatcherIsCalledForEveryJobWithTheLabelsPrior) {
  PipelineConfig c = Config();
  c.matching.use_labels = true;
  std::mutex mutex;
  int calls = 0, with_prior = 0;
  PipelineHooks hooks;
  hooks.match = [&](const RectifiedTile& tile, const SgmOptions& options, const SemanticPrior* prior) {
    {
      const std::lock_guard<std::mutex> lock(mutex);
      ++calls;
      if (prior && !prior->labels.empty() && prior->labels.width == tile.left.width() && prior->mask_census &&
          !prior->water_invalid && !prior->relax_across_boundaries) {
        ++with_prior;
      }
    }
    OpenCvSgbmOptions o;
    o.min_disparity = options.min_disparity;
    o.max_disparity = options.max_disparity;
    return MatchOpenCvSgbm(tile.left.view(), tile.right.view(), o);
  };
  test::TempDir out;
  const PipelineSummary s = RunPipeline(c, out.File("run"), {}, hooks);
  EXPECT_GT(s.done, 0);
  EXPECT_EQ(calls, s.done);
  EXPECT_EQ(with_prior, s.done);
  EXPECT_GT(s.points, 10000);
  EXPECT_GT(s.completeness, 0.5);
  const nlohmann::json report = Report(s);  // the loop must not run over a temporary's member
  for (const auto& t : report["tiles"]) {
    EXPECT_EQ(t["status"], "done") << t.dump();
    EXPECT_EQ(t["details"]["uniqueness_percent"], 20);  // 3 pairs: fewer than matching.many_pairs
  }
  // The building points were checked against the other views' labels (label_consistency.h).
  EXPECT_GT(report["label_consistency"]["checked"].get<std::int64_t>(), 1000) << report["label_consistency"].dump();
  EXPECT_GE(report["label_consistency"]["checked"], report["label_consistency"]["dropped"]);
}

// The first run records every job's rectification (satstereo's own, called by the hook); the second
// is given them back and must not rectify, with the same DSM to the bit. Both on one given pair.
TEST_F(PipelineHooksTest, ARunThatFailsInANewFolderLeavesNothingToOverwrite) {
  test::TempDir out;
  const std::string run = out.File("run");
  PipelineHooks failing;
  failing.match = [](const RectifiedTile&, const SgmOptions&, const SemanticPrior*) -> DisparityMaps {
    throw Error(ErrorCategory::kNumericalFailure, "the matcher gave up");
  };
  EXPECT_TRUE(test::ThrowsError([&] { RunPipeline(Config(), run, PipelineRunOptions{}, failing); },
                                ErrorCategory::kNumericalFailure, {"the matcher gave up"}));
  for (const auto& entry : fs::directory_iterator(run)) {
    EXPECT_EQ(entry.path().filename(), ".satstereo.lock") << "left behind: " << entry.path();
  }
  // The same run again, without --overwrite: as if the first had never been.
  const PipelineSummary s = RunPipeline(Config(), run, PipelineRunOptions{});
  EXPECT_GT(s.done, 0);
}

// A stop asked once every output is in place (SIGINT during the last rename) comes too late: the run
// succeeds (it exited 10 with every output complete).
int StopAtTheEnd(double fraction, const char*, void*) { return fraction >= 1.0 ? 0 : 1; }

TEST_F(PipelineHooksTest, AStopAskedAfterTheLastOutputIsNotACancellation) {
  test::TempDir out;
  PipelineRunOptions options;
  options.progress = Progress(&StopAtTheEnd, nullptr);
  const PipelineSummary s = RunPipeline(Config(), out.File("run"), options);
  EXPECT_GT(s.done, 0);
  EXPECT_TRUE(fs::exists(fs::path(out.File("run")) / "dsm.tif"));
  EXPECT_TRUE(fs::exists(fs::path(out.File("run")) / "report.json"));
}

// An ordinary job failure keeps the run going; the report says what it cost: the tile whose only pair
// failed is lost, its share of the AOI with it.
TEST_F(PipelineHooksTest, TheReportSaysHowMuchOfTheAoiFailedJobsCost) {
  PipelineConfig c = Config();
  c.pairs = {{0, 1}};
  c.tile_size_px = 96;
  PipelineHooks failing;
  failing.rectify = [&](const PipelineJob& job, const TileRectifyRequest& request) {
    if (job.tile == 0) throw Error(ErrorCategory::kNumericalFailure, "tile 0 gave up");
    const std::string left = c.images[job.first], right = c.images[job.second];
    return RectifyTile(RasterDataset(left), RasterDataset(right), ReadImageRpc(left), ReadImageRpc(right), request);
  };
  test::TempDir out;
  const PipelineSummary s = RunPipeline(c, out.File("run"), {}, failing);
  EXPECT_EQ(s.failed, 1);
  EXPECT_GT(s.done, 1);
  const nlohmann::json report = Report(s);
  const nlohmann::json plan = nlohmann::json::parse(std::ifstream(fs::path(out.File("run")) / "plan.json"));
  double area = 0, first = 0;
  for (const auto& tile : plan["tiles"]) {
    const auto& t = tile;  // e_min n_min e_max n_max
    const double a = (t[2].get<double>() - t[0].get<double>()) * (t[3].get<double>() - t[1].get<double>());
    if (area == 0) first = a;
    area += a;
  }
  const nlohmann::json& f = report["jobs"]["failures"];
  EXPECT_EQ(f["tiles_with_a_failed_job"], 1) << f.dump();
  EXPECT_EQ(f["tiles_lost"], 1) << f.dump();
  EXPECT_NEAR(f["aoi_fraction_lost"].get<double>(), first / area, 1e-12) << f.dump();
  EXPECT_NEAR(f["aoi_fraction_with_a_failed_job"].get<double>(), first / area, 1e-12) << f.dump();
}

// A job whose SIFT heights span far more than the scene (outlier matches on an edge tile) is
// rectified again over the plan's heights widened by the margin, and says so.
TEST_F(PipelineHooksTest, ATileWhoseSiftHeightsPassTheScenesByMoreThanTheMarginIsCut) {
  PipelineConfig c = Config();
  c.pairs = {{0, 1}};
  c.tile_size_px = 96;  // several tiles: each measures its own heights
  c.height_margin_m = 15;
  std::mutex mutex;
  std::vector<std::array<double, 2>> cut_requests;
  PipelineHooks outliers;
  outliers.rectify = [&](const PipelineJob& job, const TileRectifyRequest& request) {
    const std::string left = c.images[job.first], right = c.images[job.second];
    const RasterDataset li(left), ri(right);
    if (request.has_height_range) {
      const std::lock_guard<std::mutex> lock(mutex);
      cut_requests.push_back({request.min_h, request.max_h});
    } else {
      // What SIFT would say with a few wild matches: a hundred metres past the scene on either side.
      TileRectifyRequest wide = request;
      wide.has_height_range = true;
      wide.min_h = -200;
      wide.max_h = 220;
      RectifiedTile tile = RectifyTile(li, ri, ReadImageRpc(left), ReadImageRpc(right), wide);
      tile.height_range_source = "SIFT: 3 consistent matches of 9";
      return tile;
    }
    return RectifyTile(li, ri, ReadImageRpc(left), ReadImageRpc(right), request);
  };
  test::TempDir out;
  const PipelineSummary s = RunPipeline(c, out.File("run"), {}, outliers);
  ASSERT_GT(s.done, 1);
  const nlohmann::json plan = nlohmann::json::parse(std::ifstream(fs::path(out.File("run")) / "plan.json"));
  ASSERT_FALSE(plan["jobs_use_run_heights"].get<bool>());
  const double min_h = plan["height_range"][0], max_h = plan["height_range"][1];
  EXPECT_EQ(static_cast<int>(cut_requests.size()), s.done);
  for (const auto& [lo, hi] : cut_requests) {
    EXPECT_DOUBLE_EQ(lo, min_h - 15);
    EXPECT_DOUBLE_EQ(hi, max_h + 15);
  }
  int checked = 0;
  const nlohmann::json report = Report(s);
  for (const auto& t : report["tiles"]) {
    if (t["status"] != "done") continue;
    ++checked;
    EXPECT_EQ(t["details"]["height_range"], nlohmann::json::array({min_h - 15, max_h + 15})) << t.dump();
    const std::string source = t["details"]["height_range_source"];
    EXPECT_NE(source.find("SIFT: 3 consistent matches of 9"), std::string::npos) << source;
    EXPECT_NE(source.find("cut to the scene's heights widened by the margin"), std::string::npos) << source;
  }
  EXPECT_EQ(checked, s.done);
}

TEST_F(PipelineHooksTest, PrecomputedRectificationsAndAGivenPair) {
  PipelineConfig c = Config();
  c.pairs = {{0, 2}};
  c.label_consistency.labels = {};  // off: nothing checked
  std::mutex mutex;
  std::map<std::string, RectifiedTile> recorded;
  PipelineHooks record;
  record.rectify = [&](const PipelineJob& job, const TileRectifyRequest& request) {
    const std::string left = c.images[job.first], right = c.images[job.second];
    RectifiedTile tile =
        RectifyTile(RasterDataset(left), RasterDataset(right), ReadImageRpc(left), ReadImageRpc(right), request);
    const std::lock_guard<std::mutex> lock(mutex);
    // A job may ask twice (the heights, then the crops): keep the crops.
    if (request.crops) recorded[job.name] = CopyOf(tile);
    return tile;
  };
  test::TempDir out;
  const PipelineSummary first = RunPipeline(c, out.File("first"), {}, record);
  ASSERT_GT(first.done, 0);
  EXPECT_EQ(static_cast<int>(recorded.size()), first.done);
  const nlohmann::json report = Report(first);
  ASSERT_EQ(report["pairs"].size(), 1u);
  EXPECT_EQ(report["pairs"][0]["indices"], nlohmann::json::array({0, 2})) << report["pairs"][0].dump();
  EXPECT_EQ(report["label_consistency"]["checked"], 0);

  int missing = 0;
  PipelineHooks replay;
  replay.rectify = [&](const PipelineJob& job, const TileRectifyRequest&) {
    const std::lock_guard<std::mutex> lock(mutex);
    const auto it = recorded.find(job.name);
    if (it == recorded.end()) {
      ++missing;
      throw Error(ErrorCategory::kInvalidInput, "no rectification recorded for " + job.name);
    }
    return CopyOf(it->second);
  };
  const PipelineSummary second = RunPipeline(c, out.File("second"), {}, replay);
  EXPECT_EQ(missing, 0);
  EXPECT_EQ(second.done, first.done);
  const Image<float> a = ReadDsm(out.File("first")), b = ReadDsm(out.File("second"));
  ASSERT_EQ(a.width(), b.width());
  ASSERT_EQ(a.height(), b.height());
  for (int y = 0; y < a.height(); ++y) {
    ASSERT_EQ(std::memcmp(a.row(y), b.row(y), sizeof(float) * static_cast<std::size_t>(a.width())), 0) << y;
  }
}

}  // namespace
}  // namespace satstereo
