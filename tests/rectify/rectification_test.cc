// Rectification of RPC pairs against s2p's reference on the Pléiades pair, against the exact
// ground truth of a synthetic scene, and on degenerate inputs.

#include "satstereo/rectify/rectification.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "satstereo/core/error.h"
#include "satstereo/geo/geoid.h"
#include "satstereo/geo/utm.h"
#include "satstereo/io/geotiff_writer.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rectify/ground_truth_disparity.h"
#include "satstereo/rectify/height_range_from_dem.h"
#include "satstereo/rectify/pointing_correction.h"
#include "satstereo/rectify/rectification_json.h"
#include "satstereo/rectify/rectify_files.h"
#include "satstereo/rectify/resample.h"
#include "satstereo/synth/dataset.h"
#include "test_support.h"

namespace satstereo {
namespace {

std::vector<std::array<double, 4>> ReadRows4(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::array<double, 4>> rows;
  std::array<double, 4> r;
  while (in >> r[0] >> r[1] >> r[2] >> r[3]) rows.push_back(r);
  return rows;
}

Eigen::Matrix3d ReadMatrix(const std::string& path) {
  std::ifstream in(path);
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) in >> m(r, c);
  return m;
}

// The category of the Error `f` throws; the test fails when it throws none.
ErrorCategory CategoryOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.category();
  }
  ADD_FAILURE() << "no error";
  return ErrorCategory::kCancelled;
}

TEST(Rectification, PleiadesTilesHaveSubHundredthPixelVerticalParallax) {
  SATSTEREO_DATA_OR_SKIP(pair, "s2p_pleiades/input_pair");
  const RpcModel left = ReadImageRpc(pair + "/img_01.tif"), right = ReadImageRpc(pair + "/img_02.tif");
  // Réunion, terrain 2270 - 2380 m: the range with a margin.
  for (const PixelWindow tile :
       {PixelWindow{100, 100, 800, 800}, PixelWindow{0, 0, 512, 512}, PixelWindow{400, 300, 600, 700}}) {
    const Rectification r = ComputeRectification(left, right, tile, 2200, 2450, {}, 1031, 1102);
    EXPECT_LT(r.residual_max_px, 0.05) << tile.x << "," << tile.y;
    EXPECT_LT(r.residual_rms_px, 0.02);
    EXPECT_LE(r.max_disparity, 0);
    EXPECT_GT(r.max_disparity - r.min_disparity, 8);  // 250 m of heights move the points
    // The virtual correspondences of a finer grid, inside the range and on one row each.
    for (const PointMatch& m : VirtualCorrespondences(left, right, tile, 2210, 2440, 7, 4)) {
      const Eigen::Vector2d p = r.LeftToRectified(m.x1, m.y1), q = r.RightToRectified(m.x2, m.y2);
      EXPECT_LT(std::abs(p.y() - q.y()), 0.05);
      EXPECT_GE(p.x() - q.x(), r.min_disparity);
      EXPECT_LE(p.x() - q.x(), r.max_disparity);
    }
    // The left map keeps the ground sampling: a rotation.
    const Eigen::Matrix2d rotation = r.left_map.topLeftCorner(2, 2);
    EXPECT_NEAR(rotation.determinant(), 1.0, 1e-12);
  }
}

