// The local map projection against the exact chain (LocalEnuFrame::ToGeodetic, then the CRS's
// Forward; the geodetic coordinates against ToGeodetic alone) at random points of boxes of a job's size and larger, in
// UTM at the equator, near a zone's edge and far north, and in conic and azimuthal CRSs through PROJ: far inside the 1
// mm the triangulation relies on.

#include "satstereo/geo/local_map_projection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "test_support.h"

namespace satstereo {
namespace {

struct Case {
  GeodeticPoint origin;
  double half_width_m, half_height_m;
  double bound_m;  // measured: 10 nm over the job-sized boxes, 0.4 um over 10 km, 4.5 um over 20 km
  int epsg = 0;    // 0: the origin's UTM zone
};

TEST(LocalMapProjection, WithinMicrometresOfTheExactChain) {
  const Case cases[] = {{{2.35, 48.85, 100}, 2000, 300, 1e-6},         // a Pléiades tile
                        {{-135.0, 30.0, 500}, 1500, 800, 1e-6},        // a ZY-3 block
                        {{5.9, 0.1, 0}, 5000, 1000, 1e-6},             // equator, near zone 31's edge
                        {{23.7, 69.9, 50}, 5000, 500, 1e-6},           // far north
                        {{-56.2, -34.9, 20}, 10000, 1000, 1e-5},       // southern hemisphere, a 20 km box
                        {{2.35, 48.85, 100}, 2000, 300, 1e-6, 2154},   // Lambert-93 (conic)
                        {{-81.66, 30.33, 10}, 5000, 500, 1e-6, 3086},  // Florida Albers (equal-area)
                        {{13.4, 52.5, 40}, 5000, 500, 1e-6, 3035}};    // LAEA Europe (azimuthal)
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Case& c : cases) {
    const LocalEnuFrame frame(c.origin);
    const ProjectedCrs crs =
        c.epsg ? ProjectedCrs::FromEpsg(c.epsg) : ProjectedCrs(UtmZoneOf(c.origin.lon_deg, c.origin.lat_deg));
    const LocalMapProjection map(frame, crs, {-c.half_width_m, -c.half_width_m, -c.half_height_m},
                                 {c.half_width_m, c.half_width_m, c.half_height_m});
    double worst = 0, worst_geodetic = 0;
    for (int n = 0; n < 2000; ++n) {
      const EnuPoint p{c.half_width_m * u(rng), c.half_width_m * u(rng), c.half_height_m * u(rng)};
      ASSERT_TRUE(map.Contains(p));
      const GeodeticPoint g = frame.ToGeodetic(p);
      const MapPoint exact = crs.Forward(g.lon_deg, g.lat_deg);
      double e = 0, nn = 0, h = 0;
      map.Map(p, &e, &nn, &h);
      worst = std::max({worst, std::abs(e - exact.easting_m), std::abs(nn - exact.northing_m), std::abs(h - g.h_m)});
      // The geodetic cubics, their angles as metres on the ground (111.32 km a degree).
      const GeodeticPoint f = map.Geodetic(p);
      worst_geodetic = std::max({worst_geodetic, std::abs(f.h_m - g.h_m),
                                 111.32e3 * std::cos(g.lat_deg * M_PI / 180) * std::abs(f.lon_deg - g.lon_deg),
                                 111.32e3 * std::abs(f.lat_deg - g.lat_deg)});
    }
    EXPECT_LT(worst, c.bound_m) << c.origin.lat_deg << " " << c.half_width_m;
    EXPECT_LT(map.max_error_m(), c.bound_m);
    // The geodetic cubics start the triangulation's refinement on the RPCs, which takes them the rest
    // of the way: measured 0.02 - 21 um over these boxes (the most far north, where longitude curves most).
    EXPECT_LT(worst_geodetic, 5e-5) << c.origin.lat_deg << " " << c.half_width_m;
    EXPECT_LT(map.max_geodetic_error_m(), 5e-5);
    EXPECT_GT(map.max_geodetic_error_m(), 0.0);
    std::printf("%s, box %.0f x %.0f m at lat %.1f: worst %.2g m, check grid %.2g m; geodetic %.2g / %.2g m\n",
                crs.Name().c_str(), 2 * c.half_width_m, 2 * c.half_height_m, c.origin.lat_deg, worst, map.max_error_m(),
                worst_geodetic, map.max_geodetic_error_m());
    EXPECT_GE(map.max_error_m(), 0.0);
    EXPECT_FALSE(map.Contains({c.half_width_m * 1.01, 0, 0}));
  }
}

TEST(LocalMapProjection, AnEmptyBoxIsRefused) {
  const LocalEnuFrame frame({2.35, 48.85, 100});
  EXPECT_TRUE(test::ThrowsError(
      [&] {
        LocalMapProjection(frame, UtmZoneOf(2.35, 48.85), {0, 0, 0}, {10, 0, 10});
      },
      ErrorCategory::kInvalidInput, {"box"}));
}

}  // namespace
}  // namespace satstereo
