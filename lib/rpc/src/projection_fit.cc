#include "satstereo/rpc/projection_fit.h"

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "satstereo/core/error.h"

namespace satstereo {

namespace {

struct Correspondence {
  Eigen::Vector3d enu;
  Eigen::Vector2d pixel;
};

// Virtual correspondences: an n x n grid over the window (offset by half a cell when `offset`, so
// that check points fall between fit points) at `levels` heights, localized through the RPC.
std::vector<Correspondence> VirtualPoints(const RpcModel& rpc, const LocalEnuFrame& frame, const ImageWindow& w,
                                          double hmin, double hmax, int n, int levels, bool offset) {
  std::vector<Correspondence> out;
  out.reserve(static_cast<std::size_t>(n) * n * levels);
  for (int k = 0; k < levels; ++k) {
    const double h = levels == 1 ? 0.5 * (hmin + hmax) : hmin + (hmax - hmin) * k / (levels - 1);
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const double fi = offset ? (i + 0.5) / n : (n == 1 ? 0.5 : static_cast<double>(i) / (n - 1));
        const double fj = offset ? (j + 0.5) / n : (n == 1 ? 0.5 : static_cast<double>(j) / (n - 1));
        // The window covers pixel centres x .. x + width - 1.
        const double col = w.x + fi * (w.width - 1);
        const double row = w.y + fj * (w.height - 1);
        double lon = 0, lat = 0;
        rpc.Localize(col, row, h, &lon, &lat);
        const EnuPoint e = frame.FromGeodetic({lon, lat, h});
        out.push_back({Eigen::Vector3d(e.east_m, e.north_m, e.up_m), Eigen::Vector2d(col, row)});
      }
    }
  }
  return out;
}

void CheckInputs(const RpcModel& rpc, const ImageWindow& w, double hmin, double hmax,
                 const ProjectionFitOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "projection fit options: " + why);
  if (!(w.width >= 2 && w.height >= 2) || !std::isfinite(w.x) || !std::isfinite(w.y)) {
    throw Error(ErrorCategory::kInvalidInput, rpc.source + ": fit window must be at least 2 x 2 pixels");
  }
  // Points of one height leave the projection's height column undetermined (RMS 0, any column).
  if (!std::isfinite(hmin) || !std::isfinite(hmax) || !(hmin < hmax)) {
    throw Error(ErrorCategory::kInvalidInput, rpc.source + ": height range [" + std::to_string(hmin) + ", " +
                                                  std::to_string(hmax) +
                                                  "] is empty, flat or not finite: a fit needs HMIN < HMAX");
  }
}

LocalEnuFrame FrameAtWindowCentre(const RpcModel& rpc, const ImageWindow& w, double hmin, double hmax) {
  const double h = 0.5 * (hmin + hmax);
  double lon = 0, lat = 0;
  rpc.Localize(w.x + 0.5 * (w.width - 1), w.y + 0.5 * (w.height - 1), h, &lon, &lat);
  return LocalEnuFrame({lon, lat, h});
}

// The frame at the window's ground centre, the fit points and the (denser, offset) check points.
struct FitProblem {
  LocalEnuFrame frame;
  std::vector<Correspondence> fit;
  std::vector<Correspondence> check;
};

FitProblem PrepareFit(const RpcModel& rpc, const ImageWindow& window, double hmin, double hmax,
                      const ProjectionFitOptions& options, const LocalEnuFrame* frame = nullptr) {
  CheckInputs(rpc, window, hmin, hmax, options);
  FitProblem p{frame ? *frame : FrameAtWindowCentre(rpc, window, hmin, hmax), {}, {}};
  p.fit = VirtualPoints(rpc, p.frame, window, hmin, hmax, options.grid_size, options.height_levels, false);
  p.check = VirtualPoints(rpc, p.frame, window, hmin, hmax, options.check_grid_size, options.check_height_levels, true);
  return p;
}

// Isotropic normalization (Hartley): centroid at 0, mean distance sqrt(dim).
template <int D>
Eigen::Matrix<double, D + 1, D + 1> Normalizer(const std::vector<Eigen::Matrix<double, D, 1>>& points) {
  Eigen::Matrix<double, D, 1> mean = Eigen::Matrix<double, D, 1>::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  double spread = 0;
  for (const auto& p : points) spread += (p - mean).norm();
  spread /= static_cast<double>(points.size());
  const double s = spread > 0 ? std::sqrt(static_cast<double>(D)) / spread : 1.0;
  Eigen::Matrix<double, D + 1, D + 1> T = Eigen::Matrix<double, D + 1, D + 1>::Identity();
  T.template topLeftCorner<D, D>() *= s;
  T.template topRightCorner<D, 1>() = -s * mean;
  return T;
}

