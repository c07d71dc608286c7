#include "satstereo/geo/crs.h"

#include <gtest/gtest.h>

#include "satstereo/core/error.h"
#include "test_support.h"

namespace satstereo {
namespace {

TEST(Crs, WktFromEpsgNamesTheCrs) {
  const std::string wkt = CrsWktFromEpsg(32631);
  EXPECT_NE(wkt.find("WGS 84 / UTM zone 31N"), std::string::npos) << wkt.substr(0, 200);
  EXPECT_NE(wkt.find("ID[\"EPSG\",32631]"), std::string::npos);
  EXPECT_NE(CrsWktFromEpsg(4326).find("WGS 84"), std::string::npos);
}

TEST(Crs, Wkt1IsOneLineWithTheEpsgAuthority) {
  const std::string wkt = CrsWktFromEpsg(32631, WktVersion::kWkt1);
  EXPECT_EQ(wkt.rfind("PROJCS[\"WGS 84 / UTM zone 31N\"", 0), 0u) << wkt.substr(0, 200);
  EXPECT_NE(wkt.find("AUTHORITY[\"EPSG\",\"32631\"]"), std::string::npos) << wkt;
  EXPECT_EQ(wkt.find('\n'), std::string::npos);
}

TEST(Crs, UnknownEpsgIsInvalidInput) {
  EXPECT_TRUE(test::ThrowsError([&] { CrsWktFromEpsg(999999); }, ErrorCategory::kInvalidInput, {"999999"}));
}

TEST(Crs, TransformRoundTripUsesLonLatOrder) {
  CrsTransform t("EPSG:4326", "EPSG:32631");
  double x = 3.0, y = 45.0, z = 100.0;  // central meridian of zone 31
  t.Forward(&x, &y, &z);
  EXPECT_NEAR(x, 500000.0, 1e-6);              // false easting on the central meridian
  EXPECT_NEAR(y, 0.9996 * 4984944.378, 1e-3);  // k0 * WGS84 meridian arc from the equator to 45 N
  t.Inverse(&x, &y, &z);
  EXPECT_NEAR(x, 3.0, 1e-12);
  EXPECT_NEAR(y, 45.0, 1e-12);
}

TEST(Crs, BadCrsIsInvalidInput) { EXPECT_THROW(CrsTransform("EPSG:4326", "not a crs"), Error); }

}  // namespace
}  // namespace satstereo