TEST(Rectification, SameEpipolarGeometryAsS2p) {
  SATSTEREO_DATA_OR_SKIP(pair, "s2p_pleiades/input_pair");
  SATSTEREO_DATA_OR_SKIP(units, "s2p_pleiades/expected_output/units");
  const RpcModel left = ReadImageRpc(pair + "/img_01.tif"), right = ReadImageRpc(pair + "/img_02.tif");
  // s2p's matches from the RPCs over ROI (100, 100, 200, 200), in GDAL's pixel convention (corner
  // at 0): ours is half a pixel off.
  std::vector<PointMatch> theirs;
  for (const auto& m : ReadRows4(units + "/unit_matches_from_rpc.txt")) {
    theirs.push_back({m[0] - 0.5, m[1] - 0.5, m[2] - 0.5, m[3] - 0.5, 0});
  }
  ASSERT_EQ(theirs.size(), 125u);
  // Our affine fundamental matrix from their matches equals theirs (F.txt, x2^T F x1 = 0) up to
  // scale, to s2p's own tolerance (rtol 0.01); e moves with the half-pixel convention.
  const AffineEpipolar f = FitAffineEpipolar(theirs);
  const Eigen::Matrix3d F = ReadMatrix(units + "/F.txt");
  Eigen::Matrix<double, 4, 1> ref(F(2, 0), F(2, 1), F(0, 2), F(1, 2));
  const double scale = ref.norm() * (ref(0) * f.a > 0 ? 1 : -1);
  const double mine[4] = {f.a, f.b, f.c, f.d};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(mine[k], ref(k) / scale, 0.01 * std::abs(ref(k) / scale) + 1e-4) << k;
  const double e_gdal = f.e - 0.5 * (f.a + f.b + f.c + f.d);
  EXPECT_NEAR(e_gdal, F(2, 2) / scale, 0.01 * std::abs(F(2, 2) / scale));

  // Our rectification of that ROI, over the heights s2p took (the RPC's whole altitude range,
  // HEIGHT_OFF -+ HEIGHT_SCALE = -20 .. 2610 m, five levels, found by triangulating their matches),
  // puts each of their matches on one row, as their homographies do.
  RectifyOptions wide;
  wide.max_disparities = 4096;
  const Rectification r = ComputeRectification(left, right, PixelWindow{100, 100, 200, 200}, -20, 2610, wide);
  const Eigen::Matrix3d h1 = ReadMatrix(units + "/H1.txt"), h2 = ReadMatrix(units + "/H2.txt");
  double ours = 0, s2p = 0;
  for (const PointMatch& m : theirs) {
    ours = std::max(ours, std::abs(r.LeftToRectified(m.x1, m.y1).y() - r.RightToRectified(m.x2, m.y2).y()));
    const Eigen::Vector3d a = h1 * Eigen::Vector3d(m.x1 + 0.5, m.y1 + 0.5, 1),
                          b = h2 * Eigen::Vector3d(m.x2 + 0.5, m.y2 + 0.5, 1);
    s2p = std::max(s2p, std::abs(a.y() / a.z() - b.y() / b.z()));
  }
  EXPECT_LT(ours, 0.05);
  EXPECT_LT(s2p, 0.05);  // the reference itself
  // Their SIFT matches of the triplet are another pair: not used here.
}

TEST(Rectification, SyntheticGroundTruthDisparityIsOnTheRows) {
  test::TempDir dir;
  SynthOptions o;
  o.preset = "tiny";
  o.views = 2;
  o.seed = 4;
  const SynthSummary summary = GenerateDataset(o, dir.path());
  const std::string left_path = dir.File(summary.views[0].image), right_path = dir.File(summary.views[1].image);
  const RpcModel left = ReadImageRpc(left_path), right = ReadImageRpc(right_path);
  const DsmSurface dsm(dir.File("gt/dsm.tif"));
  const RasterDataset right_image(right_path);
  const PixelWindow tile{20, 20, summary.views[0].width - 40, summary.views[0].height - 40};
  const Rectification r = ComputeRectification(left, right, tile, dsm.min_h() - 2, dsm.max_h() + 2, {},
                                               right_image.width(), right_image.height());
  const GroundTruthDisparity gt = DisparityFromDsm(r, left, right, dsm);
  std::int64_t valid = 0, flat = 0, inside = 0;
  double worst = 0;
  for (int v = 0; v < r.height; ++v) {
    for (int u = 0; u < r.width; ++u) {
      if (!std::isfinite(gt.disparity(u, v))) continue;
      ++valid;
      worst = std::max(worst, static_cast<double>(std::abs(gt.vertical(u, v))));
      flat += std::abs(gt.vertical(u, v)) < 0.05;
      inside += gt.disparity(u, v) >= r.min_disparity && gt.disparity(u, v) <= r.max_disparity;
    }
  }
  ASSERT_GT(valid, r.width * r.height / 2);
  EXPECT_EQ(flat, valid) << "worst vertical parallax " << worst;
  EXPECT_EQ(inside, valid);
}

