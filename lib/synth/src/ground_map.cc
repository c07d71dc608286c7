#include "satstereo/synth/ground_map.h"

#include <Eigen/Dense>
#include <vector>

#include "satstereo/core/error.h"
#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

EnuToGridMap::EnuToGridMap(const LocalEnuFrame& frame, const UtmZone& zone, const Eigen::Vector3d& enu_min,
                           const Eigen::Vector3d& enu_max)
    : frame_(&frame), zone_(zone), centre_(0.5 * (enu_min + enu_max)), half_(0.5 * (enu_max - enu_min)) {
  for (int k = 0; k < 3; ++k) half_[k] = std::max(half_[k], 1.0);
  auto sample = [&](int count_xy, int count_z, double offset, std::vector<Eigen::Vector3d>* points) {
    for (int a = 0; a < count_xy; ++a) {
      for (int b = 0; b < count_xy; ++b) {
        for (int c = 0; c < count_z; ++c) {
          const Eigen::Vector3d t(-1 + 2 * (a + offset) / (count_xy - 1 + 2 * offset),
                                  -1 + 2 * (b + offset) / (count_xy - 1 + 2 * offset),
                                  -1 + 2 * (c + offset) / (count_z - 1 + 2 * offset));
          points->push_back(centre_ + half_.cwiseProduct(t));
        }
      }
    }
  };
  std::vector<Eigen::Vector3d> fit;
  sample(9, 6, 0.0, &fit);
  Eigen::MatrixXd a(fit.size(), 20);
  Eigen::MatrixXd rhs(fit.size(), 3);
  for (std::size_t i = 0; i < fit.size(); ++i) {
    const Eigen::Vector3d t = (fit[i] - centre_).cwiseQuotient(half_);
    double m[20];
    RpcMonomials(t.x(), t.y(), t.z(), m);
    for (int k = 0; k < 20; ++k) a(i, k) = m[k];
    rhs.row(i) = Exact(fit[i]).transpose();
  }
  const Eigen::MatrixXd solution = a.colPivHouseholderQr().solve(rhs);
  for (int d = 0; d < 3; ++d) {
    for (int k = 0; k < 20; ++k) coefficients_[d][k] = solution(k, d);
  }
  Eigen::Matrix3d linear;
  for (int k = 0; k < 3; ++k) linear.col(k) = MapDirection(Eigen::Vector3d::Unit(k));
  linear_inverse_ = linear.inverse();
  std::vector<Eigen::Vector3d> check;
  sample(8, 5, 0.5, &check);
  for (const Eigen::Vector3d& p : check) max_error_m_ = std::max(max_error_m_, ((*this)(p)-Exact(p)).norm());
  if (!(max_error_m_ < 1e-5)) {
    throw Error(ErrorCategory::kNumericalFailure,
                "ENU to UTM map: cubic error " + std::to_string(max_error_m_) + " m (the scene is too large)");
  }
}

Eigen::Vector3d EnuToGridMap::Exact(const Eigen::Vector3d& enu) const {
  const GeodeticPoint g = frame_->ToGeodetic({enu.x(), enu.y(), enu.z()});
  const MapPoint u = GeodeticToUtm(g.lon_deg, g.lat_deg, zone_);
  return {u.easting_m, u.northing_m, g.h_m};
}

Eigen::Vector3d EnuToGridMap::operator()(const Eigen::Vector3d& enu) const {
  const Eigen::Vector3d t = (enu - centre_).cwiseQuotient(half_);
  double m[20];
  RpcMonomials(t.x(), t.y(), t.z(), m);
  Eigen::Vector3d out;
  for (int d = 0; d < 3; ++d) {
    double v = 0;
    for (int k = 0; k < 20; ++k) v += coefficients_[d][k] * m[k];
    out[d] = v;
  }
  return out;
}

Eigen::Vector3d EnuToGridMap::MapDirection(const Eigen::Vector3d& v) const {
  // Monomials 1, 2, 3 are x, y, z: their coefficients are the Jacobian at the centre (per half extent).
  Eigen::Vector3d out;
  for (int d = 0; d < 3; ++d) {
    out[d] = coefficients_[d][1] * v.x() / half_.x() + coefficients_[d][2] * v.y() / half_.y() +
             coefficients_[d][3] * v.z() / half_.z();
  }
  return out;
}

Eigen::Vector3d EnuToGridMap::Inverse(const Eigen::Vector3d& grid) const {
  // The map is a rotation and a scale to a few parts per thousand plus curvature: each step gains
  // about three digits.
  Eigen::Vector3d enu = centre_ + linear_inverse_ * (grid - (*this)(centre_));
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d step = linear_inverse_ * (grid - (*this)(enu));
    enu += step;
    if (step.norm() < 1e-9) break;
  }
  return enu;
}

}  // namespace satstereo
