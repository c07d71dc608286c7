#include "satstereo/mvs/triangulation.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <vector>

#include "satstereo/core/error.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/mvs/fusion.h"
#include "test_support.h"

namespace satstereo {
namespace {

Eigen::Matrix3d ReadMatrix(const std::string& path) {
  std::ifstream in(path);
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) in >> m(i / 3, i % 3);
  EXPECT_TRUE(in) << path;
  return m;
}

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// s2p's intermediates for tile (500, 150, 350, 350) of the Pléiades pair.
struct S2pTile {
  RpcModel left, right;
  StereoGeometry geometry;
  Image<float> disparity;  // ours: x_right = x_left - d
  Image<float> dsm;        // s2p's output DSM of the pair
  FusionGrid grid;         // its grid
};

void LoadS2pTile(const std::string& dir, const Eigen::Matrix3d& pointing, S2pTile* tile) {
  const std::string t = dir + "/input_triangulation/";
  tile->left = ReadImageRpc(dir + "/input_pair/img_01.tif");
  tile->right = ReadImageRpc(dir + "/input_pair/img_02.tif");
  tile->geometry.left = &tile->left;
  tile->geometry.right = &tile->right;
  tile->geometry.left_map = ReadMatrix(t + "pair_1/H_ref.txt");
  // s2p triangulates with H_sec A^-1, A its pointing correction of the secondary image.
  tile->geometry.right_map = ReadMatrix(t + "pair_1/H_sec.txt") * pointing.inverse();
  tile->geometry.min_h_m = 2250;  // the README's 2270-2380 m terrain, with a margin
  tile->geometry.max_h_m = 2400;
  // s2p's disparity is x_sec = x_ref + d.
  tile->disparity = RasterDataset(t + "pair_1/rectified_disp.tif").Read<float>();
  const Image<std::uint8_t> mask = RasterDataset(t + "pair_1/rectified_mask.png").Read<std::uint8_t>();
  for (int y = 0; y < tile->disparity.height(); ++y) {
    for (int x = 0; x < tile->disparity.width(); ++x) {
      tile->disparity(x, y) = mask(x, y) ? -tile->disparity(x, y) : NAN;
    }
  }
  const RasterDataset reference(dir + "/expected_output/pair/dsm.tif");
  const auto gt = *reference.geotransform();
  tile->dsm = reference.Read<float>();
  tile->grid.crs = UtmZoneFromEpsg(32740);
  tile->grid.resolution_m = gt[1];
  tile->grid.min_e = gt[0];
  tile->grid.max_n = gt[3];
  tile->grid.width = tile->dsm.width();
  tile->grid.height = tile->dsm.height();
}

struct Comparison {
  std::size_t cells = 0;
  double median_dz = 0, median_abs_dz = 0;
};

Comparison CompareWithS2p(const S2pTile& tile, const TriangulationOptions& options, TriangulationSummary* summary,
                          PointCloud* points = nullptr) {
  const auto cloud = std::make_shared<PointCloud>(
      TriangulateDisparity(tile.geometry, tile.disparity.view(), tile.grid.crs, 1, {}, options, summary));
  const FusedRasters fused = FuseInMemory(tile.grid, {InMemoryChunk(cloud)});
  std::vector<double> dz, abs_dz;
  for (int y = 0; y < tile.grid.height; ++y) {
    for (int x = 0; x < tile.grid.width; ++x) {
      if (std::isfinite(fused.dsm(x, y)) && std::isfinite(tile.dsm(x, y))) {
        dz.push_back(fused.dsm(x, y) - tile.dsm(x, y));
        abs_dz.push_back(std::abs(dz.back()));
      }
    }
  }
  if (points) *points = *cloud;
  return {dz.size(), Median(dz), Median(abs_dz)};
}

// Our heights from s2p's disparity, fused on s2p's DSM grid, against s2p's DSM of the pair. That DSM
// comes from s2p's own full run (300 px tiles elsewhere, its own disparities), so the per-cell |dZ|
// holds the noise of two independent matchings; the median difference says whether the geometry
// (maps, disparity sign, pointing correction, RPC conventions) is the same.
TEST(Triangulation, ReproducesS2pHeightsFromItsDisparity) {
  SATSTEREO_DATA_OR_SKIP(dir, "s2p_pleiades");
  S2pTile tile;
  LoadS2pTile(dir, ReadMatrix(dir + "/input_triangulation/global_pointing_pair_1.txt"), &tile);
  TriangulationSummary summary;
  const Comparison c = CompareWithS2p(tile, {}, &summary);
  std::printf(
      "s2p tile: %lld valid disparities, %lld points (dropped: %lld residual, %lld angle), projection fits "
      "%.3f / %.3f px, median ray residual %.3f m, intersection %.2f deg, %.3f s\n",
      static_cast<long long>(summary.valid_disparities), static_cast<long long>(summary.triangulated),
      static_cast<long long>(summary.dropped_residual), static_cast<long long>(summary.dropped_angle),
      summary.left_fit_max_px, summary.right_fit_max_px, summary.median_residual_m, summary.median_intersection_deg,
      summary.seconds);
  std::printf("s2p tile: %zu cells in common, median dZ %+.3f m, median |dZ| %.3f m\n", c.cells, c.median_dz,
              c.median_abs_dz);
  EXPECT_EQ(summary.valid_disparities, summary.triangulated);
  EXPECT_GT(c.cells, 140000u);
  EXPECT_LT(std::abs(c.median_dz), 0.03);
  EXPECT_LT(c.median_abs_dz, 0.2);

  // Leaving s2p's pointing correction out moves the heights by 8 cm: the comparison sees it.
  S2pTile uncorrected;
  LoadS2pTile(dir, Eigen::Matrix3d::Identity(), &uncorrected);
  const Comparison u = CompareWithS2p(uncorrected, {}, nullptr);
  std::printf("without s2p's pointing correction: median dZ %+.3f m\n", u.median_dz);
  EXPECT_GT(std::abs(u.median_dz), 0.05);
}

// The 3x4 projections' rays against the least-squares intersection on the RPCs themselves.
TEST(Triangulation, ProjectionRaysAgreeWithTheRpcs) {
  SATSTEREO_DATA_OR_SKIP(dir, "s2p_pleiades");
  S2pTile tile;
  LoadS2pTile(dir, ReadMatrix(dir + "/input_triangulation/global_pointing_pair_1.txt"), &tile);
  PointCloud fast, refined;
  CompareWithS2p(tile, {}, nullptr, &fast);
  TriangulationOptions refine;
  refine.refine_on_rpc = true;
  CompareWithS2p(tile, refine, nullptr, &refined);
  ASSERT_EQ(fast.size(), refined.size());
  double worst_h = 0, worst_xy = 0;
  for (std::size_t i = 0; i < fast.size(); ++i) {
    worst_h = std::max(worst_h, std::abs(fast.height_m[i] - refined.height_m[i]));
    worst_xy = std::max(
        worst_xy, std::hypot(fast.easting_m[i] - refined.easting_m[i], fast.northing_m[i] - refined.northing_m[i]));
  }
  std::printf("projection rays vs RPC refinement: max |dh| %.4f m, max horizontal %.4f m\n", worst_h, worst_xy);
  EXPECT_LT(worst_h, 0.05);
  EXPECT_LT(worst_xy, 0.05);
}

// The refinement on the RPCs ends at the least-squares intersection: from each refined point, a
// Gauss-Newton step with both RPCs' exact Jacobians there (written here, one point at a time) moves
// it by less than a millimetre. The points are those of the valid pixels, in pixel order.
TEST(Triangulation, RpcRefinementEndsAtTheLeastSquaresIntersection) {
  SATSTEREO_DATA_OR_SKIP(dir, "s2p_pleiades");
  S2pTile tile;
  LoadS2pTile(dir, ReadMatrix(dir + "/input_triangulation/global_pointing_pair_1.txt"), &tile);
  TriangulationOptions refine;
  refine.refine_on_rpc = true;
  TriangulationSummary summary;
  const PointCloud cloud =
      TriangulateDisparity(tile.geometry, tile.disparity.view(), tile.grid.crs, 1, {}, refine, &summary);
  ASSERT_TRUE(summary.refined_on_rpc);
  ASSERT_EQ(summary.triangulated, summary.valid_disparities);
  const Eigen::Matrix3d left_inverse = tile.geometry.left_map.inverse();
  const Eigen::Matrix3d right_inverse = tile.geometry.right_map.inverse();
  const auto apply = [](const Eigen::Matrix3d& H, double x, double y) {
    const Eigen::Vector3d h = H * Eigen::Vector3d(x, y, 1.0);
    return Eigen::Vector2d(h.x() / h.z(), h.y() / h.z());
  };
  std::size_t i = 0;
  double worst_step_m = 0;
  for (int v = 0; v < tile.disparity.height(); ++v) {
    for (int u = 0; u < tile.disparity.width(); ++u) {
      const float d = tile.disparity(u, v);
      if (!std::isfinite(d)) continue;
      ASSERT_LT(i, cloud.size());
      const Eigen::Vector2d p = apply(left_inverse, u, v), q = apply(right_inverse, u - d, v);
      double lon = 0, lat = 0;
      tile.grid.crs.Inverse({cloud.easting_m[i], cloud.northing_m[i]}, &lon, &lat);
      const double h = cloud.height_m[i];
      RpcJacobian jl, jr;
      const ImagePoint a = tile.left.Project(lon, lat, h, &jl), b = tile.right.Project(lon, lat, h, &jr);
      Eigen::Matrix<double, 4, 3> J;
      J << jl.dcol_dlon, jl.dcol_dlat, jl.dcol_dh, jl.drow_dlon, jl.drow_dlat, jl.drow_dh, jr.dcol_dlon, jr.dcol_dlat,
          jr.dcol_dh, jr.drow_dlon, jr.drow_dlat, jr.drow_dh;
      const Eigen::Vector4d r(a.col - p.x(), a.row - p.y(), b.col - q.x(), b.row - q.y());
      const Eigen::Vector3d step = (J.transpose() * J).ldlt().solve(-J.transpose() * r);
      // Degrees to metres: 111 km a degree of latitude, cos(latitude) of that for longitude.
      const double step_m = std::hypot(step(0) * 111.32e3 * std::cos(lat * M_PI / 180), step(1) * 110.57e3, step(2));
      worst_step_m = std::max(worst_step_m, step_m);
      ++i;
    }
  }
  EXPECT_EQ(i, cloud.size());
  std::printf("RPC refinement: %zu points, largest exact Gauss-Newton step from them %.2e m\n", i, worst_step_m);
  EXPECT_LT(worst_step_m, 1e-3);
}

// Dropped points leave no gap and no reordering: with a residual bound at about the median, the
// cloud is the unbounded cloud's points within the bound, in the same order, to the bit.
TEST(Triangulation, DroppedPointsLeaveTheOthersInOrder) {
  SATSTEREO_DATA_OR_SKIP(dir, "s2p_pleiades");
  S2pTile tile;
  LoadS2pTile(dir, ReadMatrix(dir + "/input_triangulation/global_pointing_pair_1.txt"), &tile);
  const PointCloud all = TriangulateDisparity(tile.geometry, tile.disparity.view(), tile.grid.crs, 1);
  TriangulationOptions bounded;
  bounded.max_residual_m = 0.016;
  TriangulationSummary summary;
  const PointCloud some =
      TriangulateDisparity(tile.geometry, tile.disparity.view(), tile.grid.crs, 1, {}, bounded, &summary);
  std::vector<std::size_t> within;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (all.residual_m[i] <= bounded.max_residual_m) within.push_back(i);
  }
  ASSERT_EQ(some.size(), within.size());
  EXPECT_GT(summary.dropped_residual, static_cast<std::int64_t>(all.size() / 4));
  EXPECT_EQ(summary.triangulated + summary.dropped_residual, summary.valid_disparities);
  for (std::size_t k = 0; k < within.size(); ++k) {
    const std::size_t i = within[k];
    ASSERT_EQ(some.height_m[k], all.height_m[i]) << k;
    ASSERT_EQ(some.easting_m[k], all.easting_m[i]) << k;
    ASSERT_EQ(some.residual_m[k], all.residual_m[i]) << k;
  }
}

