// cloud.ply as the tools of the field read it: Open3D (tensor API) and meshio, Debian's
// python3-open3d and python3-meshio run by /usr/bin/python3 (scripts/bootstrap.sh installs them).
// Every field must arrive with its values; Open3D 0.16 dropped a "ushort" field and meshio 7.0
// refused the file.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "satstereo/mvs/fusion_files.h"
#include "test_support.h"

namespace satstereo {
namespace {

constexpr const char* kPython = "/usr/bin/python3";

TEST(CloudReaders, Open3dAndMeshioReadEveryField) {
  const test::CommandResult probe = test::RunProgram(kPython, {"-c", "import open3d, meshio"});
  if (probe.exit_code != 0) {
    if (test::InCi()) FAIL() << "python3-open3d and python3-meshio are missing (CI=true): " << probe.err;
    GTEST_SKIP() << "python3-open3d or python3-meshio is missing (scripts/bootstrap.sh installs them): " << probe.err;
  }
  PointCloud cloud;
  cloud.crs = UtmZoneFromEpsg(32631);
  cloud.Add(500000.125, 4000000.25, 101.5, 6, 1234.0f, 0.75f, 0.125f, 3);
  cloud.Add(500001.5, 4000002.75, -3.25, 65, 17.0f, 0.5f, 0.0f, 300);  // pair > 255: 16 bits
  cloud.Add(500003.0, 4000001.0, 2000.0, 2, 2047.0f, 1.0f, 1.5f, 65535);
  test::TempDir dir;
  WriteCloudPly(dir.File("cloud.ply"), {&cloud});

  const test::CommandResult r =
      test::RunProgram(kPython, {SATSTEREO_TEST_SOURCE_DIR "/mvs/readers/read_cloud.py", dir.File("cloud.ply")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json seen = nlohmann::json::parse(r.out);
  for (const char* reader : {"open3d", "meshio"}) {
    SCOPED_TRACE(reader);
    const nlohmann::json& s = seen[reader];
    ASSERT_EQ(s["xyz"].size(), cloud.size());
    const nlohmann::json& f = s["fields"];
    for (const char* field : {"label", "confidence", "intensity", "residual", "pair"}) {
      ASSERT_TRUE(f.contains(field)) << field << " dropped: " << f.dump();
      ASSERT_EQ(f[field].size(), cloud.size()) << field;
    }
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      EXPECT_EQ(s["xyz"][i][0].get<double>(), cloud.easting_m[i]);
      EXPECT_EQ(s["xyz"][i][1].get<double>(), cloud.northing_m[i]);
      EXPECT_EQ(s["xyz"][i][2].get<double>(), cloud.height_m[i]);
      EXPECT_EQ(f["label"][i].get<int>(), cloud.label[i]);
      EXPECT_EQ(f["pair"][i].get<int>(), cloud.pair_id[i]);
      EXPECT_EQ(f["intensity"][i].get<float>(), cloud.intensity[i]);
      EXPECT_EQ(f["confidence"][i].get<float>(), cloud.confidence[i]);
      EXPECT_EQ(f["residual"][i].get<float>(), cloud.residual_m[i]);
    }
  }
}

}  // namespace
}  // namespace satstereo