// Real ZY-3 triple views with lidar heights: the true correspondences of view 0's ground-truth
// pixels, after rectification with view 1 and with view 2, lie on one row and inside the range.
TEST(Rectification, Zy3TrueCorrespondencesAreOnTheRowsAndInTheRange) {
  SATSTEREO_DATA_OR_SKIP(root, "whu_tlc_dev");
  for (const std::string block : {"base0126block0066", "base0126block0067"}) {
    auto rpc_of = [&](int v) { return ReadRpcFile(root + "/rpc/" + std::to_string(v) + "/" + block + ".rpc"); };
    const RpcModel reference = rpc_of(0);
    const Image<float> heights = RasterDataset(root + "/height/0/" + block + ".pfm.vrt").Read<float>();
    float lo = 1e9f, hi = -1e9f;
    for (int y = 0; y < heights.height(); ++y)
      for (int x = 0; x < heights.width(); ++x)
        if (heights(x, y) > -999) lo = std::min(lo, heights(x, y)), hi = std::max(hi, heights(x, y));
    ASSERT_LT(lo, hi);
    for (int v : {1, 2}) {
      const RpcModel other = rpc_of(v);
      const PixelWindow tile{0, 0, heights.width(), heights.height()};
      // The range the user would give: the block's heights with 10 m on either side.
      const Rectification r = ComputeRectification(reference, other, tile, lo - 10, hi + 10, {}, 768, 384);
      std::int64_t count = 0, on_row = 0, in_range = 0;
      for (int y = 0; y < heights.height(); ++y) {
        for (int x = 0; x < heights.width(); ++x) {
          const double h = heights(x, y);
          if (!(h > -999)) continue;
          double lon, lat;
          reference.Localize(x, y, h, &lon, &lat);
          const ImagePoint q = other.Project(lon, lat, h);
          const Eigen::Vector2d a = r.LeftToRectified(x, y), b = r.RightToRectified(q.col, q.row);
          ++count;
          on_row += std::abs(a.y() - b.y()) < 0.5;
          const double d = a.x() - b.x();
          in_range += d >= r.min_disparity && d <= r.max_disparity;
        }
      }
      ASSERT_GT(count, 40000) << block;
      std::printf("%s view 0-%d: %.2f%% within 0.5 px of their row, %.2f%% inside [%d, %d], residual max %.4f px\n",
                  block.c_str(), v, 100.0 * on_row / count, 100.0 * in_range / count, r.min_disparity, r.max_disparity,
                  r.residual_max_px);
      EXPECT_GE(static_cast<double>(on_row) / count, 0.95) << block << " view " << v;
      EXPECT_GE(static_cast<double>(in_range) / count, 0.995) << block << " view " << v;
      EXPECT_LT(r.residual_max_px, 0.05) << block << " view " << v << ": the whole 768 x 384 block is one tile";
    }
  }
}

// ZY-3's nadir view (2.1 m) against the forward one (3.5 m) see the ground at different scales along
// the track: at one height, the disparity must still be one value over the whole block (the range is
// then the margin alone), so that the range spans the heights and not the views' difference of scale.
TEST(Rectification, OneHeightHasOneDisparityOverTheTile) {
  SATSTEREO_DATA_OR_SKIP(root, "whu_tlc_dev");
  const std::string block = "base0126block0066";
  auto rpc_of = [&](int v) { return ReadRpcFile(root + "/rpc/" + std::to_string(v) + "/" + block + ".rpc"); };
  for (int v : {1, 2}) {
    const Rectification r = ComputeRectification(rpc_of(0), rpc_of(v), PixelWindow{0, 0, 768, 384}, 20, 20.01, {});
    const double margin = RectifyOptions{}.disparity_margin_px;
    EXPECT_LE(r.max_disparity - r.min_disparity, 2 * margin + 2) << "view 0-" << v;
  }
}

