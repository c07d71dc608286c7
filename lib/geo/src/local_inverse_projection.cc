#include "satstereo/geo/local_inverse_projection.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "satstereo/core/error.h"

namespace satstereo {

namespace {

void Monomials(double x, double y, double* m) {
  m[0] = 1;
  m[1] = x;
  m[2] = y;
  m[3] = x * x;
  m[4] = x * y;
  m[5] = y * y;
  m[6] = x * x * x;
  m[7] = x * x * y;
  m[8] = x * y * y;
  m[9] = y * y * y;
}

constexpr double kMetresPerDegree = 111.32e3;  // of latitude, and of longitude at the equator

}  // namespace

LocalInverseProjection::LocalInverseProjection(const ProjectedCrs& crs, const MapBounds& box) {
  const std::array<double, 2> lo{box.min_e, box.min_n}, hi{box.max_e, box.max_n};
  for (int a = 0; a < 2; ++a) {
    if (!std::isfinite(lo[a]) || !std::isfinite(hi[a]) || !(lo[a] <= hi[a])) {
      throw Error(ErrorCategory::kInvalidInput, "local inverse projection: the box is empty or not finite");
    }
    centre_[a] = 0.5 * (lo[a] + hi[a]);
    half_[a] = std::max(0.5 * (hi[a] - lo[a]), 1.0);  // a degenerate box still gets a metre around it
  }
  // The fit on a 7 x 7 grid of Chebyshev-like nodes, the check on the 6 x 6 grid between them.
  const auto node = [](int i, int n) { return -std::cos(std::numbers::pi * i / (n - 1)); };
  const auto point = [&](double x, double y) { return MapPoint{centre_[0] + half_[0] * x, centre_[1] + half_[1] * y}; };
  constexpr int kNodes = 7;
  Eigen::MatrixXd design(kNodes * kNodes, kTerms), values(kNodes * kNodes, 2);
  int row = 0;
  for (int j = 0; j < kNodes; ++j) {
    for (int i = 0; i < kNodes; ++i, ++row) {
      double m[kTerms];
      Monomials(node(i, kNodes), node(j, kNodes), m);
      for (int t = 0; t < kTerms; ++t) design(row, t) = m[t];
      crs.Inverse(point(node(i, kNodes), node(j, kNodes)), &values(row, 0), &values(row, 1));
    }
  }
  const Eigen::MatrixXd solution = design.colPivHouseholderQr().solve(values);
  for (int a = 0; a < 2; ++a) {
    for (int t = 0; t < kTerms; ++t) coefficients_[a][t] = solution(t, a);
  }
  for (int j = 0; j + 1 < kNodes; ++j) {
    for (int i = 0; i + 1 < kNodes; ++i) {
      const MapPoint p =
          point(0.5 * (node(i, kNodes) + node(i + 1, kNodes)), 0.5 * (node(j, kNodes) + node(j + 1, kNodes)));
      double lon = 0, lat = 0, fit_lon = 0, fit_lat = 0;
      crs.Inverse(p, &lon, &lat);
      Inverse(p, &fit_lon, &fit_lat);
      const double lon_m = kMetresPerDegree * std::cos(lat * std::numbers::pi / 180);
      max_error_m_ =
          std::max({max_error_m_, lon_m * std::abs(fit_lon - lon), kMetresPerDegree * std::abs(fit_lat - lat)});
    }
  }
  if (!std::isfinite(max_error_m_)) max_error_m_ = std::numeric_limits<double>::infinity();
}

bool LocalInverseProjection::Contains(const MapPoint& p) const {
  return std::abs(p.easting_m - centre_[0]) <= half_[0] && std::abs(p.northing_m - centre_[1]) <= half_[1];
}

void LocalInverseProjection::Inverse(const MapPoint& p, double* lon_deg, double* lat_deg) const {
  double m[kTerms];
  Monomials((p.easting_m - centre_[0]) / half_[0], (p.northing_m - centre_[1]) / half_[1], m);
  double out[2] = {0, 0};
  for (int a = 0; a < 2; ++a) {
    for (int t = 0; t < kTerms; ++t) out[a] += coefficients_[a][t] * m[t];
  }
  *lon_deg = out[0];
  *lat_deg = out[1];
}

}  // namespace satstereo
