#include "satstereo/rpc/rpc_from_camera.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "satstereo/core/error.h"

namespace satstereo {

namespace {

struct Sample {
  double lon, lat, h;
  ImagePoint pixel;
};

std::vector<Sample> Grid(const std::function<ImagePoint(const GeodeticPoint&)>& camera, const GroundVolume& v, int n,
                         int levels, double offset) {
  std::vector<Sample> samples;
  samples.reserve(static_cast<std::size_t>(n) * n * levels);
  auto at = [offset](double lo, double hi, int i, int count) {
    return lo + (hi - lo) * (count == 1 ? 0.5 : (i + offset) / (count - 1 + 2 * offset));
  };
  for (int k = 0; k < levels; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        Sample s;
        s.lon = at(v.min_lon_deg, v.max_lon_deg, i, n);
        s.lat = at(v.min_lat_deg, v.max_lat_deg, j, n);
        s.h = at(v.min_h_m, v.max_h_m, k, levels);
        s.pixel = camera(GeodeticPoint{s.lon, s.lat, s.h});
        if (!std::isfinite(s.pixel.col) || !std::isfinite(s.pixel.row)) {
          char text[160];
          std::snprintf(text, sizeof(text), "RPC fit: the camera gives no pixel for (lon %.6f, lat %.6f, h %.1f)",
                        s.lon, s.lat, s.h);
          throw Error(ErrorCategory::kDegenerateGeometry, text);
        }
        samples.push_back(s);
      }
    }
  }
  return samples;
}

// One image axis: target = num(m) / den(m) with den[0] = 1; unknowns num[0..19], den[1..19].
RationalPolynomial SolveAxis(const std::vector<std::array<double, 20>>& monomials, const std::vector<double>& target,
                             const RpcFitOptions& options) {
  const int n = static_cast<int>(target.size());
  const int unknowns = 39;
  RationalPolynomial p;
  p.den[0] = 1.0;
  std::vector<double> weight(n, 1.0);
  for (int pass = 0; pass <= options.reweighting_iterations; ++pass) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n + unknowns - 1, unknowns);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(n + unknowns - 1);
    for (int r = 0; r < n; ++r) {
      for (int k = 0; k < 20; ++k) A(r, k) = weight[r] * monomials[r][k];
      for (int k = 1; k < 20; ++k) A(r, 19 + k) = -weight[r] * target[r] * monomials[r][k];
      b(r) = weight[r] * target[r];
    }
    // Tikhonov rows on every coefficient but the constant of the numerator.
    const double lambda = std::sqrt(options.regularization);
    for (int u = 1; u < unknowns; ++u) A(n + u - 1, u) = lambda;
    const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
    if (!x.allFinite()) throw Error(ErrorCategory::kDegenerateGeometry, "RPC fit: singular least-squares problem");
    for (int k = 0; k < 20; ++k) p.num[k] = x(k);
    for (int k = 1; k < 20; ++k) p.den[k] = x(19 + k);
    // Reweight: the linear residual is den * (true residual); dividing by den minimizes the latter.
    for (int r = 0; r < n; ++r) {
      double den = 0.0;
      for (int k = 0; k < 20; ++k) den += p.den[k] * monomials[r][k];
      if (!(std::abs(den) > 1e-6)) {
        throw Error(ErrorCategory::kDegenerateGeometry, "RPC fit: a denominator vanishes inside the volume");
      }
      weight[r] = 1.0 / std::abs(den);
    }
  }
  return p;
}

}  // namespace

bool GroundVolume::Check(std::string* why) const {
  const double values[] = {min_lon_deg, max_lon_deg, min_lat_deg, max_lat_deg, min_h_m, max_h_m};
  for (double v : values) {
    if (!std::isfinite(v)) return *why = "the ground volume has a non-finite bound", false;
  }
  if (!(max_lon_deg > min_lon_deg)) return *why = "longitude range is empty", false;
  if (!(max_lat_deg > min_lat_deg)) return *why = "latitude range is empty", false;
  if (!(max_h_m > min_h_m)) return *why = "height range is empty (an RPC needs several heights)", false;
  if (min_lat_deg < -90 || max_lat_deg > 90) return *why = "latitude outside [-90, 90]", false;
  return true;
}

bool RpcFitOptions::Check(std::string* why) const {
  if (grid_size < 5 || height_levels < 4) {
    return *why = "grid_size must be >= 5 and height_levels >= 4 (a cubic in 3 variables)", false;
  }
  if (check_grid_size < 2 || check_height_levels < 2) return *why = "the check grid needs >= 2 points per axis", false;
  if (reweighting_iterations < 0) return *why = "reweighting_iterations must be >= 0", false;
  if (!(regularization >= 0.0) || !std::isfinite(regularization)) {
    return *why = "regularization must be finite and >= 0", false;
  }
  return true;
}

