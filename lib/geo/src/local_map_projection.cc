#include "satstereo/geo/local_map_projection.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "satstereo/core/error.h"

namespace satstereo {

namespace {

// The monomials x^i y^j z^k, i + j + k <= 3, of normalized coordinates.
void Monomials(double x, double y, double z, double* m) {
  const double x2 = x * x, y2 = y * y, z2 = z * z;
  m[0] = 1;
  m[1] = x;
  m[2] = y;
  m[3] = z;
  m[4] = x2;
  m[5] = x * y;
  m[6] = x * z;
  m[7] = y2;
  m[8] = y * z;
  m[9] = z2;
  m[10] = x2 * x;
  m[11] = x2 * y;
  m[12] = x2 * z;
  m[13] = x * y2;
  m[14] = x * y * z;
  m[15] = x * z2;
  m[16] = y2 * y;
  m[17] = y2 * z;
  m[18] = y * z2;
  m[19] = z2 * z;
}

// The exact chain: easting, northing, height, longitude, latitude.
std::array<double, 5> Exact(const LocalEnuFrame& frame, const ProjectedCrs& crs, const EnuPoint& p) {
  const GeodeticPoint g = frame.ToGeodetic(p);
  const MapPoint u = crs.Forward(g.lon_deg, g.lat_deg);
  return {u.easting_m, u.northing_m, g.h_m, g.lon_deg, g.lat_deg};
}

constexpr double kMetresPerDegree = 111.32e3;  // of latitude, and of longitude at the equator

}  // namespace

LocalMapProjection::LocalMapProjection(const LocalEnuFrame& frame, const ProjectedCrs& crs, const EnuPoint& low,
                                       const EnuPoint& high) {
  const std::array<double, 3> lo{low.east_m, low.north_m, low.up_m}, hi{high.east_m, high.north_m, high.up_m};
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(lo[a]) || !std::isfinite(hi[a]) || !(lo[a] < hi[a])) {
      throw Error(ErrorCategory::kInvalidInput, "local map projection: the box is empty or not finite");
    }
    centre_[a] = 0.5 * (lo[a] + hi[a]);
    half_[a] = 0.5 * (hi[a] - lo[a]);
  }
  // The fit on a 7 x 7 x 5 grid of the box (Chebyshev-like nodes keep the ends tight); the check on
  // the 6 x 6 x 4 grid between its nodes.
  const auto node = [](int i, int n) { return -std::cos(std::numbers::pi * i / (n - 1)); };
  const auto point = [&](double x, double y, double z) {
    return EnuPoint{centre_[0] + half_[0] * x, centre_[1] + half_[1] * y, centre_[2] + half_[2] * z};
  };
  constexpr int kXy = 7, kZ = 5;
  Eigen::MatrixXd design(kXy * kXy * kZ, kTerms);
  Eigen::MatrixXd values(kXy * kXy * kZ, kOutputs);
  int row = 0;
  for (int k = 0; k < kZ; ++k) {
    for (int j = 0; j < kXy; ++j) {
      for (int i = 0; i < kXy; ++i, ++row) {
        const double x = node(i, kXy), y = node(j, kXy), z = node(k, kZ);
        double m[kTerms];
        Monomials(x, y, z, m);
        for (int t = 0; t < kTerms; ++t) design(row, t) = m[t];
        const std::array<double, kOutputs> e = Exact(frame, crs, point(x, y, z));
        for (int a = 0; a < kOutputs; ++a) values(row, a) = e[a];
      }
    }
  }
  const Eigen::MatrixXd solution = design.colPivHouseholderQr().solve(values);
  for (int a = 0; a < kOutputs; ++a) {
    for (int t = 0; t < kTerms; ++t) coefficients_[a][t] = solution(t, a);
  }
  for (int k = 0; k < kZ - 1; ++k) {
    for (int j = 0; j < kXy - 1; ++j) {
      for (int i = 0; i < kXy - 1; ++i) {
        const double x = 0.5 * (node(i, kXy) + node(i + 1, kXy)), y = 0.5 * (node(j, kXy) + node(j + 1, kXy));
        const double z = 0.5 * (node(k, kZ) + node(k + 1, kZ));
        const EnuPoint p = point(x, y, z);
        const std::array<double, kOutputs> e = Exact(frame, crs, p);
        double f[kOutputs];
        Evaluate(p, 0, kOutputs, f);
        for (int a = 0; a < 3; ++a) max_error_m_ = std::max(max_error_m_, std::abs(f[a] - e[a]));
        const double lon_m = kMetresPerDegree * std::cos(e[4] * std::numbers::pi / 180);
        max_geodetic_error_m_ = std::max({max_geodetic_error_m_, std::abs(f[2] - e[2]), lon_m * std::abs(f[3] - e[3]),
                                          kMetresPerDegree * std::abs(f[4] - e[4])});
      }
    }
  }
}

bool LocalMapProjection::Contains(const EnuPoint& p) const {
  return std::abs(p.east_m - centre_[0]) <= half_[0] && std::abs(p.north_m - centre_[1]) <= half_[1] &&
         std::abs(p.up_m - centre_[2]) <= half_[2];
}

void LocalMapProjection::Evaluate(const EnuPoint& p, int first, int count, double* out) const {
  double m[kTerms];
  Monomials((p.east_m - centre_[0]) / half_[0], (p.north_m - centre_[1]) / half_[1], (p.up_m - centre_[2]) / half_[2],
            m);
  for (int a = 0; a < count; ++a) {
    out[a] = 0;
    for (int t = 0; t < kTerms; ++t) out[a] += coefficients_[first + a][t] * m[t];
  }
}

void LocalMapProjection::Map(const EnuPoint& p, double* easting_m, double* northing_m, double* h_m) const {
  double out[3];
  Evaluate(p, 0, 3, out);  // easting, northing, height
  *easting_m = out[0];
  *northing_m = out[1];
  *h_m = out[2];
}

GeodeticPoint LocalMapProjection::Geodetic(const EnuPoint& p) const {
  double out[3];
  Evaluate(p, 2, 3, out);  // height, longitude, latitude
  return {out[1], out[2], out[0]};
}

}  // namespace satstereo
