// Orthometric heights: the undulation sampled on a lattice over the grid against PROJ's own
// interpolation of the geoid grid at every point.

#include "satstereo/mvs/vertical_datum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "satstereo/core/error.h"
#include "satstereo/geo/crs.h"
#include "satstereo/geo/geoid.h"
#include "satstereo/geo/utm.h"
#include "test_support.h"

namespace satstereo {
namespace {

TEST(VerticalDatum, NamesItsCrsAndHeights) {
  const UtmZone zone = UtmZoneFromEpsg(32631);
  EXPECT_EQ(VerticalDatum{}.Crs(zone), "EPSG:32631");
  EXPECT_EQ(VerticalDatum{"egm96"}.Crs(zone), "EPSG:32631+5773");
  EXPECT_EQ(VerticalDatum{"/grids/my_geoid.tif"}.Crs(zone), "EPSG:32631");
  // Any projected CRS: a compound CRS PROJ knows, with both parts.
  const std::string lambert = VerticalDatum{"egm96"}.Crs(ProjectedCrs::FromEpsg(2154));
  EXPECT_EQ(lambert, "EPSG:2154+5773");
  const std::string wkt = CrsWkt(lambert, WktVersion::kWkt1);
  EXPECT_NE(wkt.find("COMPD_CS"), std::string::npos) << wkt;
  EXPECT_NE(wkt.find("Lambert-93"), std::string::npos) << wkt;
  EXPECT_NE(wkt.find("EGM96 height"), std::string::npos) << wkt;
  EXPECT_EQ(VerticalDatum{}.HeightDescription(), "height above the WGS 84 ellipsoid");
  EXPECT_EQ(VerticalDatum{"/grids/my_geoid.tif"}.HeightDescription(), "height above the geoid of my_geoid.tif");
  EXPECT_EQ(VerticalDatum{}.GridPath(), "");
  EXPECT_NE(VerticalDatum{"egm96"}.GridPath().find("egm96_15.gtx"), std::string::npos);
}

// A 4 x 3 km grid at 0.5 m where EGM96 is steep (the Himalaya's northern edge, N changes by metres):
// the lattice's bilinear value is within 1 mm of PROJ's at random points, the grid's corners included.
TEST(GeoidOnGrid, IsWithinAMillimetreOfTheGeoidGrid) {
  const VerticalDatum egm96{"egm96"};
  const UtmZone zone = UtmZoneFromEpsg(32645);
  const MapPoint origin = GeodeticToUtm(86.9, 28.0, zone);
  const FusionGrid grid = MakeFusionGrid(
      zone, {origin.easting_m, origin.northing_m, origin.easting_m + 4000, origin.northing_m + 3000}, 0.5);
  const GeoidOnGrid lattice(egm96, grid);
  const GeoidGrid exact(egm96.GridPath());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> e(grid.min_e, grid.min_e + grid.width * 0.5);
  std::uniform_real_distribution<double> n(grid.max_n - grid.height * 0.5, grid.max_n);
  double worst = 0, lowest = 1e9, highest = -1e9;
  for (int i = 0; i < 2000; ++i) {
    const double ee = i == 0 ? grid.min_e : e(rng), nn = i == 0 ? grid.max_n : n(rng);
    double lon = 0, lat = 0;
    UtmToGeodetic({ee, nn}, zone, &lon, &lat);
    const double truth = exact.UndulationM(lon, lat);
    worst = std::max(worst, std::abs(lattice.UndulationM(ee, nn) - truth));
    lowest = std::min(lowest, truth);
    highest = std::max(highest, truth);
  }
  std::printf("EGM96 over the grid: N %.3f .. %.3f m, lattice error at most %.2e m\n", lowest, highest, worst);
  EXPECT_GT(highest - lowest, 0.1);  // a grid where the geoid does change
  EXPECT_LT(worst, 1e-3);
}

TEST(GeoidOnGrid, ConvertsTheDsmsFiniteCells) {
  const UtmZone zone = UtmZoneFromEpsg(32631);
  const FusionGrid grid = MakeFusionGrid(zone, {500000, 4000000, 500010, 4000010}, 1.0);
  const GeoidOnGrid lattice(VerticalDatum{"egm96"}, grid);
  FusedRasters w;
  w.col0 = 2;
  w.row0 = 3;
  w.dsm = Image<float>(4, 4, 100.0f);
  w.dsm(1, 1) = std::nanf("");
  lattice.ToOrthometric(&w);
  EXPECT_TRUE(std::isnan(w.dsm(1, 1)));
  const double n = lattice.UndulationM(grid.min_e + 2.5, grid.max_n - 3.5);
  EXPECT_NEAR(w.dsm(0, 0), 100.0 - n, 1e-4);
  EXPECT_GT(std::abs(n), 1.0);  // EGM96 at 36 N 3 E is about 49 m
}

TEST(GeoidOnGrid, AMissingGridIsAnIoError) {
  const FusionGrid grid = MakeFusionGrid(UtmZoneFromEpsg(32631), {500000, 4000000, 500010, 4000010}, 1.0);
  EXPECT_TRUE(test::ThrowsError([&] { GeoidOnGrid(VerticalDatum{"/missing/geoid.gtx"}, grid); }, ErrorCategory::kIo,
                                {"/missing/geoid.gtx"}));
}

}  // namespace
}  // namespace satstereo
