#pragma once

#include <string>

#include "satstereo/geo/map_coordinates.h"

namespace satstereo {

// A UTM zone (1..60, north or south hemisphere) or a UPS polar zone (zone 0).
struct UtmZone {
  int zone = 0;
  bool north = true;

  // EPSG code of the WGS84 projected CRS: 326zz (north), 327zz (south), 32661 / 32761 (UPS N / S).
  int Epsg() const;
  // "31N", "21S", "UPS-N".
  std::string Name() const;
  bool operator==(const UtmZone&) const = default;
};

// The standard zone of a point (GeographicLib UTMUPS::StandardZone): 6-degree zones with the
// Norway (32V) and Svalbard (31X, 33X, 35X, 37X) exceptions, UPS beyond 84 N / 80 S.
// Throws Error(kInvalidInput) for non-finite or out-of-range coordinates.
UtmZone UtmZoneOf(double lon_deg, double lat_deg);

// The zone of an EPSG code (326zz, 327zz, 32661, 32761); throws Error(kInvalidInput) for others.
UtmZone UtmZoneFromEpsg(int epsg);

// Projects into the given zone (which need not be the point's standard zone: a whole AOI uses the
// zone of its centre). Throws Error(kInvalidInput) when the point is too far from the zone.
MapPoint GeodeticToUtm(double lon_deg, double lat_deg, const UtmZone& zone);

// Inverse of GeodeticToUtm; returns (lon, lat) in degrees.
void UtmToGeodetic(const MapPoint& p, const UtmZone& zone, double* lon_deg, double* lat_deg);

}  // namespace satstereo