// A synthetic pair whose RPCs are each 3 px off their cameras: the true correspondences (from the
// generator's 3-D points and cameras) have pixels of vertical parallax after rectification from the
// RPCs, and under 0.3 px once SIFT matches have corrected the relative pointing.
TEST(Rectification, PointingCorrectionCancelsAThreePixelBias) {
  test::TempDir dir;
  SynthOptions o;
  o.preset = "small";
  o.aoi_m = 300;  // a 600 px image: enough SIFT matches, and quick
  o.views = 2;
  o.pointing_error_px = 3.0;
  const SynthSummary summary = GenerateDataset(o, dir.path());
  std::ifstream manifest_file(dir.File("manifest.json"));
  const nlohmann::json manifest = nlohmann::json::parse(manifest_file);
  const UtmZone zone = UtmZoneFromEpsg(std::stoi(manifest["scene"]["crs"].get<std::string>().substr(5)));
  const double bias_col = manifest["views"][1]["pointing_bias_px"][0],
               bias_row = manifest["views"][1]["pointing_bias_px"][1];
  const RpcModel right_rpc = ReadImageRpc(dir.File(summary.views[1].image));
  const RasterDataset points(dir.File(summary.views[0].points));
  const Image<double> e = points.Read<double>(1), n = points.Read<double>(2), h = points.Read<double>(3);

  RectifyFilesRequest q;
  q.left_image = dir.File(summary.views[0].image);
  q.right_image = dir.File(summary.views[1].image);
  q.window = PixelWindow{40, 40, summary.views[0].width - 80, summary.views[0].height - 80};
  q.min_h = manifest["scene"]["height_range_m"][0].get<double>() - 2;
  q.max_h = manifest["scene"]["height_range_m"][1].get<double>() + 2;
  // |v_right - v_left| of the true correspondences over the tile: median and 95th percentile.
  auto parallax = [&](const Rectification& r) {
    std::vector<double> dv;
    for (int y = q.window->y; y < q.window->y + q.window->height; y += 5) {
      for (int x = q.window->x; x < q.window->x + q.window->width; x += 5) {
        double lon, lat;
        UtmToGeodetic({e(x, y), n(x, y)}, zone, &lon, &lat);
        const ImagePoint p = right_rpc.Project(lon, lat, h(x, y));  // the RPC is the camera plus its bias
        dv.push_back(
            std::abs(r.RightToRectified(p.col - bias_col, p.row - bias_row).y() - r.LeftToRectified(x, y).y()));
      }
    }
    std::sort(dv.begin(), dv.end());
    return std::pair{dv[dv.size() / 2], dv[dv.size() * 95 / 100]};
  };
  q.correct_pointing = false;
  const RectifyFilesResult raw = RectifyFiles(q, dir.File("raw"));
  const auto [raw_median, raw_p95] = parallax(raw.rect);
  EXPECT_GT(raw_median, 1.0) << "the injected bias should show before the correction";
  q.correct_pointing = true;
  const RectifyFilesResult fixed = RectifyFiles(q, dir.File("fixed"));
  ASSERT_TRUE(fixed.pointing.applied) << fixed.pointing.note;
  const auto [median, p95] = parallax(fixed.rect);
  std::printf(
      "true vertical parallax: before median %.3f px (95%% %.3f), after median %.3f px (95%% %.3f); %d SIFT "
      "matches, %d inliers, shift %.3f px\n",
      raw_median, raw_p95, median, p95, fixed.pointing.matches, fixed.pointing.inliers, fixed.pointing.shift_px);
  EXPECT_LT(median, 0.3);
  EXPECT_LT(p95, 0.5);
  // The JSON says what was done.
  std::ifstream json_file(dir.File("fixed/rectification.json"));
  const nlohmann::json j = nlohmann::json::parse(json_file);
  EXPECT_TRUE(j["pointing_correction"]["applied"].get<bool>());
  EXPECT_NEAR(j["pointing_correction"]["shift_px"].get<double>(), fixed.pointing.shift_px, 1e-12);
  EXPECT_EQ(fixed.pointing.matches_from, "SIFT on the rectified crops");

  // SIFT in blocks (here 128 px, about 4 x 4 of them on each crop) corrects as well as on the whole
  // crops (the 520 px crops are one block by default).
  q.sift.block_px = 128;
  const RectifyFilesResult blocks = RectifyFiles(q, dir.File("blocks"));
  q.sift = SiftMatchOptions{};
  ASSERT_TRUE(blocks.pointing.applied) << blocks.pointing.note;
  const auto [blocks_median, blocks_p95] = parallax(blocks.rect);
  std::printf("SIFT in 128 px blocks: after median %.3f px (95%% %.3f); %d matches, shift %.3f px\n", blocks_median,
              blocks_p95, blocks.pointing.matches, blocks.pointing.shift_px);
  EXPECT_GT(blocks.pointing.matches, fixed.pointing.matches * 8 / 10);
  EXPECT_LT(blocks_median, median + 0.02);
  EXPECT_LT(blocks_p95, p95 + 0.02);

  // Without a height range the heights' SIFT matches (2 x 2-averaged unrectified images) would be
  // reused, but on these views most of them are false: the crops are matched instead, and the same
  // truth holds.
  q.has_height_range = false;
  const RectifyFilesResult reused = RectifyFiles(q, dir.File("reused"));
  ASSERT_TRUE(reused.pointing.applied) << reused.pointing.note;
  EXPECT_EQ(reused.pointing.matches_from, "SIFT on the rectified crops");
  const auto [reused_median, reused_p95] = parallax(reused.rect);
  std::printf("without a height range: after median %.3f px (95%% %.3f); %d matches, shift %.3f px\n", reused_median,
              reused_p95, reused.pointing.matches, reused.pointing.shift_px);
  EXPECT_LT(reused_median, 0.3);
  EXPECT_LT(reused_p95, 0.5);
}

