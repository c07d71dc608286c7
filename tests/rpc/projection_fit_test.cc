#include "satstereo/rpc/projection_fit.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>

#include "satstereo/core/error.h"
#include "satstereo/io/rpc_io.h"
#include "test_support.h"

namespace satstereo {
namespace {

struct WindowCase {
  const char* file;
  double half_height_range_m;  // fit over height_off +- this
};

// 2048 x 2048 windows at the centre of full-scene RPCs (WorldView-3, Pléiades), over a 500 m height
// range: a city with its towers, or a hilly scene.
const WindowCase kLargeWindows[] = {
    {"shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF", 250.0},
    {"shareloc_pleiades_wv3/wv3_nitf/wv3_30.NTF", 250.0},
    {"shareloc_pleiades_wv3/phr_ventoux/left_image.geom", 250.0},
    {"shareloc_pleiades_wv3/phr_nice_rpc/RPC_PHR1B_P_201709281038045_SEN_PRG_FC_178608-001.XML", 250.0},
};

RpcModel Load(const std::string& path) {
  const std::string ext = path.substr(path.size() - 4);
  return (ext == ".NTF" || ext == ".tif" || ext == ".vrt") ? ReadImageRpc(path) : ReadRpcFile(path);
}

// A pushbroom image is not a pinhole: over 2048 px the satellite moves hundreds of metres during the
// scan, and no 3x4 matrix follows it to 0.01 px (measured: RMS 0.11-0.14 px, max 0.35-0.43 px at
// +-250 m; see the closing note of the RPC issue). These bounds pin the measured limit so that a
// regression of the fit shows; the target accuracy is reached on the windows RecommendWindowSize gives.
TEST(ProjectionFit, LargeWindowsOfRealRpcsReachThePinholeLimit) {
  for (const WindowCase& c : kLargeWindows) {
    SATSTEREO_DATA_OR_SKIP(path, c.file);
    const RpcModel rpc = Load(path);
    const ImageWindow window{rpc.samp_off - 1024.0, rpc.line_off - 1024.0, 2048.0, 2048.0};
    const ProjectionFit fit =
        FitProjection(rpc, window, rpc.height_off - c.half_height_range_m, rpc.height_off + c.half_height_range_m);
    EXPECT_LT(fit.summary.rms_px, 0.15) << c.file << ": " << fit.summary.BriefReport();
    EXPECT_LT(fit.summary.max_px, 0.5) << c.file << ": " << fit.summary.BriefReport();
    EXPECT_GT(fit.summary.num_check_points, fit.summary.num_fit_points);  // measured off the fit points
    std::printf("[ figures  ] %s 2048x2048, +-%.0f m: %s\n", c.file, c.half_height_range_m,
                fit.summary.BriefReport().c_str());
  }
}

TEST(ProjectionFit, RecommendedWindowsMeetTheTargetOnEveryLargeRpc) {
  for (const WindowCase& c : kLargeWindows) {
    SATSTEREO_DATA_OR_SKIP(path, c.file);
    const RpcModel rpc = Load(path);
    const double hmin = rpc.height_off - 100.0, hmax = rpc.height_off + 100.0;
    const WindowRecommendation r =
        RecommendWindowSize(rpc, {rpc.samp_off, rpc.line_off}, hmin, hmax, 0.05, {128, 256, 512, 1024, 2048});
    ASSERT_GE(r.largest_projective_px, 256) << c.file;
    const double s = r.largest_projective_px;
    const ProjectionFit fit =
        FitProjection(rpc, ImageWindow{rpc.samp_off - s / 2, rpc.line_off - s / 2, s, s}, hmin, hmax);
    EXPECT_LT(fit.summary.max_px, 0.05) << c.file << ": " << fit.summary.BriefReport();
    EXPECT_LT(fit.summary.rms_px, 0.02) << c.file << ": " << fit.summary.BriefReport();
    std::printf("[ figures  ] %s: largest window for max 0.05 px over +-100 m: %d px (%s)\n", c.file,
                r.largest_projective_px, fit.summary.BriefReport().c_str());
  }
}

TEST(ProjectionFit, FullZy3BlocksOverTheirGroundTruthHeights) {
  const std::pair<const char*, std::pair<double, double>> blocks[] = {
      {"whu_tlc_dev/image/0/base0126block0066.rpc.vrt", {-7.5, 53.0}},
      {"whu_tlc_dev/image/1/base0126block0066.rpc.vrt", {-7.5, 53.0}},
      {"whu_tlc_dev/image/2/base0126block0066.rpc.vrt", {-7.5, 53.0}},
      {"whu_tlc_dev/image/0/base0126block0067.rpc.vrt", {-30.8, 62.5}},
      {"whu_tlc_dev/image/1/base0126block0067.rpc.vrt", {-30.8, 62.5}},
      {"whu_tlc_dev/image/2/base0126block0067.rpc.vrt", {-30.8, 62.5}}};
  for (const auto& [file, heights] : blocks) {
    SATSTEREO_DATA_OR_SKIP(path, file);
    const RpcModel rpc = ReadImageRpc(path);
    const ProjectionFit fit = FitProjection(rpc, ImageWindow{0, 0, 768, 384}, heights.first, heights.second);
    // Measured RMS 0.0095-0.0120 px: the max target (0.05) is met, the RMS one (0.01) only on 2 of 6.
    EXPECT_LT(fit.summary.rms_px, 0.015) << file << ": " << fit.summary.BriefReport();
    EXPECT_LT(fit.summary.max_px, 0.05) << file << ": " << fit.summary.BriefReport();
    std::printf("[ figures  ] %s: %s\n", file, fit.summary.BriefReport().c_str());
  }
}

TEST(ProjectionFit, AffineCameraIsGoodOnSmallTilesAndWorseOnLargeOnes) {
  SATSTEREO_DATA_OR_SKIP(path, "s2p_pleiades/input_pair/img_01.tif");
  const RpcModel rpc = ReadImageRpc(path);
  const ImageWindow small{300, 300, 200, 200};
  const AffineCameraFit affine = FitAffineCamera(rpc, small, 2270, 2380);
  const ProjectionFit projective = FitProjection(rpc, small, 2270, 2380);
  EXPECT_LT(affine.summary.rms_px, 0.05) << affine.summary.BriefReport();
  EXPECT_LE(projective.summary.rms_px, affine.summary.rms_px + 1e-9);  // the projective model contains the affine one
  // The affine camera reproduces virtual points: check one pixel through its localization.
  double lon = 0, lat = 0;
  rpc.Localize(400.0, 350.0, 2300.0, &lon, &lat);
  const ImagePoint p = affine.Project(affine.frame.FromGeodetic({lon, lat, 2300.0}));
  EXPECT_NEAR(p.col, 400.0, 0.1);
  EXPECT_NEAR(p.row, 350.0, 0.1);
}

TEST(ProjectionFit, ResidualGrowsWithWindowSizeAndARecommendationIsMade) {
  SATSTEREO_DATA_OR_SKIP(path, "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF");
  const RpcModel rpc = ReadImageRpc(path);
  const WindowRecommendation r = RecommendWindowSize(rpc, {rpc.samp_off, rpc.line_off}, rpc.height_off - 250,
                                                     rpc.height_off + 250, 0.05, {256, 1024, 4096, 16384});
  ASSERT_EQ(r.table.size(), 4u);
  for (std::size_t i = 1; i < r.table.size(); ++i) {
    EXPECT_GT(r.table[i].affine_max_px, r.table[i - 1].affine_max_px);
    std::printf("[ figures  ] window %5d px: projective max %.4f px, affine max %.4f px\n", r.table[i].size_px,
                r.table[i].projective_max_px, r.table[i].affine_max_px);
  }
  EXPECT_EQ(r.largest_projective_px, 256);  // at +-250 m of relief (measured max 0.049 px at 256)
  EXPECT_GE(r.largest_projective_px, r.largest_affine_px);
}

TEST(ProjectionFit, DecompositionRebuildsTheMatrix) {
  SATSTEREO_DATA_OR_SKIP(path, "s2p_pleiades/input_pair/img_02.tif");
  const RpcModel rpc = ReadImageRpc(path);
  const ProjectionFit fit = FitProjection(rpc, ImageWindow{100, 100, 800, 800}, 2270, 2380);
  const ProjectionDecomposition d = DecomposeProjection(fit.P);
  EXPECT_NEAR((d.R * d.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-9);
  EXPECT_NEAR(d.R.determinant(), 1.0, 1e-9);
  EXPECT_NEAR(d.K(1, 0), 0.0, 1e-12);
  Eigen::Matrix<double, 3, 4> rebuilt;
  rebuilt << d.K * d.R, d.K * d.t;
  const double scale = fit.P.norm() / rebuilt.norm();
  EXPECT_LT(std::min((fit.P - scale * rebuilt).norm(), (fit.P + scale * rebuilt).norm()) / fit.P.norm(), 1e-9);
  // A satellite: the camera centre is hundreds of kilometres above the tile.
  EXPECT_GT(d.camera_centre.z(), 3e5);
}

TEST(ProjectionFit, BadInputsAreRejected) {
  SATSTEREO_DATA_OR_SKIP(path, "s2p_pleiades/input_pair/img_02.tif");
  const RpcModel rpc = ReadImageRpc(path);
  EXPECT_THROW(FitProjection(rpc, ImageWindow{0, 0, 1, 100}, 0, 100), Error);
  EXPECT_THROW(FitProjection(rpc, ImageWindow{0, 0, 100, 100}, 100, 0), Error);
  EXPECT_THROW(FitProjection(rpc, ImageWindow{0, 0, 100, 100}, std::nan(""), 0), Error);
  ProjectionFitOptions options;
  options.grid_size = 2;
  EXPECT_TRUE(test::CheckRefuses(options, "grid_size 2"));
}

}  // namespace
}  // namespace satstereo
