// End-to-end tests of `satstereo info`: the binary, its JSON and its exit codes.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "../io/nitf_fixture.h"
#include "satstereo/core/error.h"
#include "satstereo/io/png_writer.h"
#include "test_support.h"

namespace satstereo {
namespace {

using test::RunCli;

// The "images" of `satstereo info --json` on the paths; an empty array (and a failed test) when it fails.
nlohmann::json InfoImages(const std::vector<std::string>& paths) {
  std::vector<std::string> args = {"info", "--json"};
  args.insert(args.end(), paths.begin(), paths.end());
  const auto r = RunCli(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? nlohmann::json::parse(r.out).at("images") : nlohmann::json::array();
}

TEST(InfoCli, Wv3NitfJson) {
  SATSTEREO_DATA_OR_SKIP(a, "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF");
  SATSTEREO_DATA_OR_SKIP(b, "shareloc_pleiades_wv3/wv3_nitf/wv3_30.NTF");
  const auto images = InfoImages({a, b});
  ASSERT_EQ(images.size(), 2u);
  for (const auto& image : images) {
    EXPECT_EQ(image["driver"], "NITF");
    EXPECT_EQ(image["width"], 500);
    EXPECT_EQ(image["height"], 500);
    EXPECT_EQ(image["bands"], 1);
    EXPECT_EQ(image["data_type"], "UInt16");
    EXPECT_EQ(image["has_rpc"], true);
    EXPECT_EQ(image["rpc"]["SAMP_OFF"], "20749");
  }
  EXPECT_EQ(images[0]["path"], a);
}

TEST(InfoCli, PleiadesGeoTiffsHaveRpcAndDate) {
  SATSTEREO_DATA_OR_SKIP(a, "s2p_pleiades/input_pair/img_01.tif");
  SATSTEREO_DATA_OR_SKIP(b, "s2p_pleiades/input_pair/img_02.tif");
  const auto images = InfoImages({a, b});
  ASSERT_EQ(images.size(), 2u);
  EXPECT_EQ(images[0]["has_rpc"], true);
  EXPECT_EQ(images[0]["acquisition_time"], "2013-06-29T06:37:14.4Z");
  EXPECT_EQ(images[1]["acquisition_time"], "2013-06-29T06:37:38.9Z");
  EXPECT_EQ(images[1]["width"], 1031);
  EXPECT_EQ(images[1]["height"], 1102);
}

TEST(InfoCli, SunAndSatelliteAnglesFromUse00a) {
  SATSTEREO_DATA_OR_SKIP(source, "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF");
  test::TempDir dir;
  const std::string path = dir.File("angles.ntf");
  ASSERT_TRUE(WriteNitfWithAngles(source, path, 201.5, 33.1, 27.05, "20160102030405"));
  const auto images = InfoImages({path});
  ASSERT_EQ(images.size(), 1u);
  const auto& image = images[0];
  EXPECT_DOUBLE_EQ(image["sun_azimuth_deg"].get<double>(), 201.5);
  EXPECT_DOUBLE_EQ(image["sun_elevation_deg"].get<double>(), 33.1);
  EXPECT_DOUBLE_EQ(image["satellite_obliquity_deg"].get<double>(), 27.05);
  EXPECT_EQ(image["acquisition_time"], "2016-01-02T03:04:05Z");
  // The text form says the same to a person.
  const auto text = RunCli({"info", path});
  ASSERT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("azimuth 201.50 deg, elevation 33.10 deg"), std::string::npos) << text.out;
}

TEST(InfoCli, PngWithoutRpcSaysNoRpc) {
  test::TempDir dir;
  Image<unsigned char> grey(8, 8, 7);
  WritePng(dir.File("plain.png"), {grey.view()});
  const auto r = RunCli({"info", dir.File("plain.png")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("no RPC"), std::string::npos) << r.out;
  const auto images = InfoImages({dir.File("plain.png")});
  ASSERT_EQ(images.size(), 1u);
  EXPECT_EQ(images[0]["has_rpc"], false);
  EXPECT_TRUE(images[0]["rpc"].is_null());
}

TEST(InfoCli, TruncatedNitfFailsWithIoExitCodeAndPrintsNothingOnStdout) {
  SATSTEREO_DATA_OR_SKIP(source, "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF");
  test::TempDir dir;
  const std::string path = dir.File("half.NTF");
  test::CopyTruncated(source, path);
  const auto r = RunCli({"info", "--json", source, path});
  EXPECT_EQ(r.exit_code, ExitCodeFor(ErrorCategory::kIo));
  EXPECT_NE(r.err.find("half.NTF: truncated NITF"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;                                                  // no half report
  EXPECT_EQ(std::filesystem::file_size(path), std::filesystem::file_size(source) / 2);  // input untouched
}

TEST(InfoCli, MissingFileAndUsageErrorsHaveTheirCodes) {
  const auto missing = RunCli({"info", "/nonexistent/img.ntf"});
  EXPECT_EQ(missing.exit_code, ExitCodeFor(ErrorCategory::kIo));
  EXPECT_NE(missing.err.find("/nonexistent/img.ntf: no such file"), std::string::npos) << missing.err;
  EXPECT_EQ(RunCli({"info"}).exit_code, 2);
  EXPECT_EQ(RunCli({"no-such-command"}).exit_code, 2);
  EXPECT_EQ(RunCli({}).exit_code, 2);
  const auto help = RunCli({"info", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--json"), std::string::npos);
}

}  // namespace
}  // namespace satstereo