// The Ventoux Pléiades pair with SRTM (heights above EGM96) and the EGM96 grid: the DEM's range
// holds the heights matching finds there (520 - 565 m ellipsoidal, see the data's README), and the
// rectification over it is as flat as with a given range.
TEST(Rectification, HeightRangeFromSrtmAndTheGeoid) {
  SATSTEREO_DATA_OR_SKIP(root, "shareloc_pleiades_wv3");
  SATSTEREO_DATA_OR_SKIP(pair, "s2p_pleiades/input_pair");
  // The .geom RPCs are full-image ones; the crops start at (5000, 5000) and (4915, 5162).
  const RpcModel left = ReadRpcFile(root + "/phr_ventoux/left_image.geom").Crop(5000, 5000);
  const RpcModel right = ReadRpcFile(root + "/phr_ventoux/right_image.geom").Crop(4915, 5162);
  const DsmSurface srtm(root + "/srtm_ventoux/N44E005.hgt");
  const GeoidGrid egm96(root + "/geoid/egm96_15.gtx");
  const PixelWindow tile{0, 0, 500, 500};
  const DemHeightRange with_geoid = HeightRangeFromDem(left, tile, srtm, &egm96, 0.0);
  const DemHeightRange without = HeightRangeFromDem(left, tile, srtm, nullptr, 0.0);
  EXPECT_EQ(with_geoid.samples, 256);
  std::printf("Ventoux tile: SRTM + EGM96 %.1f .. %.1f m, SRTM alone %.1f .. %.1f m\n", with_geoid.min_h_m,
              with_geoid.max_h_m, without.min_h_m, without.max_h_m);
  // N is about +51 m there: the geoid moves the range by that much.
  EXPECT_NEAR(with_geoid.min_h_m - without.min_h_m, 51.0, 2.0);
  const DemHeightRange range = HeightRangeFromDem(left, tile, srtm, &egm96, 30.0);
  EXPECT_LE(range.min_h_m, 520.0);
  EXPECT_GE(range.max_h_m, 565.0);
  EXPECT_LT(range.max_h_m - range.min_h_m, 300.0);
  const Rectification r = ComputeRectification(left, right, tile, range.min_h_m, range.max_h_m, {}, 498, 495);
  EXPECT_LT(r.residual_max_px, 0.05);
  // Outside the DEM: a clear error.
  const RpcModel far = ReadImageRpc(pair + "/img_01.tif");
  EXPECT_TRUE(test::ThrowsError([&] { HeightRangeFromDem(far, tile, srtm, &egm96, 30.0); }, ErrorCategory::kNoOverlap));
}

