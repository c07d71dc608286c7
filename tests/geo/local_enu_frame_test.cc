#include "satstereo/geo/local_enu_frame.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "satstereo/core/error.h"

namespace satstereo {
namespace {

TEST(LocalEnuFrame, RoundTripIsBelowAMicrometre) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> offset_deg(-0.5, 0.5);  // +-55 km: a large satellite scene
  std::uniform_real_distribution<double> height(-500.0, 9000.0);
  const GeodeticPoint origins[] = {{-58.60, -34.50, 30.0}, {5.19, 44.21, 520.0}, {55.71, -21.23, 2300.0},
                                   {-135.0, 30.0, 0.0},    {179.9, 0.1, 10.0},   {12.5, 78.9, 100.0}};
  for (const GeodeticPoint& origin : origins) {
    const LocalEnuFrame frame(origin);
    double worst_m = 0.0;
    for (int i = 0; i < 2000; ++i) {
      const GeodeticPoint p{origin.lon_deg + offset_deg(rng), origin.lat_deg + offset_deg(rng) * 0.5, height(rng)};
      const EnuPoint enu = frame.FromGeodetic(p);
      const GeodeticPoint back = frame.ToGeodetic(enu);
      const EnuPoint again = frame.FromGeodetic(back);
      worst_m = std::max({worst_m, std::abs(again.east_m - enu.east_m), std::abs(again.north_m - enu.north_m),
                          std::abs(again.up_m - enu.up_m)});
      // The same in geodetic terms: 1e-6 m is about 1e-11 degrees.
      EXPECT_NEAR(std::remainder(back.lon_deg - p.lon_deg, 360.0), 0.0, 1e-11);  // across the antimeridian
      EXPECT_NEAR(back.lat_deg, p.lat_deg, 1e-11);
      EXPECT_NEAR(back.h_m, p.h_m, 1e-6);
    }
    EXPECT_LT(worst_m, 1e-6) << "origin lon " << origin.lon_deg << " lat " << origin.lat_deg;
  }
}

TEST(LocalEnuFrame, AxesPointEastNorthUp) {
  const GeodeticPoint origin{5.19, 44.21, 500.0};
  const LocalEnuFrame frame(origin);
  const EnuPoint o = frame.FromGeodetic(origin);
  EXPECT_NEAR(o.east_m, 0.0, 1e-9);
  EXPECT_NEAR(o.north_m, 0.0, 1e-9);
  EXPECT_NEAR(o.up_m, 0.0, 1e-9);
  const EnuPoint up = frame.FromGeodetic({origin.lon_deg, origin.lat_deg, origin.h_m + 100.0});
  EXPECT_NEAR(up.up_m, 100.0, 1e-9);
  EXPECT_NEAR(std::hypot(up.east_m, up.north_m), 0.0, 1e-9);
  // 1e-4 degree of latitude is about 11.1 m on the WGS84 meridian at 44 N (M = 6367.5 km there).
  const EnuPoint north = frame.FromGeodetic({origin.lon_deg, origin.lat_deg + 1e-4, origin.h_m});
  EXPECT_NEAR(north.north_m, 11.11, 0.01);
  EXPECT_NEAR(north.east_m, 0.0, 1e-6);
  const EnuPoint east = frame.FromGeodetic({origin.lon_deg + 1e-4, origin.lat_deg, origin.h_m});
  EXPECT_GT(east.east_m, 7.9);  // 11.13 m * cos(44.21 deg) = 7.98 m
  EXPECT_LT(east.east_m, 8.1);
}

TEST(LocalEnuFrame, InvalidOriginIsRejected) {
  EXPECT_THROW(LocalEnuFrame({0.0, 91.0, 0.0}), Error);
  EXPECT_THROW(LocalEnuFrame({std::nan(""), 0.0, 0.0}), Error);
}

}  // namespace
}  // namespace satstereo
