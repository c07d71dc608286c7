// The local inverse projection against the CRS's own inverse at random points of boxes of a job's
// size and larger: UTM at the equator, near a zone's edge and far north, and PROJ's conic and
// azimuthal CRSs.

#include "satstereo/geo/local_inverse_projection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "satstereo/core/error.h"
#include "satstereo/geo/utm.h"

namespace satstereo {
namespace {

struct Case {
  double lon, lat;      // the box's centre
  double half_width_m;  // of the square box
  int epsg = 0;         // 0: the centre's UTM zone
};

TEST(LocalInverseProjection, WithinMicrometresOfTheExactInverse) {
  const Case cases[] = {{2.35, 48.85, 500},          {-135.0, 30.0, 1500},    {5.9, 0.1, 2500},
                        {23.7, 69.9, 2500},          {-56.2, -34.9, 5000},    {2.35, 48.85, 1500, 2154},
                        {-81.66, 30.33, 2500, 3086}, {13.4, 52.5, 2500, 3035}};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Case& c : cases) {
    const ProjectedCrs crs = c.epsg ? ProjectedCrs::FromEpsg(c.epsg) : ProjectedCrs(UtmZoneOf(c.lon, c.lat));
    const MapPoint centre = crs.Forward(c.lon, c.lat);
    const MapBounds box{centre.easting_m - c.half_width_m, centre.northing_m - c.half_width_m,
                        centre.easting_m + c.half_width_m, centre.northing_m + c.half_width_m};
    const LocalInverseProjection fit(crs, box);
    double worst = 0;
    for (int n = 0; n < 2000; ++n) {
      const MapPoint p{centre.easting_m + c.half_width_m * u(rng), centre.northing_m + c.half_width_m * u(rng)};
      ASSERT_TRUE(fit.Contains(p));
      double lon = 0, lat = 0, fit_lon = 0, fit_lat = 0;
      crs.Inverse(p, &lon, &lat);
      fit.Inverse(p, &fit_lon, &fit_lat);
      worst = std::max(
          {worst, 111.32e3 * std::cos(lat * M_PI / 180) * std::abs(fit_lon - lon), 111.32e3 * std::abs(fit_lat - lat)});
    }
    std::printf("%s, box %.0f m at lat %.1f: worst %.2g m, check grid %.2g m\n", crs.Name().c_str(), 2 * c.half_width_m,
                c.lat, worst, fit.max_error_m());
    // Label checks use it below 0.1 mm; measured 3e-9 - 1.4e-6 m over these boxes.
    EXPECT_LT(worst, 1e-5) << crs.Name();
    EXPECT_LT(fit.max_error_m(), 1e-5) << crs.Name();
    EXPECT_GT(fit.max_error_m(), 0.0);
    EXPECT_FALSE(fit.Contains({box.max_e + 1, centre.northing_m}));
  }
}

TEST(LocalInverseProjection, AnEmptyOrNonFiniteBoxIsRefused) {
  const ProjectedCrs crs(UtmZoneOf(2.35, 48.85));
  EXPECT_THROW(LocalInverseProjection(crs, MapBounds{10, 10, 0, 20}), Error);
  EXPECT_THROW(LocalInverseProjection(crs, MapBounds{0, NAN, 10, 20}), Error);
}

}  // namespace
}  // namespace satstereo
