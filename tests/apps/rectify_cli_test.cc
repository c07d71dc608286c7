// satstereo rectify as an analyst runs it on a synthetic pair, then satstereo match on its output:
// the files, the documented JSON keys (README), and a disparity that agrees with the exact ground truth.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "satstereo/io/raster_dataset.h"
#include "test_support.h"

namespace satstereo {
namespace {

TEST(RectifyCli, SyntheticPairRectifiesAndMatchesTheGroundTruth) {
  test::TempDir dir;
  ASSERT_EQ(
      test::RunCli({"synth", "--out", dir.path(), "--preset", "tiny", "--views", "2", "--seed", "3", "-q"}).exit_code,
      0);
  std::ifstream manifest_file(dir.File("manifest.json"));
  const nlohmann::json manifest = nlohmann::json::parse(manifest_file);
  const double h0 = manifest["scene"]["height_range_m"][0], h1 = manifest["scene"]["height_range_m"][1];
  const auto r =
      test::RunCli({"rectify", dir.File("view_00.ntf"), dir.File("view_01.ntf"), "--window", "10", "10", "180", "180",
                    "--height-range", std::to_string(h0 - 2), std::to_string(h1 + 2), "--out", dir.File("rect"),
                    "--labels", dir.File("view_00_labels.tif"), "--gt-dsm", dir.File("gt/dsm.tif"), "--json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key : {"left_map", "right_map", "disparity_range", "residual_px", "pixel_convention"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["left_map"].size(), 3u);
  EXPECT_LT(j["residual_px"]["max"].get<double>(), 0.05);
  EXPECT_EQ(j["left_date"], manifest["views"][0]["datetime"]);
  for (const char* f : {"left.tif", "right.tif", "left_mask.tif", "right_mask.tif", "left_labels.tif",
                        "gt_disparity.tif", "rectification.json"}) {
    EXPECT_TRUE(std::ifstream(dir.File(std::string("rect/") + f)).good()) << f;
  }
  EXPECT_EQ(j["height_range_source"], "given");
  // The same tile with the scene's DSM as the DEM (ellipsoidal heights: no geoid) instead of a range.
  const auto with_dem = test::RunCli({"rectify", dir.File("view_00.ntf"), dir.File("view_01.ntf"), "--window", "10",
                                      "10", "180", "180", "--dem", dir.File("gt/dsm.tif"), "--dem-margin", "2", "--out",
                                      dir.File("rect_dem"), "--json", "-q"});
  ASSERT_EQ(with_dem.exit_code, 0) << with_dem.err;
  const nlohmann::json jd = nlohmann::json::parse(with_dem.out);
  EXPECT_EQ(jd["height_range_source"].get<std::string>().rfind("DEM ", 0), 0u);
  EXPECT_LE(jd["height_range"][0].get<double>(), h0);
  EXPECT_GE(jd["height_range"][1].get<double>(), h1 - 20);  // the tile's own tallest point may be lower
  const int dmin = j["disparity_range"][0], dmax = j["disparity_range"][1];
  const auto m = test::RunCli({"match", dir.File("rect/left.tif"), dir.File("rect/right.tif"), "--out",
                               dir.File("rect/disparity.tif"), "--disparity-range", std::to_string(dmin),
                               std::to_string(dmax), "-q"});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const Image<float> d = RasterDataset(dir.File("rect/disparity.tif")).Read<float>();
  const RasterDataset gt_file(dir.File("rect/gt_disparity.tif"));
  const Image<float> gt = gt_file.Read<float>(1), vertical = gt_file.Read<float>(2);
  std::int64_t both = 0, good = 0, gt_valid = 0;
  std::vector<float> errors;
  double worst_vertical = 0;
  for (int y = 0; y < d.height(); ++y) {
    for (int x = 0; x < d.width(); ++x) {
      if (!std::isfinite(gt(x, y))) continue;
      ++gt_valid;
      worst_vertical = std::max(worst_vertical, static_cast<double>(std::abs(vertical(x, y))));
      if (!std::isfinite(d(x, y))) continue;
      ++both;
      good += std::abs(d(x, y) - gt(x, y)) < 1.0;
      errors.push_back(d(x, y) - gt(x, y));
    }
  }
  ASSERT_GT(gt_valid, 10000);
  EXPECT_LT(worst_vertical, 0.05);
  ASSERT_GT(both, gt_valid / 3);
  std::sort(errors.begin(), errors.end());
  std::printf("errors: p10 %.2f p25 %.2f median %.2f p75 %.2f p90 %.2f\n", errors[errors.size() / 10],
              errors[errors.size() / 4], errors[errors.size() / 2], errors[3 * errors.size() / 4],
              errors[9 * errors.size() / 10]);
  std::printf("matched %.1f%% of ground-truth pixels, %.1f%% of them within 1 px\n", 100.0 * both / gt_valid,
              100.0 * good / both);
  // Measured: 43 % of the ground-truth pixels survive the checks, 78 % of them within 1 px, median
  // error 0.02 px: different dates, sun and seasons, walls and occlusions in a 90 m city.
  EXPECT_GT(static_cast<double>(good) / both, 0.7);
  EXPECT_LT(std::abs(errors[errors.size() / 2]), 0.1);
}

TEST(RectifyCli, UsageAndInputErrorsHaveTheirCodes) {
  SATSTEREO_DATA_OR_SKIP(pair, "s2p_pleiades/input_pair");
  test::TempDir dir;
  const std::string l = pair + "/img_01.tif", r = pair + "/img_02.tif";
  // Neither --window nor --aoi; both.
  EXPECT_EQ(test::RunCli({"rectify", l, r, "--height-range", "2200", "2450", "--out", dir.path()}).exit_code, 2);
  EXPECT_EQ(test::RunCli({"rectify", l, r, "--window", "0", "0", "100", "100", "--aoi", "55.7", "-21.3", "55.8",
                          "-21.2", "--height-range", "2200", "2450", "--out", dir.path()})
                .exit_code,
            2);
  // The same image twice: degenerate geometry (5); a window outside the image, an inverted height
  // range: invalid input (3).
  const struct {
    std::string right, x0, h0, h1, out;
    int exit_code;
  } refused[] = {{l, "0", "2200", "2450", "same", 5},
                 {r, "900", "2200", "2450", "outside", 3},
                 {r, "0", "2450", "2200", "inverted", 3}};
  for (const auto& c : refused) {
    EXPECT_EQ(test::RunCli({"rectify", l, c.right, "--window", c.x0, "0", "300", "300", "--height-range", c.h0, c.h1,
                            "--out", dir.File(c.out)})
                  .exit_code,
              c.exit_code)
        << c.out;
  }
  // Nothing was written for the failures.
  EXPECT_FALSE(std::ifstream(dir.File("same/rectification.json")).good());
  // The AOI form: about 200 x 200 m around pixel (400, 400).
  const auto ok = test::RunCli({"rectify", l, r, "--aoi", "55.6497", "-21.2310", "55.6516", "-21.2292",
                                "--height-range", "2200", "2450", "--out", dir.File("aoi"), "--json", "-q"});
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const nlohmann::json aoi = nlohmann::json::parse(ok.out);
  EXPECT_GT(aoi["tile"][2].get<int>(), 300);  // 200 m at 0.5 m
  EXPECT_LT(aoi["tile"][2].get<int>(), 500);
  EXPECT_LT(aoi["residual_px"]["max"].get<double>(), 0.05);
}

}  // namespace
}  // namespace satstereo
