// The projected CRSs a grid can be in: UTM through GeographicLib as before, others through PROJ,
// checked at their projection's origin (analytic: the false easting and northing), by round trips,
// across threads, and the codes a north-up metre grid cannot be laid in refused by name.

#include "satstereo/geo/projected_crs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_support.h"

namespace satstereo {
namespace {

TEST(ProjectedCrs, UtmCodesAreTheUtmZones) {
  const ProjectedCrs crs = ProjectedCrs::FromEpsg(32631);
  ASSERT_TRUE(crs.utm());
  EXPECT_EQ(crs.utm()->zone, 31);
  EXPECT_EQ(crs.Name(), "31N");
  EXPECT_FALSE(crs.area_of_use());
  const MapPoint a = crs.Forward(2.35, 48.85), b = GeodeticToUtm(2.35, 48.85, UtmZone{31, true});
  EXPECT_EQ(a.easting_m, b.easting_m);
  EXPECT_EQ(a.northing_m, b.northing_m);
  EXPECT_EQ(ProjectedCrs(UtmZone{31, true}), crs);
  EXPECT_EQ(ProjectedCrs::FromEpsg(32761).utm()->zone, 0);  // UPS South
}

struct OriginCase {
  int epsg;
  double lon0, lat0, false_e, false_n;  // the projection's origin and where it maps
  double lon, lat;                      // a point of its area of use
  const char* name_part;
};

TEST(ProjectedCrs, OtherCodesMapTheirOriginToTheFalseOriginAndRoundTrip) {
  const OriginCase cases[] = {
      {2154, 3.0, 46.5, 700000, 6600000, 2.35, 48.85, "Lambert-93"},        // LCC, RGF93
      {3086, -84.0, 24.0, 400000, 0, -81.66, 30.33, "Florida GDL Albers"},  // Albers, NAD83
      {3035, 10.0, 52.0, 4321000, 3210000, 13.4, 52.5, "LAEA Europe"}};     // Lambert azimuthal, ETRS89
  for (const OriginCase& c : cases) {
    const ProjectedCrs crs = ProjectedCrs::FromEpsg(c.epsg);
    EXPECT_FALSE(crs.utm());
    EXPECT_EQ(crs.Epsg(), c.epsg);
    EXPECT_NE(crs.Name().find(c.name_part), std::string::npos) << crs.Name();
    // WGS 84 to these datums is a null transformation in PROJ's database: the origin is exact.
    const MapPoint o = crs.Forward(c.lon0, c.lat0);
    EXPECT_NEAR(o.easting_m, c.false_e, 1e-6) << c.epsg;
    EXPECT_NEAR(o.northing_m, c.false_n, 1e-6) << c.epsg;
    ASSERT_TRUE(crs.area_of_use());
    EXPECT_TRUE(crs.area_of_use()->Contains(c.lon, c.lat)) << crs.area_of_use()->name;
    EXPECT_FALSE(crs.area_of_use()->Contains(c.lon + 120, c.lat)) << crs.area_of_use()->name;
    for (int k = 0; k < 50; ++k) {
      const double lon = c.lon + 0.01 * (k % 7), lat = c.lat + 0.01 * (k / 7);
      const MapPoint p = crs.Forward(lon, lat);
      double lon2 = 0, lat2 = 0;
      crs.Inverse(p, &lon2, &lat2);
      // 1e-8 degrees is a millimetre: PROJ's LAEA inverse is a series, 0.3 mm off here.
      EXPECT_NEAR(lon2, lon, 1e-8) << c.epsg;
      EXPECT_NEAR(lat2, lat, 1e-8) << c.epsg;
    }
    // A metre east on the ground is about a metre of easting (the scale is near 1 in the area of use).
    const MapPoint p = crs.Forward(c.lon, c.lat);
    const MapPoint q = crs.Forward(c.lon + 1.0 / (111320.0 * std::cos(c.lat * M_PI / 180)), c.lat);
    EXPECT_NEAR(std::hypot(q.easting_m - p.easting_m, q.northing_m - p.northing_m), 1.0, 0.01) << c.epsg;
  }
}

TEST(ProjectedCrs, IsTheSameFromEveryThread) {
  const ProjectedCrs crs = ProjectedCrs::FromEpsg(2154);
  constexpr int kPoints = 4000;
  std::vector<double> serial(2 * kPoints), parallel(2 * kPoints);
  // Point i of a 100 x 40 lattice, into its two slots of `out`.
  const auto forward = [&](int i, std::vector<double>* out) {
    const MapPoint p = crs.Forward(-1.0 + 0.001 * (i % 100), 45.0 + 0.001 * (i / 100));
    (*out)[2 * i] = p.easting_m;
    (*out)[2 * i + 1] = p.northing_m;
  };
  for (int i = 0; i < kPoints; ++i) forward(i, &serial);
#pragma omp parallel for num_threads(4)
  for (int i = 0; i < kPoints; ++i) forward(i, &parallel);
  EXPECT_EQ(serial, parallel);
}

TEST(ProjectedCrs, CodesAGridCannotBeInAreRefusedByName) {
  const struct {
    int epsg;
    std::vector<std::string> words;
  } cases[] = {{4326, {"EPSG:4326", "WGS 84", "not a projected CRS"}},
               {2236, {"EPSG:2236", "foot", "not metres"}},
               {3413, {"EPSG:3413", "east and north axes"}},
               {999999, {"EPSG:999999", "not a CRS in PROJ's database"}}};
  for (const auto& c : cases) {
    EXPECT_TRUE(test::ThrowsError([&] { ProjectedCrs::FromEpsg(c.epsg); }, ErrorCategory::kInvalidInput, c.words))
        << c.epsg;
  }
  const ProjectedCrs lambert = ProjectedCrs::FromEpsg(2154);
  EXPECT_TRUE(test::ThrowsError([&] { lambert.Forward(NAN, 45); }, ErrorCategory::kInvalidInput, {"lon"}));
  double lon = 0, lat = 0;
  EXPECT_TRUE(test::ThrowsError(
      [&] {
        lambert.Inverse({NAN, 0}, &lon, &lat);
      },
      ErrorCategory::kInvalidInput, {"Lambert-93", "out of range"}));
}

TEST(AreaOfUse, CrossesTheAntimeridian) {
  const AreaOfUse pacific{"", 170, -50, -170, -30};
  EXPECT_TRUE(pacific.Contains(175, -40));
  EXPECT_TRUE(pacific.Contains(-175, -40));
  EXPECT_TRUE(pacific.Contains(185, -40));
  EXPECT_FALSE(pacific.Contains(0, -40));
  EXPECT_FALSE(pacific.Contains(175, -20));
}

}  // namespace
}  // namespace satstereo