struct ReprojectionError {
  ReprojectionError(const Eigen::Vector3d& X, const Eigen::Vector2d& x) : X_(X), x_(x) {}
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    const T u = p[0] * X_(0) + p[1] * X_(1) + p[2] * X_(2) + p[3];
    const T v = p[4] * X_(0) + p[5] * X_(1) + p[6] * X_(2) + p[7];
    const T w = p[8] * X_(0) + p[9] * X_(1) + p[10] * X_(2) + p[11];
    residual[0] = u / w - x_(0);
    residual[1] = v / w - x_(1);
    return true;
  }
  Eigen::Vector3d X_;
  Eigen::Vector2d x_;
};

template <typename Camera>
void MeasureResiduals(const Camera& camera, const std::vector<Correspondence>& check, FitSummary* summary) {
  double sum2 = 0, worst = 0;
  for (const auto& c : check) {
    const ImagePoint p = camera.Project({c.enu(0), c.enu(1), c.enu(2)});
    const double e = std::hypot(p.col - c.pixel(0), p.row - c.pixel(1));
    sum2 += e * e;
    worst = std::max(worst, e);
  }
  summary->rms_px = std::sqrt(sum2 / static_cast<double>(check.size()));
  summary->max_px = worst;
  summary->num_check_points = static_cast<int>(check.size());
}

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

bool ProjectionFitOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& text) {
    if (why != nullptr) *why = text;
    return false;
  };
  if (grid_size < 3) return fail("grid_size " + std::to_string(grid_size) + " must be >= 3");
  if (height_levels < 2) return fail("height_levels " + std::to_string(height_levels) + " must be >= 2");
  if (check_grid_size < 2) return fail("check_grid_size must be >= 2");
  if (check_height_levels < 2) return fail("check_height_levels must be >= 2");
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  return true;
}

std::string FitSummary::BriefReport() const {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer),
                "%s: RMS %.4f px, max %.4f px over %d check points (%d fit points, %d iterations, %.1f ms)",
                termination.c_str(), rms_px, max_px, num_check_points, num_fit_points, iterations, seconds * 1e3);
  return buffer;
}

ImagePoint ProjectionFit::Project(const EnuPoint& e) const {
  const Eigen::Vector3d x = P * Eigen::Vector4d(e.east_m, e.north_m, e.up_m, 1.0);
  return {x(0) / x(2), x(1) / x(2)};
}

ImagePoint AffineCameraFit::Project(const EnuPoint& e) const {
  const Eigen::Vector2d x = A * Eigen::Vector4d(e.east_m, e.north_m, e.up_m, 1.0);
  return {x(0), x(1)};
}

ProjectionFit FitProjection(const RpcModel& rpc, const ImageWindow& window, double hmin, double hmax,
                            const ProjectionFitOptions& options) {
  CheckInputs(rpc, window, hmin, hmax, options);  // before the frame's localization needs them
  return FitProjection(rpc, window, hmin, hmax, FrameAtWindowCentre(rpc, window, hmin, hmax), options);
}

ProjectionFit FitProjection(const RpcModel& rpc, const ImageWindow& window, double hmin, double hmax,
                            const LocalEnuFrame& enu_frame, const ProjectionFitOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const FitProblem points = PrepareFit(rpc, window, hmin, hmax, options, &enu_frame);
  const LocalEnuFrame& frame = points.frame;
  const auto& fit = points.fit;
  const auto& check = points.check;

  // Normalized DLT.
  std::vector<Eigen::Vector3d> X;
  std::vector<Eigen::Vector2d> x;
  for (const auto& c : fit) {
    X.push_back(c.enu);
    x.push_back(c.pixel);
  }
  const Eigen::Matrix4d TX = Normalizer<3>(X);
  const Eigen::Matrix3d Tx = Normalizer<2>(x);
  Eigen::MatrixXd A(2 * fit.size(), 12);
  for (std::size_t i = 0; i < fit.size(); ++i) {
    const Eigen::Vector4d Xn = TX * X[i].homogeneous();
    const Eigen::Vector3d xn = Tx * x[i].homogeneous();
    A.row(2 * i) << Xn.transpose(), Eigen::RowVector4d::Zero(), -xn(0) * Xn.transpose();
    A.row(2 * i + 1) << Eigen::RowVector4d::Zero(), Xn.transpose(), -xn(1) * Xn.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  Eigen::Matrix<double, 12, 1> p = svd.matrixV().col(11);

  // Levenberg-Marquardt in normalized coordinates, P kept on the unit sphere (its scale is free).
  ceres::Problem problem;
  for (std::size_t i = 0; i < fit.size(); ++i) {
    const Eigen::Vector4d Xn = TX * X[i].homogeneous();
    const Eigen::Vector3d xn = Tx * x[i].homogeneous();
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ReprojectionError, 2, 12>(
                                 new ReprojectionError(Xn.hnormalized(), xn.hnormalized())),
                             nullptr, p.data());
  }
  problem.SetManifold(p.data(), new ceres::SphereManifold<12>());
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = 1e-15;
  solver_options.gradient_tolerance = 1e-15;
  solver_options.parameter_tolerance = 1e-14;
  solver_options.num_threads = 1;  // deterministic, and the caller parallelizes over tiles
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &problem, &ceres_summary);
  if (!ceres_summary.IsSolutionUsable()) {
    throw Error(ErrorCategory::kNumericalFailure, rpc.source + ": projection fit failed: " + ceres_summary.message);
  }
  Eigen::Matrix<double, 3, 4> Pn;
  Pn << p(0), p(1), p(2), p(3), p(4), p(5), p(6), p(7), p(8), p(9), p(10), p(11);

  ProjectionFit result{Tx.inverse() * Pn * TX, frame, window, hmin, hmax, {}};
  result.P /= result.P.block<1, 3>(2, 0).norm();  // a readable scale: unit principal-ray row
  result.summary.termination = ceres::TerminationTypeToString(ceres_summary.termination_type);
  result.summary.iterations = static_cast<int>(ceres_summary.iterations.size());
  result.summary.num_fit_points = static_cast<int>(fit.size());
  MeasureResiduals(result, check, &result.summary);
  result.summary.seconds = Seconds(start);
  return result;
}

