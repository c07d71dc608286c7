// Synthetic camera: an RPC generated from a known 3x4 projection is fitted back to that projection.

#include "satstereo/rpc/rpc_from_camera.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

#include "satstereo/core/error.h"
#include "satstereo/rpc/projection_fit.h"
#include "test_support.h"

namespace satstereo {
namespace {

// A frame camera 620 km up, 13 degrees off nadir, 0.5 m ground sampling, 2048 x 2048 pixels, looking
// at an ENU origin in Paris: P = K [R | -R C] in that frame.
struct SyntheticCamera {
  LocalEnuFrame frame{GeodeticPoint{2.35, 48.85, 100.0}};
  Eigen::Matrix<double, 3, 4> P;
  Eigen::Vector3d centre{-120e3, 80e3, 620e3};
  Eigen::Matrix3d K;
  Eigen::Matrix3d R;

  SyntheticCamera() {
    const double f = 1.24e6;
    K << f, 0, 1023.5, 0, f, 1023.5, 0, 0, 1;
    const Eigen::Vector3d forward = (-centre).normalized();  // towards the origin
    const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d down = forward.cross(right);
    R.row(0) = right.transpose();
    R.row(1) = down.transpose();
    R.row(2) = forward.transpose();
    P.leftCols<3>() = K * R;
    P.col(3) = -K * R * centre;
  }
  ImagePoint Project(const GeodeticPoint& g) const {
    const EnuPoint e = frame.FromGeodetic(g);
    const Eigen::Vector3d x = P * Eigen::Vector4d(e.east_m, e.north_m, e.up_m, 1.0);
    return ImagePoint{x.x() / x.z(), x.y() / x.z()};
  }
};

const GroundVolume kVolume{2.342, 2.358, 48.844, 48.856, -50.0, 350.0};

TEST(RpcFromCamera, RpcReproducesThePinholeCamera) {
  const SyntheticCamera camera;
  RpcFitSummary summary;
  const RpcModel rpc = FitRpcToCamera([&](const GeodeticPoint& g) { return camera.Project(g); }, kVolume, {}, &summary);
  std::printf("[ figures  ] %s\n", summary.BriefReport().c_str());
  EXPECT_LT(summary.rms_px, 1e-4);
  EXPECT_LT(summary.max_px, 1e-3);
  EXPECT_GT(summary.num_check_points, summary.num_fit_points / 2);
  // The image of the volume is about the camera's 2048 pixels.
  EXPECT_NEAR(rpc.samp_off, 1023.5, 300.0);
  EXPECT_GT(rpc.samp_scale, 800.0);
}

TEST(RpcFromCamera, ProjectionFitRecoversTheKnownMatrix) {
  const SyntheticCamera camera;
  const RpcModel rpc = FitRpcToCamera([&](const GeodeticPoint& g) { return camera.Project(g); }, kVolume);
  const ProjectionFit fit = FitProjection(rpc, ImageWindow{0, 0, 2048, 2048}, -50.0, 350.0);
  std::printf("[ figures  ] back-fitted 3x4: %s\n", fit.summary.BriefReport().c_str());
  // A true pinhole behind the RPC: the 3x4 fit is limited only by the RPC's own approximation
  // (compare 0.1-0.4 px on real pushbroom RPCs of this size, tests/rpc/projection_fit_test.cc).
  EXPECT_LT(fit.summary.max_px, 1e-4);

  // The known matrix expressed in the fit's ENU frame: P_known * T, with T the rigid map from the
  // fit's frame to the camera's (both are exact Cartesian frames of ECEF).
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  auto to_camera_frame = [&](const Eigen::Vector3d& q) {
    const EnuPoint e = camera.frame.FromGeodetic(fit.frame.ToGeodetic(EnuPoint{q.x(), q.y(), q.z()}));
    return Eigen::Vector3d(e.east_m, e.north_m, e.up_m);
  };
  const Eigen::Vector3d origin = to_camera_frame(Eigen::Vector3d::Zero());
  for (int axis = 0; axis < 3; ++axis) {
    T.block<3, 1>(0, axis) = (to_camera_frame(1000.0 * Eigen::Vector3d::Unit(axis)) - origin) / 1000.0;
  }
  T.block<3, 1>(0, 3) = origin;
  Eigen::Matrix<double, 3, 4> expected = camera.P * T;
  Eigen::Matrix<double, 3, 4> actual = fit.P;
  // Compare up to scale: normalize by the (2, 3) element, the depth of the frame origin.
  expected /= expected(2, 3);
  actual /= actual(2, 3);
  std::printf("[ figures  ] known P (normalized):\n");
  for (int r = 0; r < 3; ++r) {
    std::printf("[ figures  ]   %+.9e %+.9e %+.9e %+.9e\n", expected(r, 0), expected(r, 1), expected(r, 2),
                expected(r, 3));
  }
  std::printf("[ figures  ] fitted P (normalized):\n");
  for (int r = 0; r < 3; ++r) {
    std::printf("[ figures  ]   %+.9e %+.9e %+.9e %+.9e\n", actual(r, 0), actual(r, 1), actual(r, 2), actual(r, 3));
  }
  const ProjectionDecomposition known = DecomposeProjection(expected);
  const ProjectionDecomposition got = DecomposeProjection(actual);
  std::printf("[ figures  ] focal %.9g vs %.9g px, centre distance %.3g m\n", got.K(0, 0), known.K(0, 0),
              (got.camera_centre - known.camera_centre).norm());
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      EXPECT_NEAR(actual(r, c), expected(r, c), 1e-6 * std::abs(expected(r, c)) + 1e-12)
          << "P(" << r << "," << c << ")";
    }
  }
  EXPECT_NEAR(got.K(0, 0) / known.K(0, 0), 1.0, 1e-6);
  EXPECT_NEAR(got.K(1, 1) / known.K(1, 1), 1.0, 1e-6);
  EXPECT_LT((got.camera_centre - known.camera_centre).norm(), 1.0);  // metres, 620 km away
  EXPECT_LT((got.R - known.R).norm(), 1e-6);
}

TEST(RpcFromCamera, BadInputsAreNamed) {
  const SyntheticCamera camera;
  auto project = [&](const GeodeticPoint& g) { return camera.Project(g); };
  GroundVolume flat = kVolume;
  flat.max_h_m = flat.min_h_m;
  EXPECT_TRUE(
      test::ThrowsError([&] { FitRpcToCamera(project, flat); }, ErrorCategory::kInvalidInput, {"height range"}));
  auto blind = [](const GeodeticPoint&) { return ImagePoint{std::nan(""), 0.0}; };
  EXPECT_THROW(FitRpcToCamera(blind, kVolume), Error);
  RpcFitOptions few;
  few.height_levels = 2;
  EXPECT_THROW(FitRpcToCamera(project, kVolume, few), Error);
}

}  // namespace
}  // namespace satstereo
