#pragma once

// The CRS of a run's grid, clouds and rasters: a WGS 84 UTM / UPS zone, or any projected CRS of
// PROJ's EPSG database whose axes are easting and northing in metres (Lambert-93, a state plane in
// metres, a national grid). Geodetic coordinates are WGS 84, the RPCs'. UTM goes through
// GeographicLib (exact to nanometres); other CRSs through the operation PROJ picks from WGS 84 to
// them, as GDAL's warper would (between WGS 84 and the CRS's own datum, NAD83 or RGF93, that is a
// horizontal shift of at most a metre or two, or none). Heights are not converted: they stay WGS 84
// ellipsoidal, and mvs/vertical_datum.h turns them into a vertical CRS's.

#include <optional>
#include <string>

#include "satstereo/geo/map_coordinates.h"
#include "satstereo/geo/utm.h"

namespace satstereo {

// Where a CRS is meant to be used, in degrees (west > east: across the antimeridian).
struct AreaOfUse {
  std::string name;
  double west_deg = -180, south_deg = -90, east_deg = 180, north_deg = 90;
  bool Contains(double lon_deg, double lat_deg) const;
};

class ProjectedCrs {
 public:
  // UPS North, as UtmZone{} is.
  ProjectedCrs() : ProjectedCrs(UtmZone{}) {}
  // Implicit: a UTM zone is a projected CRS.
  ProjectedCrs(const UtmZone& zone);  // NOLINT(google-explicit-constructor)
  // WGS 84 UTM / UPS codes give the zone; any other code must be a projected CRS of PROJ's database
  // with east and north axes (either order) in metres. Throws Error(kInvalidInput) naming the code
  // and what it is instead. The database is read once per code.
  static ProjectedCrs FromEpsg(int epsg);

  int Epsg() const { return epsg_; }
  // "31N", "UPS-N", "EPSG:2154 (RGF93 v1 / Lambert-93)".
  const std::string& Name() const { return name_; }
  // The zone when the CRS is a WGS 84 UTM / UPS one.
  const std::optional<UtmZone>& utm() const { return utm_; }
  // PROJ's area of use; none for UTM zones (GeodeticToUtm refuses points too far from theirs).
  const std::optional<AreaOfUse>& area_of_use() const { return area_; }

  // Both are thread-safe. They throw Error(kInvalidInput) for a point that cannot be converted.
  MapPoint Forward(double lon_deg, double lat_deg) const;
  void Inverse(const MapPoint& p, double* lon_deg, double* lat_deg) const;

  bool operator==(const ProjectedCrs& o) const { return epsg_ == o.epsg_; }

 private:
  int epsg_ = 0;
  std::optional<UtmZone> utm_;
  std::string name_;
  std::optional<AreaOfUse> area_;
};

}  // namespace satstereo