// Without heights or a DEM, the range comes from the heights of SIFT matches: on the Pléiades pair
// it holds the terrain (about 2270 - 2380 m, the data's README) and the maps stay flat.
TEST(Rectification, HeightRangeFromSiftMatches) {
  SATSTEREO_DATA_OR_SKIP(pair, "s2p_pleiades/input_pair");
  test::TempDir dir;
  RectifyFilesRequest q;
  q.left_image = pair + "/img_01.tif";
  q.right_image = pair + "/img_02.tif";
  q.window = PixelWindow{100, 100, 800, 800};
  q.has_height_range = false;
  q.dem_margin_m = 10;
  const RectifyFilesResult result = RectifyFiles(q, dir.path());
  std::printf("SIFT height range %.1f .. %.1f m (%s)\n", result.rect.min_h_m, result.rect.max_h_m,
              result.height_range_source.c_str());
  EXPECT_EQ(result.height_range_source.rfind("SIFT", 0), 0u);
  EXPECT_LT(result.rect.min_h_m, 2290.0);
  EXPECT_GT(result.rect.max_h_m, 2360.0);
  EXPECT_LT(result.rect.max_h_m - result.rect.min_h_m, 250.0);
  EXPECT_LT(result.rect.residual_max_px, 0.05);
  EXPECT_TRUE(result.pointing.applied);
  // The pointing correction measured on the heights' own matches (they agree here) gives the shift
  // that SIFT on the rectified crops gives.
  EXPECT_EQ(result.pointing.matches_from, "the heights' SIFT matches");
  q.has_height_range = true;
  q.min_h = result.rect.min_h_m;
  q.max_h = result.rect.max_h_m;
  const RectifyFilesResult crops = RectifyFiles(q, dir.File("crops"));
  EXPECT_EQ(crops.pointing.matches_from, "SIFT on the rectified crops");
  std::printf("pointing shift from the heights' matches %.3f px (%d), from the crops %.3f px (%d)\n",
              result.pointing.shift_px, result.pointing.matches, crops.pointing.shift_px, crops.pointing.matches);
  EXPECT_NEAR(result.pointing.shift_px, crops.pointing.shift_px, 0.05);
}

TEST(PointingCorrection, TooFewOrDisagreeingMatchesLeaveTheRectificationAsItWas) {
  Rectification r;
  const Eigen::Matrix3d before = r.right_map;
  std::vector<PointMatch> few = {{10, 10, 5, 11.5, 0}, {20, 30, 14, 31.4, 0}, {50, 40, 44, 41.6, 0}};
  PointingCorrection c = CorrectPointing(&r, &few);
  EXPECT_FALSE(c.applied);
  EXPECT_NE(c.note.find("only 3 SIFT matches"), std::string::npos) << c.note;
  EXPECT_EQ(r.right_map, before);
  // Twenty matches scattered over +-9 px of vertical parallax: no consistent shift.
  std::vector<PointMatch> scattered;
  for (int k = 0; k < 20; ++k)
    scattered.push_back({10.0 * k, 5.0 * k, 10.0 * k - 3, 5.0 * k + (k % 2 ? 1 : -1) * (k * 0.45), 0});
  c = CorrectPointing(&r, &scattered);
  EXPECT_FALSE(c.applied);
  EXPECT_NE(c.note.find("disagree"), std::string::npos) << c.note;
  // Twenty consistent ones (+1.3 px): corrected, with the figures.
  std::vector<PointMatch> shifted;
  for (int k = 0; k < 20; ++k) shifted.push_back({10.0 * k, 5.0 * k, 10.0 * k - 3, 5.0 * k + 1.3 + 0.01 * (k % 3), 0});
  c = CorrectPointing(&r, &shifted);
  ASSERT_TRUE(c.applied);
  EXPECT_NEAR(c.shift_px, 1.31, 0.01);
  EXPECT_NEAR(c.before_median_abs_px, 1.31, 0.01);
  EXPECT_LT(c.after_rms_px, 0.01);
  EXPECT_NEAR(r.RightToRectified(0, 1.31).y(), 0.0, 0.01);
}

