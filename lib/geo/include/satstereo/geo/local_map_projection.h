#pragma once

// Map coordinates (a projected CRS's), geodetic coordinates and ellipsoidal heights of the points of a local ENU frame
// from cubic polynomials in (east, north, up), fitted over a box of the frame: per point 3 x 20 multiply-adds instead
// of the exact chain (ENU -> geocentric -> geodetic -> the CRS's projection, a PROJ call for a CRS other than UTM).
// Over a box a few kilometres wide the polynomials are within micrometres of the exact chain; max_error_m() is what a
// check grid offset from the fit's measured, and a caller uses the map only when that is below its bound.

#include <array>

#include "satstereo/geo/geodetic.h"
#include "satstereo/geo/local_enu_frame.h"
#include "satstereo/geo/projected_crs.h"

namespace satstereo {

class LocalMapProjection {
 public:
  // The box: its lowest and highest corners in the frame (metres). Throws Error(kInvalidInput) for an
  // empty or non-finite box.
  LocalMapProjection(const LocalEnuFrame& frame, const ProjectedCrs& crs, const EnuPoint& low, const EnuPoint& high);

  bool Contains(const EnuPoint& p) const;
  // Easting, northing (metres, in `crs`) and ellipsoidal height of a point of the box.
  void Map(const EnuPoint& p, double* easting_m, double* northing_m, double* h_m) const;
  // Its longitude, latitude and ellipsoidal height (LocalEnuFrame::ToGeodetic's, from cubics too).
  GeodeticPoint Geodetic(const EnuPoint& p) const;
  // The largest difference (metres, horizontal or vertical) from the exact chain on the check grid:
  // of Map(), and of Geodetic() (its angles as metres on the ground).
  double max_error_m() const { return max_error_m_; }
  double max_geodetic_error_m() const { return max_geodetic_error_m_; }

 private:
  static constexpr int kTerms = 20;  // the monomials of degree <= 3 in three variables
  static constexpr int kOutputs = 5;
  // Outputs [first, first + count) of the cubics at p (easting, northing, height, lon, lat).
  void Evaluate(const EnuPoint& p, int first, int count, double* out) const;
  std::array<double, 3> centre_{}, half_{};
  std::array<std::array<double, kTerms>, kOutputs> coefficients_{};  // easting, northing, height, lon, lat
  double max_error_m_ = 0, max_geodetic_error_m_ = 0;
};

}  // namespace satstereo
