#include "satstereo/geo/utm.h"

#include <GeographicLib/UTMUPS.hpp>
#include <cmath>

#include "satstereo/core/error.h"

namespace satstereo {

namespace {
void CheckLonLat(double lon_deg, double lat_deg) {
  if (!std::isfinite(lon_deg) || !std::isfinite(lat_deg) || std::abs(lat_deg) > 90.0 || std::abs(lon_deg) > 540.0) {
    throw Error(ErrorCategory::kInvalidInput, "(lon " + std::to_string(lon_deg) + ", lat " + std::to_string(lat_deg) +
                                                  ") is not a valid geographic position");
  }
}
}  // namespace

int UtmZone::Epsg() const {
  if (zone == 0) return north ? 32661 : 32761;
  return (north ? 32600 : 32700) + zone;
}

std::string UtmZone::Name() const {
  if (zone == 0) return north ? "UPS-N" : "UPS-S";
  return std::to_string(zone) + (north ? "N" : "S");
}

UtmZone UtmZoneOf(double lon_deg, double lat_deg) {
  CheckLonLat(lon_deg, lat_deg);
  return UtmZone{GeographicLib::UTMUPS::StandardZone(lat_deg, lon_deg), lat_deg >= 0.0};
}

UtmZone UtmZoneFromEpsg(int epsg) {
  if (epsg == 32661) return UtmZone{0, true};
  if (epsg == 32761) return UtmZone{0, false};
  if (epsg > 32600 && epsg <= 32660) return UtmZone{epsg - 32600, true};
  if (epsg > 32700 && epsg <= 32760) return UtmZone{epsg - 32700, false};
  throw Error(ErrorCategory::kInvalidInput,
              "EPSG:" + std::to_string(epsg) + " is not a WGS84 UTM/UPS zone (326zz, 327zz, 32661, 32761)");
}

MapPoint GeodeticToUtm(double lon_deg, double lat_deg, const UtmZone& zone) {
  CheckLonLat(lon_deg, lat_deg);
  MapPoint out;
  int zone_out = 0;
  bool north_out = true;
  try {
    GeographicLib::UTMUPS::Forward(lat_deg, lon_deg, zone_out, north_out, out.easting_m, out.northing_m, zone.zone);
  } catch (const GeographicLib::GeographicErr& e) {
    throw Error(ErrorCategory::kInvalidInput, "(lon " + std::to_string(lon_deg) + ", lat " + std::to_string(lat_deg) +
                                                  ") cannot be projected to UTM zone " + zone.Name() + ": " + e.what());
  }
  // Forward picks the hemisphere from the latitude; express the northing in the requested one, as a
  // southern-hemisphere AOI that crosses the equator does (false northing 10 000 km).
  if (north_out != zone.north && zone.zone != 0) {
    out.northing_m += zone.north ? -GeographicLib::UTMUPS::UTMShift() : GeographicLib::UTMUPS::UTMShift();
  }
  return out;
}

void UtmToGeodetic(const MapPoint& p, const UtmZone& zone, double* lon_deg, double* lat_deg) {
  try {
    GeographicLib::UTMUPS::Reverse(zone.zone, zone.north, p.easting_m, p.northing_m, *lat_deg, *lon_deg);
  } catch (const GeographicLib::GeographicErr& e) {
    throw Error(ErrorCategory::kInvalidInput, "UTM (" + std::to_string(p.easting_m) + ", " +
                                                  std::to_string(p.northing_m) + ") in zone " + zone.Name() +
                                                  " is out of range: " + e.what());
  }
}

}  // namespace satstereo