TEST(Rectification, DegenerateInputsAreClearErrors) {
  SATSTEREO_DATA_OR_SKIP(pair, "s2p_pleiades/input_pair");
  SATSTEREO_DATA_OR_SKIP(triplet, "s2p_pleiades/input_triplet");
  const RpcModel left = ReadImageRpc(pair + "/img_01.tif"), right = ReadImageRpc(pair + "/img_02.tif");
  const PixelWindow tile{100, 100, 300, 300};
  // The same image twice: no parallax between the heights.
  EXPECT_EQ(CategoryOf([&] { ComputeRectification(left, left, tile, 2200, 2450); }),
            ErrorCategory::kDegenerateGeometry);
  // Réunion against Marseille: the tile is nowhere in the right image.
  const RpcModel marseille = ReadImageRpc(triplet + "/img_02.tif");
  EXPECT_EQ(CategoryOf([&] { ComputeRectification(left, marseille, tile, 2200, 2450, {}, 1024, 1030); }),
            ErrorCategory::kNoOverlap);
  // Empty, inverted, absurd height ranges; a range too wide for the matcher.
  EXPECT_EQ(CategoryOf([&] { ComputeRectification(left, right, tile, 2300, 2300); }), ErrorCategory::kInvalidInput);
  EXPECT_EQ(CategoryOf([&] { ComputeRectification(left, right, tile, 2450, 2200); }), ErrorCategory::kInvalidInput);
  EXPECT_EQ(CategoryOf([&] { ComputeRectification(left, right, tile, 0, std::nan("")); }),
            ErrorCategory::kInvalidInput);
  RectifyOptions narrow;
  narrow.max_disparities = 5;
  EXPECT_EQ(CategoryOf([&] { ComputeRectification(left, right, tile, 2200, 2450, narrow); }),
            ErrorCategory::kOutOfMemoryBudget);
  // SIFT blocks smaller than its own support.
  SiftMatchOptions tiny_blocks;
  tiny_blocks.block_px = 64;
  const Image<std::uint16_t> image(200, 200);
  EXPECT_EQ(CategoryOf([&] { SiftMatches(image.view(), {}, image.view(), {}, tiny_blocks); }),
            ErrorCategory::kInvalidInput);
}

TEST(Rectification, JsonRoundTripAndResampling) {
  Rectification r;
  r.left_map << 0.2, -0.97, 272.6, 0.97, 0.2, -118.7, 0, 0, 1;
  r.right_map << 0.21, -0.98, 280.1, 0.98, 0.21, -129.6, 0, 0, 1;
  r.width = 301;
  r.height = 299;
  r.right_width = 340;
  r.right_height = 299;
  r.min_disparity = -39;
  r.max_disparity = 0;
  r.residual_rms_px = 0.003;
  r.residual_max_px = 0.011;
  r.tile = {100, 100, 200, 200};
  r.min_h_m = 2200;
  r.max_h_m = 2450;
  test::TempDir dir;
  WriteRectificationJson(dir.File("rectification.json"), r, {{"left_image", "img_01.tif"}});
  const Rectification back = ReadRectificationJson(dir.File("rectification.json"));
  EXPECT_EQ(back.left_map, r.left_map);
  EXPECT_EQ(back.right_map, r.right_map);
  EXPECT_EQ(back.min_disparity, -39);
  EXPECT_EQ(back.right_width, 340);
  EXPECT_EQ(back.tile.width, 200);

  // A translation by whole pixels resamples to an exact copy; the border lacks the 4 x 4 support.
  Image<std::uint16_t> pixels(40, 30);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) pixels(x, y) = static_cast<std::uint16_t>(x * 37 + y * 101);
  WriteGeoTiff<std::uint16_t>(dir.File("image.tif"), pixels.view(), GeoReference{});
  const RasterDataset image(dir.File("image.tif"));
  Eigen::Matrix3d shift = Eigen::Matrix3d::Identity();
  shift(0, 2) = -5;
  shift(1, 2) = -3;
  Image<std::uint8_t> mask;
  const Image<std::uint16_t> crop = ResampleBicubic(image, shift, 20, 20, &mask);
  for (int v = 0; v < 20; ++v) {
    for (int u = 0; u < 20; ++u) {
      ASSERT_EQ(mask(u, v), 255);
      ASSERT_EQ(crop(u, v), pixels(u + 5, v + 3));
    }
  }
  shift(0, 2) = 0;  // now u = 0 maps to x = 0: no left neighbour
  const Image<std::uint16_t> edge = ResampleBicubic(image, shift, 20, 20, &mask);
  EXPECT_EQ(mask(0, 5), 0);
  EXPECT_EQ(mask(1, 5), 255);
  EXPECT_EQ(edge(1, 5), pixels(1, 8));
}

}  // namespace
}  // namespace satstereo