AffineCameraFit FitAffineCamera(const RpcModel& rpc, const ImageWindow& window, double hmin, double hmax,
                                const ProjectionFitOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const FitProblem points = PrepareFit(rpc, window, hmin, hmax, options);
  const LocalEnuFrame& frame = points.frame;
  const auto& fit = points.fit;
  const auto& check = points.check;
  Eigen::MatrixXd M(fit.size(), 4);
  Eigen::MatrixXd b(fit.size(), 2);
  for (std::size_t i = 0; i < fit.size(); ++i) {
    M.row(i) << fit[i].enu.transpose(), 1.0;
    b.row(i) = fit[i].pixel.transpose();
  }
  const Eigen::MatrixXd solution = M.colPivHouseholderQr().solve(b);  // 4 x 2
  AffineCameraFit result{solution.transpose(), frame, window, hmin, hmax, {}};
  result.summary.termination = "linear";
  result.summary.num_fit_points = static_cast<int>(fit.size());
  MeasureResiduals(result, check, &result.summary);
  result.summary.seconds = Seconds(start);
  return result;
}

ProjectionDecomposition DecomposeProjection(const Eigen::Matrix<double, 3, 4>& P) {
  // RQ of the left 3x3 block through QR of its row-reversed transpose.
  const Eigen::Matrix3d M = P.leftCols<3>();
  Eigen::Matrix3d flip;
  flip << 0, 0, 1, 0, 1, 0, 1, 0, 0;
  const Eigen::HouseholderQR<Eigen::Matrix3d> qr((flip * M).transpose());
  Eigen::Matrix3d Q = qr.householderQ();
  Eigen::Matrix3d Rm = qr.matrixQR().triangularView<Eigen::Upper>();
  Eigen::Matrix3d K = flip * Rm.transpose() * flip;
  Eigen::Matrix3d R = flip * Q.transpose();
  // Positive diagonal of K.
  for (int i = 0; i < 3; ++i) {
    if (K(i, i) < 0) {
      K.col(i) *= -1;
      R.row(i) *= -1;
    }
  }
  Eigen::Vector3d t = K.inverse() * P.col(3);
  if (R.determinant() < 0) {  // P is defined up to sign
    R = -R;
    t = -t;
  }
  const double scale = K(2, 2);
  ProjectionDecomposition d{K / scale, R, t, -R.transpose() * t};
  return d;
}

WindowRecommendation RecommendWindowSize(const RpcModel& rpc, const ImagePoint& centre, double hmin, double hmax,
                                         double target_max_px, const std::vector<int>& sizes_px) {
  WindowRecommendation out;
  for (int size : sizes_px) {
    const ImageWindow w{centre.col - 0.5 * (size - 1), centre.row - 0.5 * (size - 1), static_cast<double>(size),
                        static_cast<double>(size)};
    WindowSizeResidual row;
    row.size_px = size;
    const ProjectionFit projective = FitProjection(rpc, w, hmin, hmax);
    const AffineCameraFit affine = FitAffineCamera(rpc, w, hmin, hmax);
    row.projective_rms_px = projective.summary.rms_px;
    row.projective_max_px = projective.summary.max_px;
    row.affine_rms_px = affine.summary.rms_px;
    row.affine_max_px = affine.summary.max_px;
    if (row.projective_max_px <= target_max_px) out.largest_projective_px = std::max(out.largest_projective_px, size);
    if (row.affine_max_px <= target_max_px) out.largest_affine_px = std::max(out.largest_affine_px, size);
    out.table.push_back(row);
  }
  return out;
}

}  // namespace satstereo
