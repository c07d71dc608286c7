#pragma once

#include <Eigen/Core>
#include <array>

#include "satstereo/geo/local_enu_frame.h"
#include "satstereo/geo/utm.h"

namespace satstereo {

// The map from a scene's local ENU frame to its UTM grid with ellipsoidal heights, (e, n, u) ->
// (E, N, h), as a cubic polynomial fitted to exact conversions (GeographicLib) over a volume. Over a
// few kilometres the map's fourth-order terms are below a micrometre, so the cubic is exact for the
// renderer, and it makes a viewing ray a cubic curve in the grid. Construction throws
// Error(kNumericalFailure) when the fit is worse than 1e-5 m (a volume far too large).
class EnuToGridMap {
 public:
  EnuToGridMap(const LocalEnuFrame& frame, const UtmZone& zone, const Eigen::Vector3d& enu_min,
               const Eigen::Vector3d& enu_max);
  Eigen::Vector3d operator()(const Eigen::Vector3d& enu) const;
  // The exact conversion the cubic was fitted to.
  Eigen::Vector3d Exact(const Eigen::Vector3d& enu) const;
  // The largest |cubic - exact| over check points between the fit points, in metres.
  double max_error_m() const { return max_error_m_; }
  // Maps a direction at the volume centre (the linear part of the map).
  Eigen::Vector3d MapDirection(const Eigen::Vector3d& enu_direction) const;
  // The ENU point the cubic maps to `grid` (E, N, h): Newton steps with the linear part, to 1e-9 m.
  Eigen::Vector3d Inverse(const Eigen::Vector3d& grid) const;

 private:
  const LocalEnuFrame* frame_;
  UtmZone zone_;
  Eigen::Vector3d centre_, half_;
  std::array<std::array<double, 20>, 3> coefficients_{};
  double max_error_m_ = 0;
  Eigen::Matrix3d linear_inverse_ = Eigen::Matrix3d::Identity();
};

}  // namespace satstereo
