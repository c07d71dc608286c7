#pragma once

// Longitudes and latitudes of a projected CRS's points inside a box of it, from cubic polynomials in
// (easting, northing) fitted over the box: 2 x 10 multiply-adds a point instead of the CRS's inverse
// (GeographicLib's transverse Mercator series, or a PROJ call). Over a box a few kilometres wide the
// cubics are within micrometres of the exact inverse; max_error_m() is what a check grid offset from
// the fit's nodes measured, and a caller uses them only when that is below its bound.

#include <array>

#include "satstereo/geo/map_coordinates.h"
#include "satstereo/geo/projected_crs.h"

namespace satstereo {

class LocalInverseProjection {
 public:
  // Throws Error(kInvalidInput) for an empty or non-finite box.
  LocalInverseProjection(const ProjectedCrs& crs, const MapBounds& box);

  bool Contains(const MapPoint& p) const;
  void Inverse(const MapPoint& p, double* lon_deg, double* lat_deg) const;
  // The largest difference from the exact inverse on the check grid, as metres on the ground.
  double max_error_m() const { return max_error_m_; }

 private:
  static constexpr int kTerms = 10;  // the monomials of degree <= 3 in two variables
  std::array<double, 2> centre_{}, half_{};
  std::array<std::array<double, kTerms>, 2> coefficients_{};  // longitude, latitude
  double max_error_m_ = 0;
};

}  // namespace satstereo
