// End-to-end tests of `satstereo match`: the written rasters against Middlebury's ground truth, the
// JSON summary, and the exit codes of bad input.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "satstereo/core/error.h"
#include "satstereo/io/geotiff_writer.h"
#include "satstereo/io/raster_dataset.h"
#include "test_support.h"

namespace satstereo {
namespace {

using test::RunCli;

double BadPixelPercent(const std::string& disparity_path, const std::string& dir) {
  const Image<float> d = RasterDataset(disparity_path).Read<float>(1);
  const Image<float> truth = RasterDataset(dir + "/Cones_LEFT_GT.tif").Read<float>(1);
  const Image<std::uint8_t> mask = RasterDataset(dir + "/Occlusion_LEFT.png").Read<std::uint8_t>(1);
  std::int64_t n = 0, bad = 0;
  for (int y = 0; y < d.height(); ++y) {
    for (int x = 0; x < d.width(); ++x) {
      if (mask.view()(x, y) != 1) continue;
      ++n;
      bad += !(std::abs(d.view()(x, y) - truth.view()(x, y)) <= 1.0f);
    }
  }
  return 100.0 * bad / n;
}

TEST(MatchCli, ConesDisparityAndConfidence) {
  SATSTEREO_DATA_OR_SKIP(dir, "middlebury_cones_pandora");
  test::TempDir tmp;
  const std::string out = tmp.File("disp.tif");
  const auto r = RunCli({"match", dir + "/Cones_LEFT.tif", dir + "/Cones_RIGHT.tif", "--out", out, "--disparity-range",
                         "0", "63", "--cost", "census5x5", "--p2", "32", "--p2-gamma", "16", "--speckle-size", "50",
                         "--fill", "--json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["matching"]["width"], 450);
  EXPECT_EQ(j["disparity_range"], nlohmann::json({0, 63}));
  EXPECT_EQ(j["valid_pixels"], 450 * 375);    // --fill leaves no hole in an image without no-data
  EXPECT_LT(BadPixelPercent(out, dir), 3.6);  // the library test measures 3.36 %
  const RasterDataset confidence(tmp.File("disp_confidence.tif"));
  EXPECT_EQ(confidence.width(), 450);
  EXPECT_EQ(confidence.pixel_type(1), PixelType::kFloat32);
}

TEST(MatchCli, OpenCvBaselineWritesTheSameConventions) {
  SATSTEREO_DATA_OR_SKIP(dir, "middlebury_cones_pandora");
  test::TempDir tmp;
  const std::string out = tmp.File("cv.tif");
  const auto r = RunCli({"match", dir + "/Cones_LEFT.tif", dir + "/Cones_RIGHT.tif", "--out", out, "--method",
                         "opencv-sgbm", "--disparity-range", "0", "63", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double bad = BadPixelPercent(out, dir);
  EXPECT_GT(bad, 5.0);  // a real, different matcher: positive disparities in the same convention
  EXPECT_LT(bad, 30.0);
}

TEST(MatchCli, MgmWithWlsFillingTheHoles) {
  SATSTEREO_DATA_OR_SKIP(dir, "middlebury_cones_pandora");
  test::TempDir tmp;
  const std::string out = tmp.File("mgm.tif");
  const auto r = RunCli({"match",
                         dir + "/Cones_LEFT.tif",
                         dir + "/Cones_RIGHT.tif",
                         "--out",
                         out,
                         "--method",
                         "mgm",
                         "--disparity-range",
                         "0",
                         "63",
                         "--cost",
                         "census5x5",
                         "--p2",
                         "32",
                         "--p2-gamma",
                         "16",
                         "--speckle-size",
                         "50",
                         "--wls-fill",
                         "--wls-keep",
                         "--json",
                         "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["wls"].is_object()) << j.dump();
  EXPECT_GT(j["wls"]["filled_pixels"].get<int>(), 5000);
  EXPECT_LT(BadPixelPercent(out, dir), 3.4);  // the library test measures 3.20 %
}

TEST(MatchCli, LabelsMakeWaterInvalid) {
  SATSTEREO_DATA_OR_SKIP(dir, "middlebury_cones_pandora");
  test::TempDir tmp;
  Image<std::uint8_t> labels(450, 375, 2);
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 100; ++x) labels.view()(x, y) = 9;
  }
  const std::string label_path = tmp.File("labels.tif");
  WriteGeoTiff<std::uint8_t>(label_path, ImageView<const std::uint8_t>(labels.view()), GeoReference{});
  const std::string out = tmp.File("d.tif");
  const auto r = RunCli({"match", dir + "/Cones_LEFT.tif", dir + "/Cones_RIGHT.tif", "--out", out, "--disparity-range",
                         "0", "63", "--labels", label_path, "--fill", "--memory-budget", "64", "--json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["matching"]["water_pixels"], 4000);
  const Image<float> d = RasterDataset(out).Read<float>(1);
  EXPECT_TRUE(std::isnan(d.view()(50, 20)));
  EXPECT_TRUE(std::isfinite(d.view()(300, 200)));
  const auto small = RunCli({"match", dir + "/Cones_LEFT.tif", dir + "/Cones_RIGHT.tif", "--out", tmp.File("e.tif"),
                             "--disparity-range", "0", "63", "--memory-budget", "1", "-q"});
  EXPECT_EQ(small.exit_code, ExitCodeFor(ErrorCategory::kOutOfMemoryBudget)) << small.err;
}

// WLS's OpenCV ximgproc plug-in is loaded only when WLS is asked for: without it, matching runs and
// WLS fails with kIo naming the place looked at and the loader's reason, leaving no output.
TEST(MatchCli, WlsLoadsItsPluginOnlyWhenAskedFor) {
  SATSTEREO_DATA_OR_SKIP(dir, "middlebury_cones_pandora");
  test::TempDir tmp;
  const std::string missing = tmp.File("missing.so");
  const std::string foreign = tmp.File("foreign.so");
  std::ofstream(foreign) << "not a shared object";
  const std::vector<std::string> match = {
      "match", dir + "/Cones_LEFT.tif", dir + "/Cones_RIGHT.tif", "--disparity-range", "0", "63", "-q"};
  const auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = match;
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  setenv("SATSTEREO_WLS_PLUGIN", missing.c_str(), 1);
  const auto plain = RunCli(with({"--out", tmp.File("plain.tif")}));
  const auto absent = RunCli(with({"--out", tmp.File("absent.tif"), "--wls"}));
  setenv("SATSTEREO_WLS_PLUGIN", foreign.c_str(), 1);
  const auto unloadable = RunCli(with({"--out", tmp.File("foreign.tif"), "--wls"}));
  unsetenv("SATSTEREO_WLS_PLUGIN");
  EXPECT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(absent.exit_code, ExitCodeFor(ErrorCategory::kIo)) << absent.err;
  EXPECT_NE(absent.err.find(missing + " (absent)"), std::string::npos) << absent.err;
  EXPECT_NE(absent.err.find("SATSTEREO_WLS_PLUGIN"), std::string::npos) << absent.err;
  EXPECT_EQ(unloadable.exit_code, ExitCodeFor(ErrorCategory::kIo)) << unloadable.err;
  EXPECT_NE(unloadable.err.find(foreign + " ("), std::string::npos) << unloadable.err;
  const std::vector<std::string> files = tmp.List();
  EXPECT_EQ(std::count(files.begin(), files.end(), "absent.tif"), 0);
  EXPECT_EQ(std::count(files.begin(), files.end(), "foreign.tif"), 0);
  EXPECT_EQ(std::count(files.begin(), files.end(), "plain.tif"), 1);
}

TEST(MatchCli, BadInputsHaveDistinctExitCodes) {
  SATSTEREO_DATA_OR_SKIP(dir, "middlebury_cones_pandora");
  test::TempDir tmp;
  const std::string left = dir + "/Cones_LEFT.tif";
  // A right image of another size.
  Image<std::uint8_t> small(100, 80, 7);
  const std::string other = tmp.File("small.tif");
  WriteGeoTiff<std::uint8_t>(other, ImageView<const std::uint8_t>(small.view()), GeoReference{});
  auto r = RunCli({"match", left, other, "--out", tmp.File("a.tif"), "--disparity-range", "0", "15", "-q"});
  EXPECT_EQ(r.exit_code, ExitCodeFor(ErrorCategory::kInvalidInput)) << r.err;
  EXPECT_NE(r.err.find("differ in size"), std::string::npos) << r.err;
  // Floating-point pixels are refused with a way out.
  Image<float> real(100, 80, 1.5f);
  const std::string floats = tmp.File("float.tif");
  WriteGeoTiff<float>(floats, ImageView<const float>(real.view()), GeoReference{});
  r = RunCli({"match", floats, floats, "--out", tmp.File("b.tif"), "--disparity-range", "0", "15", "-q"});
  EXPECT_EQ(r.exit_code, ExitCodeFor(ErrorCategory::kInvalidInput));
  EXPECT_NE(r.err.find("gdal_translate"), std::string::npos) << r.err;
  // An empty disparity range.
  r = RunCli({"match", left, left, "--out", tmp.File("c.tif"), "--disparity-range", "5", "2", "-q"});
  EXPECT_EQ(r.exit_code, ExitCodeFor(ErrorCategory::kInvalidInput));
  EXPECT_NE(r.err.find("empty disparity range"), std::string::npos) << r.err;
  // An unwritable output: nothing is left behind.
  r = RunCli({"match", left, left, "--out", "/nonexistent/dir/d.tif", "--disparity-range", "0", "15", "-q"});
  EXPECT_EQ(r.exit_code, ExitCodeFor(ErrorCategory::kIo)) << r.err;
  // Usage errors.
  EXPECT_EQ(RunCli({"match", left, left, "--out", tmp.File("e.tif"), "--paths", "5"}).exit_code, 2);
  EXPECT_EQ(RunCli({"match", left, left}).exit_code, 2);
  EXPECT_TRUE(tmp.List().size() == 2u) << "only the two inputs written by this test";
}

}  // namespace
}  // namespace satstereo
