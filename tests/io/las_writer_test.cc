// LAS 1.4 as satstereo writes it, read back twice: by the bytes as the specification lays them out,
// and by an independent reader (loaders.gl's LAS loader on laz-rs, run with node; tests/io/las_reader).

#include "satstereo/io/las_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "satstereo/core/calendar.h"
#include "satstereo/core/error.h"
#include "satstereo/geo/crs.h"
#include "test_support.h"

namespace satstereo {
namespace {

namespace fs = std::filesystem;

template <typename T>
T At(const std::string& bytes, std::size_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

// Three points of a UTM city: classes 6, 1, 2, one pair id above 255, heights on both sides of 0.
std::vector<LasPoint> Points() {
  return {{500000.125, 4000000.25, 101.5, 1234, 6, 6, 3},
          {500001.5, 4000002.75, -3.25, 17, 1, 65, 300},
          {500003.0, 4000001.0, 2000.0, 2047, 2, 2, 65535}};
}

std::string WriteSample(const test::TempDir& dir, const std::string& wkt) {
  LasWriterOptions options;
  options.wkt = wkt;
  options.creation_day_of_year = 355;
  options.creation_year = 2026;
  const std::string path = dir.File("cloud.las");
  LasWriter las(path, options);
  for (const LasPoint& p : Points()) las.Add(p);
  EXPECT_FALSE(fs::exists(path));  // not before Commit
  las.Commit();
  return path;
}

TEST(LasWriter, LaysOutTheHeaderVlrAndFormat6Records) {
  test::TempDir dir;
  const std::string wkt = CrsWktFromEpsg(32631, WktVersion::kWkt1);
  const std::string bytes = test::FileBytes(WriteSample(dir, wkt));
  ASSERT_GE(bytes.size(), 375u);
  EXPECT_EQ(bytes.substr(0, 4), "LASF");
  EXPECT_EQ(At<std::uint16_t>(bytes, 6), 16);  // global encoding: the CRS is WKT
  EXPECT_EQ(At<std::uint8_t>(bytes, 24), 1);
  EXPECT_EQ(At<std::uint8_t>(bytes, 25), 4);
  EXPECT_EQ(At<std::uint16_t>(bytes, 90), 355);
  EXPECT_EQ(At<std::uint16_t>(bytes, 92), 2026);
  EXPECT_EQ(At<std::uint16_t>(bytes, 94), 375);  // header size
  const auto point_offset = At<std::uint32_t>(bytes, 96);
  EXPECT_EQ(At<std::uint32_t>(bytes, 100), 1u);  // one VLR
  EXPECT_EQ(At<std::uint8_t>(bytes, 104), 6);    // point data record format
  EXPECT_EQ(At<std::uint16_t>(bytes, 105), 30);  // its length
  EXPECT_EQ(At<std::uint32_t>(bytes, 107), 0u);  // legacy count: 0 for format 6
  EXPECT_EQ(At<double>(bytes, 131), 0.001);
  EXPECT_EQ(At<double>(bytes, 155), 500000.0);  // offsets: the first point floored to 1 km
  EXPECT_EQ(At<double>(bytes, 163), 4000000.0);
  EXPECT_EQ(At<double>(bytes, 171), 0.0);
  EXPECT_EQ(At<double>(bytes, 179), 500003.0);  // max x, min x, max y, min y, max z, min z
  EXPECT_EQ(At<double>(bytes, 187), 500000.125);
  EXPECT_EQ(At<double>(bytes, 219), -3.25);
  EXPECT_EQ(At<std::uint64_t>(bytes, 247), 3u);  // point count
  EXPECT_EQ(At<std::uint64_t>(bytes, 255), 3u);  // of return 1
  // The VLR: LASF_Projection 2112, the WKT null-terminated.
  EXPECT_EQ(bytes.substr(377, 15), "LASF_Projection");
  EXPECT_EQ(At<std::uint16_t>(bytes, 393), 2112);
  EXPECT_EQ(At<std::uint16_t>(bytes, 395), wkt.size() + 1);
  EXPECT_EQ(bytes.substr(375 + 54, wkt.size()), wkt);
  EXPECT_EQ(point_offset, 375 + 54 + wkt.size() + 1);
  ASSERT_EQ(bytes.size(), point_offset + 3 * 30);
  // The second point: 1 mm steps from the offset, return 1 of 1, class 1, user data 65, source 300.
  const std::size_t p = point_offset + 30;
  EXPECT_EQ(At<std::int32_t>(bytes, p), 1500);
  EXPECT_EQ(At<std::int32_t>(bytes, p + 4), 2750);
  EXPECT_EQ(At<std::int32_t>(bytes, p + 8), -3250);
  EXPECT_EQ(At<std::uint16_t>(bytes, p + 12), 17);
  EXPECT_EQ(At<std::uint8_t>(bytes, p + 14), 0x11);
  EXPECT_EQ(At<std::uint8_t>(bytes, p + 16), 1);
  EXPECT_EQ(At<std::uint8_t>(bytes, p + 17), 65);
  EXPECT_EQ(At<std::uint16_t>(bytes, p + 20), 300);
}

TEST(LasWriter, RefusesWhatItCannotStoreAndLeavesNoFile) {
  test::TempDir dir;
  {
    LasWriter las(dir.File("a.las"));
    las.Add({500000, 4000000, 10});
    EXPECT_TRUE(test::ThrowsError(
        [&] {
          las.Add({500000, 4000000, std::nan("")});
        },
        ErrorCategory::kInvalidInput, {"a.las", "non-finite"}));
    // 32 bits at 1 mm reach 2147 km from the offset.
    EXPECT_TRUE(test::ThrowsError(
        [&] {
          las.Add({500000 + 2.2e6, 4000000, 10});
        },
        ErrorCategory::kInvalidInput, {"a.las", "too far"}));
    EXPECT_EQ(las.point_count(), 1u);
  }  // not committed
  EXPECT_TRUE(dir.List().empty());
  LasWriterOptions bad;
  bad.scale = 0;
  EXPECT_TRUE(test::ThrowsError([&] { LasWriter las(dir.File("b.las"), bad); }, ErrorCategory::kInvalidInput,
                                {"b.las", "scale"}));
  EXPECT_TRUE(test::ThrowsError([&] { LasWriter las(dir.File("missing/c.las")); }, ErrorCategory::kIo, {"c.las"}));
}

// loaders.gl's reader, installed by npm from tests/io/las_reader/package-lock.json into the build
// folder (once; npm must reach its registry), run with node.
TEST(LasWriter, AnIndependentReaderReadsTheHeaderPointsAndClasses) {
  const test::CommandResult node = test::RunProgram("/usr/bin/env", {"node", "--version"});
  const test::CommandResult npm = test::RunProgram("/usr/bin/env", {"npm", "--version"});
  if (node.exit_code != 0 || npm.exit_code != 0) {
    if (test::InCi()) FAIL() << "node and npm are needed (CI=true): " << node.err << npm.err;
    GTEST_SKIP() << "node or npm is missing (scripts/bootstrap.sh installs them)";
  }
  const fs::path reader = SATSTEREO_LAS_READER_DIR;
  const fs::path source = SATSTEREO_TEST_SOURCE_DIR "/io/las_reader";
  fs::create_directories(reader);
  for (const char* f : {"package.json", "package-lock.json", "read_las.mjs"}) {
    fs::copy_file(source / f, reader / f, fs::copy_options::overwrite_existing);
  }
  if (!fs::exists(reader / "node_modules/@loaders.gl/las/package.json")) {
    const test::CommandResult install = test::RunProgram(
        "/usr/bin/env", {"npm", "ci", "--prefix", reader.string(), "--no-audit", "--no-fund", "--loglevel=error"});
    ASSERT_EQ(install.exit_code, 0) << "npm ci failed (is the npm registry reachable?): " << install.err;
  }

  test::TempDir dir;
  const std::string wkt = CrsWktFromEpsg(32631, WktVersion::kWkt1);
  const std::string path = WriteSample(dir, wkt);
  const test::CommandResult r = test::RunProgram("/usr/bin/env", {"node", (reader / "read_las.mjs").string(), path});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json seen = nlohmann::json::parse(r.out);
  EXPECT_EQ(seen["signature"], "LASF");
  EXPECT_EQ(seen["global_encoding"], 16);
  const nlohmann::json& h = seen["header"];
  EXPECT_EQ(h["versionAsString"], "1.4");
  EXPECT_EQ(h["pointsFormatId"], 6);
  EXPECT_EQ(h["pointsStructSize"], 30);
  EXPECT_EQ(h["pointsCount"], 3);
  EXPECT_EQ(h["scale"], (std::vector<double>{0.001, 0.001, 0.001}));
  EXPECT_EQ(h["mins"], (std::vector<double>{500000.125, 4000000.25, -3.25}));
  EXPECT_EQ(h["maxs"], (std::vector<double>{500003.0, 4000002.75, 2000.0}));
  ASSERT_EQ(seen["vlrs"].size(), 1u);
  EXPECT_EQ(seen["vlrs"][0]["user_id"], "LASF_Projection");
  EXPECT_EQ(seen["vlrs"][0]["record_id"], 2112);
  EXPECT_EQ(seen["vlrs"][0]["payload"], wkt);
  const std::vector<LasPoint> points = Points();
  const nlohmann::json& a = seen["attributes"];
  ASSERT_EQ(a["POSITION"].size(), 3 * points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_NEAR(a["POSITION"][3 * i].get<double>(), points[i].x, 1e-9);
    EXPECT_NEAR(a["POSITION"][3 * i + 1].get<double>(), points[i].y, 1e-9);
    EXPECT_NEAR(a["POSITION"][3 * i + 2].get<double>(), points[i].z, 1e-9);
    EXPECT_EQ(a["intensity"][i].get<int>(), points[i].intensity);
    EXPECT_EQ(a["classification"][i].get<int>(), points[i].classification);
  }
}

TEST(LasWriter, ExtraBytesAndGpsTimesAsTheSpecificationLaysThemOut) {
  // cloud.las carried GPS time 0 and dropped confidence and residual (LAS 1.4 R15: 2.5.2 extra bytes).
  test::TempDir dir;
  LasWriterOptions options;
  options.adjusted_standard_gps_time = true;
  options.extra_bytes = {{"confidence", "matching confidence, 0 - 1"}, {"residual", "rays' closest distance, m"}};
  LasWriter las(dir.File("e.las"), options);
  std::vector<LasPoint> points = Points();
  for (std::size_t i = 0; i < points.size(); ++i) {
    points[i].gps_time = 108309166.0 + i;
    points[i].extra[0] = 0.25f * static_cast<float>(i + 1);
    points[i].extra[1] = -1.5f * static_cast<float>(i);
    las.Add(points[i]);
  }
  las.Commit();
  const std::string bytes = test::FileBytes(dir.File("e.las"));
  EXPECT_EQ(At<std::uint16_t>(bytes, 6), 1);     // global encoding: adjusted standard GPS time, no WKT
  EXPECT_EQ(At<std::uint32_t>(bytes, 100), 1u);  // one VLR: the extra bytes
  EXPECT_EQ(At<std::uint16_t>(bytes, 105), 38);  // 30 + two floats
  const std::size_t vlr = 375;
  EXPECT_EQ(bytes.substr(vlr + 2, 9), "LASF_Spec");
  EXPECT_EQ(At<std::uint16_t>(bytes, vlr + 18), 4);
  EXPECT_EQ(At<std::uint16_t>(bytes, vlr + 20), 2 * 192);
  const std::size_t first = vlr + 54, second = first + 192;
  EXPECT_EQ(At<std::uint8_t>(bytes, first + 2), 9);  // float
  EXPECT_EQ(At<std::uint8_t>(bytes, first + 3), 0);  // no options
  EXPECT_EQ(bytes.substr(first + 4, 10), "confidence");
  EXPECT_EQ(bytes.substr(first + 160, 26), "matching confidence, 0 - 1");
  EXPECT_EQ(bytes.substr(second + 4, 8), "residual");
  const auto point_offset = At<std::uint32_t>(bytes, 96);
  EXPECT_EQ(point_offset, vlr + 54 + 2 * 192);
  ASSERT_EQ(bytes.size(), point_offset + 3 * 38);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::size_t p = point_offset + 38 * i;
    EXPECT_EQ(At<double>(bytes, p + 22), points[i].gps_time);
    EXPECT_EQ(At<float>(bytes, p + 30), points[i].extra[0]);
    EXPECT_EQ(At<float>(bytes, p + 34), points[i].extra[1]);
  }
  LasWriterOptions too_long;
  too_long.extra_bytes = {{std::string(33, 'n'), ""}};
  EXPECT_TRUE(test::ThrowsError([&] { LasWriter bad(dir.File("f.las"), too_long); }, ErrorCategory::kInvalidInput,
                                {"f.las", "32 characters"}));
}

TEST(LasWriter, EllipsoidalHeightsAreSaidInTheWkt) {
  // An ellipsoidal cloud.las held a 2-D CRS: GDAL (Debian's python3-gdal, an independent reader) must
  // read a 3-D CRS whose third axis is the ellipsoidal height.
  const std::string wkt = CrsWkt1WithEllipsoidalHeights("EPSG:32617");
  const char* script = R"py(
import sys
from osgeo import osr
s = osr.SpatialReference()
assert s.ImportFromWkt(sys.argv[1]) == 0
assert not s.IsCompound() and s.GetAxesCount() == 3, (s.IsCompound(), s.GetAxesCount())
wkt2 = s.ExportToWkt(["FORMAT=WKT2_2019"])
assert 'ellipsoidal height' in wkt2 and 'UTM zone 17N' in wkt2, wkt2
print("ok")
)py";
  const test::CommandResult r = test::RunProgram("/usr/bin/python3", {"-c", script, wkt});
  EXPECT_EQ(r.out, "ok\n") << r.err;
}

TEST(LasWriter, AcquisitionTimesBecomeAdjustedStandardGpsTime) {
  // Python's datetime as the independent reference: GPS seconds since 1980-01-06, 16 leap seconds
  // before 2015-07-01 and 18 since 2017, minus 1e9.
  EXPECT_DOUBLE_EQ(AdjustedStandardGpsTime(*DaysOfIsoDateTime("2015-02-18T15:39:10Z")), 108309166.0);
  EXPECT_DOUBLE_EQ(AdjustedStandardGpsTime(*DaysOfIsoDateTime("2017-06-01T00:00:00Z")), 180310418.0);
  EXPECT_FALSE(DaysOfIsoDateTime("2015-02-18").has_value());
  EXPECT_FALSE(DaysOfIsoDateTime("2015-02-30T00:00:00Z").has_value());
  EXPECT_FALSE(DaysOfIsoDateTime("2015-02-18T15:39:10Zjunk").has_value());
}

}  // namespace
}  // namespace satstereo
