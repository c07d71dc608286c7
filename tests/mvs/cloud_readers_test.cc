// cloud.ply as the tools of the field read it: Open3D (tensor API) and meshio, Debian's
// python3-open3d and python3-meshio run by /usr/bin/python3 (scripts/bootstrap.sh installs them).
// Every field must arrive with its values; Open3D 0.16 dropped a "ushort" field and meshio 7.0
// refused the file. CloudCompare 2.11 (headless under Xvfb) must load every field as a scalar field.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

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

TEST(CloudReaders, CloudCompareLoadsEveryFieldAsAScalarField) {
  // CloudCompare 2.11 (Debian's) loaded x, y, z and intensity and dropped label, confidence, residual
  // and pair. Run headless (Xvfb), it loads cloud.ply and writes it back as text with a header.
  if (std::system("command -v CloudCompare >/dev/null 2>&1 && command -v xvfb-run >/dev/null 2>&1") != 0) {
    if (test::InCi()) FAIL() << "CloudCompare or xvfb-run is missing (CI=true; scripts/bootstrap.sh installs them)";
    GTEST_SKIP() << "CloudCompare or xvfb-run is missing (scripts/bootstrap.sh installs them)";
  }
  PointCloud cloud;
  cloud.crs = UtmZoneFromEpsg(32631);
  cloud.Add(500000.125, 4000000.25, 101.5, 6, 1234.0f, 0.75f, 0.125f, 3);
  cloud.Add(500001.5, 4000002.75, -3.25, 65, 17.0f, 0.5f, 0.0f, 300);
  cloud.Add(500003.0, 4000001.0, 2000.0, 2, 2047.0f, 1.0f, 1.5f, 65535);
  test::TempDir dir;
  WriteCloudPly(dir.File("cloud.ply"), {&cloud});
  const std::string command = "cd " + dir.path() + " && HOME=" + dir.path() +
                              " timeout 300 xvfb-run -a CloudCompare -SILENT -O cloud.ply -C_EXPORT_FMT ASC "
                              "-ADD_HEADER -PREC 12 -SAVE_CLOUDS > cc.log 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << test::FileBytes(dir.File("cc.log"));
  std::string asc;
  for (const std::string& name : dir.List()) {
    if (name.size() > 4 && name.substr(name.size() - 4) == ".asc") asc = test::FileBytes(dir.File(name));
  }
  ASSERT_FALSE(asc.empty()) << "CloudCompare wrote no cloud: " << test::FileBytes(dir.File("cc.log"));
  std::istringstream lines(asc);
  std::string header;
  std::getline(lines, header);
  ASSERT_EQ(header.rfind("//", 0), 0u) << header;
  std::istringstream names(header.substr(2));
  std::vector<std::string> columns;
  for (std::string name; names >> name;) columns.push_back(name);
  for (const char* field : {"label", "confidence", "intensity", "residual", "pair"}) {
    EXPECT_NE(std::find(columns.begin(), columns.end(), field), columns.end()) << field << " dropped: " << header;
  }
  const auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin());
  };
  std::size_t i = 0;
  for (std::string line; std::getline(lines, line) && i < cloud.size(); ++i) {
    std::istringstream row(line);
    std::vector<double> v;
    for (double x; row >> x;) v.push_back(x);
    ASSERT_EQ(v.size(), columns.size()) << line;
    // CloudCompare holds coordinates shifted to a local origin and scalar fields as float.
    EXPECT_NEAR(v[column("X")], cloud.easting_m[i], 1e-3);
    EXPECT_NEAR(v[column("Z")], cloud.height_m[i], 1e-3);
    EXPECT_EQ(v[column("label")], cloud.label[i]);
    EXPECT_EQ(v[column("pair")], cloud.pair_id[i]);
    EXPECT_FLOAT_EQ(static_cast<float>(v[column("confidence")]), cloud.confidence[i]);
    EXPECT_FLOAT_EQ(static_cast<float>(v[column("residual")]), cloud.residual_m[i]);
    EXPECT_FLOAT_EQ(static_cast<float>(v[column("intensity")]), cloud.intensity[i]);
  }
  EXPECT_EQ(i, cloud.size());
}

}  // namespace
}  // namespace satstereo
