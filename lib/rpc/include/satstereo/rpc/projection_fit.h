#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "satstereo/core/schema.h"
#include "satstereo/geo/local_enu_frame.h"
#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

// An image window in full-image pixels, (col, row) of its first pixel and its size.
struct ImageWindow {
  double x = 0, y = 0, width = 0, height = 0;
};

struct ProjectionFitOptions {
  int grid_size = 11;        // virtual points per image axis for the fit
  int height_levels = 5;     // heights from min to max for the fit
  int check_grid_size = 21;  // denser, offset check grid (residuals are measured here, not on the fit points)
  int check_height_levels = 9;
  int max_iterations = 50;  // Levenberg-Marquardt
  bool Check(std::string* why) const;
};

struct FitSummary {
  std::string termination;  // Ceres' termination type, or "linear" for the affine fit
  double rms_px = 0.0;      // over the check grid
  double max_px = 0.0;
  int num_fit_points = 0;
  int num_check_points = 0;
  int iterations = 0;
  double seconds = 0.0;
  std::string BriefReport() const;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"termination", "", 0, 0, "Ceres' termination type, or linear for the affine fit"}, o.termination);
    visit(Field{"rms_px", "px", 0, 0, "over the check grid"}, o.rms_px);
    visit(Field{"max_px", "px", 0, 0, "over the check grid"}, o.max_px);
    visit(Field{"num_fit_points", "", 0, 0, "ground points fitted"}, o.num_fit_points);
    visit(Field{"num_check_points", "", 0, 0, "ground points checked"}, o.num_check_points);
    visit(Field{"iterations", "", 0, 0, "of the solver"}, o.iterations);
    visit(Field{"seconds", "s", 0, 0, "the fit's time"}, o.seconds);
  }
};

// A 3x4 projection x ~ P [E N U 1]^T of the RPC over one window, in the local ENU frame at the
// window's ground centre. Pixels in satstereo's convention (first pixel centre at 0).
struct ProjectionFit {
  Eigen::Matrix<double, 3, 4> P;
  LocalEnuFrame frame;
  ImageWindow window;
  double min_height_m = 0, max_height_m = 0;
  FitSummary summary;
  ImagePoint Project(const EnuPoint& p) const;
};

// The affine camera [col row]^T = A [E N U 1]^T, the limit of the projective one on small tiles that
// rectification uses (de Franchis et al. 2014).
struct AffineCameraFit {
  Eigen::Matrix<double, 2, 4> A;
  LocalEnuFrame frame;
  ImageWindow window;
  double min_height_m = 0, max_height_m = 0;
  FitSummary summary;
  ImagePoint Project(const EnuPoint& p) const;
};

// Fits P to virtual correspondences: a grid over the window localized through the RPC at several
// heights, normalized DLT (Hartley & Zisserman, Alg. 7.1) then Ceres Levenberg-Marquardt on the
// reprojection error. Throws Error(kInvalidInput) for a bad window or heights (they need HMIN < HMAX),
// Error(kNumericalFailure) when localization or the solve fails.
ProjectionFit FitProjection(const RpcModel& rpc, const ImageWindow& window, double min_height_m, double max_height_m,
                            const ProjectionFitOptions& options = {});
// The same in a frame the caller chooses: two cameras fitted in one frame triangulate without a change
// of frame.
ProjectionFit FitProjection(const RpcModel& rpc, const ImageWindow& window, double min_height_m, double max_height_m,
                            const LocalEnuFrame& frame, const ProjectionFitOptions& options = {});

// Linear least squares of the affine camera on the same virtual points, residuals on the check grid.
AffineCameraFit FitAffineCamera(const RpcModel& rpc, const ImageWindow& window, double min_height_m,
                                double max_height_m, const ProjectionFitOptions& options = {});

// P = K [R | t] with K upper triangular with a positive diagonal and R a rotation (RQ decomposition).
struct ProjectionDecomposition {
  Eigen::Matrix3d K;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  Eigen::Vector3d camera_centre;  // -R^T t, in the ENU frame
};
ProjectionDecomposition DecomposeProjection(const Eigen::Matrix<double, 3, 4>& P);

// How the fit residual grows with the window size around a centre pixel: one row per size.
struct WindowSizeResidual {
  int size_px = 0;
  double projective_rms_px = 0, projective_max_px = 0;
  double affine_rms_px = 0, affine_max_px = 0;
};
struct WindowRecommendation {
  std::vector<WindowSizeResidual> table;
  int largest_projective_px = 0;  // largest tried size whose projective max residual meets the target (0: none)
  int largest_affine_px = 0;      // the same for the affine camera
};
WindowRecommendation RecommendWindowSize(const RpcModel& rpc, const ImagePoint& centre, double min_height_m,
                                         double max_height_m, double target_max_px,
                                         const std::vector<int>& sizes_px = {128, 256, 512, 1024, 2048, 4096, 8192});

}  // namespace satstereo
