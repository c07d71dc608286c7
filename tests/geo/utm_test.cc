#include "satstereo/geo/utm.h"

#include <gtest/gtest.h>

#include <cmath>

#include "satstereo/core/error.h"
#include "satstereo/geo/crs.h"

namespace satstereo {
namespace {

struct ZoneCase {
  double lon;
  double lat;
  int epsg;
  const char* why;
};

// Expected codes from the UTM zone definition (zone = floor((lon + 180) / 6) + 1, N/S by latitude)
// and its exceptions; two are the CRSs s2p chose for the DSMs in ../shared/data/s2p_pleiades.
const ZoneCase kCases[] = {
    {5.9999, 45.0, 32631, "just west of the 6 E zone edge"},
    {6.0, 45.0, 32632, "on the 6 E zone edge: the eastern zone"},
    {-180.0, 10.0, 32601, "antimeridian, west side"},
    {179.9999, 10.0, 32660, "antimeridian, east side"},
    {3.5, 60.0, 32632, "Norway exception: 32V covers 3-12 E"},
    {2.9, 60.0, 32631, "west of the Norway exception"},
    {3.5, 55.9, 32631, "south of the Norway exception band"},
    {8.9, 78.0, 32631, "Svalbard: 31X covers 0-9 E"},
    {9.0, 78.0, 32633, "Svalbard: 33X covers 9-21 E"},
    {21.5, 80.0, 32635, "Svalbard: 35X covers 21-33 E"},
    {33.0, 83.0, 32637, "Svalbard: 37X covers 33-42 E"},
    {-58.6, -34.5, 32721, "Buenos Aires (WV3 NITF): southern hemisphere"},
    {55.71, -21.23, 32740, "Reunion: s2p's pair DSM is EPSG:32740"},
    {5.53, 43.27, 32631, "Aubagne: s2p's triplet DSM is EPSG:32631"},
    {10.0, -0.0001, 32732, "just south of the equator"},
    {10.0, 0.0, 32632, "on the equator: north"},
    {0.0, 85.0, 32661, "beyond 84 N: UPS North"},
    {0.0, -81.0, 32761, "beyond 80 S: UPS South"},
};

TEST(Utm, StandardZonesIncludingExceptions) {
  for (const ZoneCase& c : kCases) {
    const UtmZone zone = UtmZoneOf(c.lon, c.lat);
    EXPECT_EQ(zone.Epsg(), c.epsg) << c.why;
    EXPECT_EQ(UtmZoneFromEpsg(c.epsg), zone) << c.why;
  }
}

TEST(Utm, GeographicLibAndProjAgreeOnEveryZone) {
  for (const ZoneCase& c : kCases) {
    const UtmZone zone = UtmZoneOf(c.lon, c.lat);
    const MapPoint ours = GeodeticToUtm(c.lon, c.lat, zone);
    CrsTransform proj("EPSG:4326", "EPSG:" + std::to_string(zone.Epsg()));
    double x = c.lon, y = c.lat, z = 0.0;
    proj.Forward(&x, &y, &z);
    EXPECT_NEAR(ours.easting_m, x, 1e-3) << c.why;
    EXPECT_NEAR(ours.northing_m, y, 1e-3) << c.why;
    double lon = 0, lat = 0;
    UtmToGeodetic(ours, zone, &lon, &lat);
    EXPECT_NEAR(lon, c.lon == -180.0 ? -180.0 : c.lon, 1e-9) << c.why;
    EXPECT_NEAR(lat, c.lat, 1e-9) << c.why;
  }
}

TEST(Utm, ForcedZoneAcrossTheEquatorKeepsOneHemisphere) {
  // An AOI centred south of the equator keeps its southern zone for points just north of it.
  const UtmZone south{32, false};
  const MapPoint p = GeodeticToUtm(9.0, 0.001, south);
  EXPECT_GT(p.northing_m, 10000000.0);
  CrsTransform proj("EPSG:4326", "EPSG:32732");
  double x = 9.0, y = 0.001, z = 0.0;
  proj.Forward(&x, &y, &z);
  EXPECT_NEAR(p.northing_m, y, 1e-3);
  EXPECT_NEAR(p.easting_m, x, 1e-3);
}

TEST(Utm, InvalidInputsAreRejected) {
  EXPECT_THROW(UtmZoneOf(0.0, 95.0), Error);
  EXPECT_THROW(UtmZoneOf(std::nan(""), 0.0), Error);
  EXPECT_THROW(UtmZoneFromEpsg(4326), Error);
  EXPECT_THROW(GeodeticToUtm(100.0, 45.0, UtmZone{31, true}), Error);  // 97 degrees from the zone
}

}  // namespace
}  // namespace satstereo