std::string RpcFitSummary::BriefReport() const {
  char text[160];
  std::snprintf(text, sizeof(text), "RPC fit: RMS %.3g px, max %.3g px over %d check points (%d fit points)", rms_px,
                max_px, num_check_points, num_fit_points);
  return text;
}

RpcModel FitRpcToCamera(const std::function<ImagePoint(const GeodeticPoint&)>& camera, const GroundVolume& volume,
                        const RpcFitOptions& options, RpcFitSummary* summary) {
  std::string why;
  if (!volume.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "RPC fit: " + why);
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "RPC fit options: " + why);

  const std::vector<Sample> fit = Grid(camera, volume, options.grid_size, options.height_levels, 0.0);
  RpcModel rpc;
  rpc.lon_off = 0.5 * (volume.min_lon_deg + volume.max_lon_deg);
  rpc.lat_off = 0.5 * (volume.min_lat_deg + volume.max_lat_deg);
  rpc.height_off = 0.5 * (volume.min_h_m + volume.max_h_m);
  rpc.lon_scale = 0.5 * (volume.max_lon_deg - volume.min_lon_deg);
  rpc.lat_scale = 0.5 * (volume.max_lat_deg - volume.min_lat_deg);
  rpc.height_scale = 0.5 * (volume.max_h_m - volume.min_h_m);
  double min_col = fit[0].pixel.col, max_col = min_col, min_row = fit[0].pixel.row, max_row = min_row;
  for (const Sample& s : fit) {
    min_col = std::min(min_col, s.pixel.col);
    max_col = std::max(max_col, s.pixel.col);
    min_row = std::min(min_row, s.pixel.row);
    max_row = std::max(max_row, s.pixel.row);
  }
  rpc.samp_off = 0.5 * (min_col + max_col);
  rpc.line_off = 0.5 * (min_row + max_row);
  rpc.samp_scale = std::max(0.5 * (max_col - min_col), 1.0);
  rpc.line_scale = std::max(0.5 * (max_row - min_row), 1.0);
  if (options.rpc00b_normalization) {
    // Rounded offsets, then scales rounded up and widened by the offset's shift.
    auto normalize = [](double* off, double* scale, double unit) {
      const double lo = *off - *scale, hi = *off + *scale;
      *off = std::round(*off / unit) * unit;
      *scale = std::max(unit, std::ceil(std::max(hi - *off, *off - lo) / unit - 1e-9) * unit);
    };
    normalize(&rpc.lon_off, &rpc.lon_scale, 1e-4);
    normalize(&rpc.lat_off, &rpc.lat_scale, 1e-4);
    normalize(&rpc.height_off, &rpc.height_scale, 1.0);
    normalize(&rpc.samp_off, &rpc.samp_scale, 1.0);
    normalize(&rpc.line_off, &rpc.line_scale, 1.0);
  }
  rpc.source = "RPC fitted to a camera";

  std::vector<std::array<double, 20>> monomials(fit.size());
  std::vector<double> cols(fit.size()), rows(fit.size());
  for (std::size_t i = 0; i < fit.size(); ++i) {
    RpcMonomials((fit[i].lon - rpc.lon_off) / rpc.lon_scale, (fit[i].lat - rpc.lat_off) / rpc.lat_scale,
                 (fit[i].h - rpc.height_off) / rpc.height_scale, monomials[i].data());
    cols[i] = (fit[i].pixel.col - rpc.samp_off) / rpc.samp_scale;
    rows[i] = (fit[i].pixel.row - rpc.line_off) / rpc.line_scale;
  }
  rpc.samp = SolveAxis(monomials, cols, options);
  rpc.line = SolveAxis(monomials, rows, options);

  if (summary != nullptr) {
    const std::vector<Sample> check = Grid(camera, volume, options.check_grid_size, options.check_height_levels, 0.5);
    double sum2 = 0.0, worst = 0.0;
    for (const Sample& s : check) {
      const ImagePoint p = rpc.Project(s.lon, s.lat, s.h);
      const double e = std::hypot(p.col - s.pixel.col, p.row - s.pixel.row);
      sum2 += e * e;
      worst = std::max(worst, e);
    }
    summary->rms_px = std::sqrt(sum2 / check.size());
    summary->max_px = worst;
    summary->num_fit_points = static_cast<int>(fit.size());
    summary->num_check_points = static_cast<int>(check.size());
  }
  return rpc;
}

}  // namespace satstereo