TEST(Triangulation, IsIndependentOfTheThreadCount) {
  SATSTEREO_DATA_OR_SKIP(dir, "s2p_pleiades");
  S2pTile tile;
  LoadS2pTile(dir, Eigen::Matrix3d::Identity(), &tile);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const PointCloud one = TriangulateDisparity(tile.geometry, tile.disparity.view(), tile.grid.crs, 3);
  omp_set_num_threads(std::max(2, threads));
  const PointCloud many = TriangulateDisparity(tile.geometry, tile.disparity.view(), tile.grid.crs, 3);
  TriangulationOptions refine;
  refine.refine_on_rpc = true;
  const PointCloud refined_many =
      TriangulateDisparity(tile.geometry, tile.disparity.view(), tile.grid.crs, 3, {}, refine);
  omp_set_num_threads(1);
  const PointCloud refined_one =
      TriangulateDisparity(tile.geometry, tile.disparity.view(), tile.grid.crs, 3, {}, refine);
  omp_set_num_threads(threads);
  ASSERT_EQ(refined_one.size(), refined_many.size());
  EXPECT_EQ(
      0, std::memcmp(refined_one.height_m.data(), refined_many.height_m.data(), refined_one.size() * sizeof(double)));
  ASSERT_EQ(one.size(), many.size());
  EXPECT_EQ(0, std::memcmp(one.height_m.data(), many.height_m.data(), one.size() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(one.easting_m.data(), many.easting_m.data(), one.size() * sizeof(double)));
  EXPECT_EQ(many.pair_id.front(), 3);
}

TEST(Triangulation, RejectsBadInputs) {
  RpcModel rpc;
  StereoGeometry g;
  Image<float> disparity(4, 4, 0.0f);
  const UtmZone zone{31, true};
  auto category = [&](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return e.category();
    }
    return ErrorCategory::kCancelled;  // nothing thrown
  };
  EXPECT_EQ(category([&] { TriangulateDisparity(g, disparity.view(), zone, 0); }), ErrorCategory::kInvalidInput);
  g.left = g.right = &rpc;
  g.min_h_m = 10;
  g.max_h_m = 0;
  EXPECT_EQ(category([&] { TriangulateDisparity(g, disparity.view(), zone, 0); }), ErrorCategory::kInvalidInput);
  g.max_h_m = 20;
  Image<std::uint8_t> labels(3, 4, 2);
  TriangulationLayers layers;
  layers.labels = labels.view();
  EXPECT_EQ(category([&] { TriangulateDisparity(g, disparity.view(), zone, 0, layers); }),
            ErrorCategory::kInvalidInput);
  TriangulationOptions bad;
  bad.max_residual_m = 0;
  EXPECT_EQ(category([&] { TriangulateDisparity(g, disparity.view(), zone, 0, {}, bad); }),
            ErrorCategory::kInvalidInput);
  // No valid disparity: no points, and no fit was needed.
  disparity.Fill(NAN);
  TriangulationSummary summary;
  EXPECT_TRUE(TriangulateDisparity(g, disparity.view(), zone, 0, {}, {}, &summary).empty());
  EXPECT_EQ(summary.valid_disparities, 0);
}

}  // namespace
}  // namespace satstereo
