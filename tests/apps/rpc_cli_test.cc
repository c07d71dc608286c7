// End-to-end tests of `satstereo rpc project | localize | fit | check` and of --rpc FILE: the binary's
// output against GDAL's RPC transformer and the library, its JSON keys and its exit codes.

#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../rpc/gdal_rpc_reference.h"
#include "satstereo/core/error.h"
#include "satstereo/geo/local_enu_frame.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rpc/projection_fit.h"
#include "test_support.h"

namespace satstereo {
namespace {

using test::RunCli;

constexpr const char* kWv3 = "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF";

std::vector<std::vector<double>> ParseLines(const std::string& text) {
  std::vector<std::vector<double>> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::vector<double> values;
    double v = 0;
    while (fields >> v) values.push_back(v);
    lines.push_back(values);
  }
  return lines;
}

TEST(RpcCli, ProjectEqualsGdalTransformer) {
  SATSTEREO_DATA_OR_SKIP(image, kWv3);
  const RpcModel rpc = ReadImageRpc(image);
  const GdalRpcReference gdal(image);
  // Ground points over the image at the height extremes, given on stdin.
  std::string input = "# lon lat h\n";
  std::vector<std::array<double, 3>> points;
  for (double c : {0.0, 250.0, 499.0}) {
    for (double r : {0.0, 499.0}) {
      for (double h : {rpc.height_off - rpc.height_scale, rpc.height_off + rpc.height_scale}) {
        double lon = 0, lat = 0;
        rpc.Localize(c, r, h, &lon, &lat);
        points.push_back({lon, lat, h});
        char line[128];
        std::snprintf(line, sizeof(line), "%.15f %.15f %.6f\n", lon, lat, h);
        input += line;
      }
    }
  }
  const auto r = RunCli({"rpc", "project", image, "-"}, input);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = ParseLines(r.out);
  ASSERT_EQ(lines.size(), points.size()) << r.out;
  // GDAL projects the points as printed (15 decimals), which is what the command read.
  const auto printed = ParseLines(input.substr(input.find('\n') + 1));
  for (std::size_t i = 0; i < points.size(); ++i) {
    double gdal_col = 0, gdal_row = 0;
    ASSERT_TRUE(gdal.Project(printed[i][0], printed[i][1], printed[i][2], &gdal_col, &gdal_row));
    ASSERT_EQ(lines[i].size(), 2u);
    EXPECT_NEAR(lines[i][0], gdal_col - kGdalRpcPixelOffset, 1e-6) << "point " << i;
    EXPECT_NEAR(lines[i][1], gdal_row - kGdalRpcPixelOffset, 1e-6) << "point " << i;
  }
}

TEST(RpcCli, LocalizeThenProjectRoundTrips) {
  SATSTEREO_DATA_OR_SKIP(image, kWv3);
  const auto r = RunCli({"rpc", "localize", image, "123.25", "-0.5", "40"});  // a negative row parses
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ground = ParseLines(r.out);
  ASSERT_EQ(ground.size(), 1u);
  ASSERT_EQ(ground[0].size(), 2u);
  double lon_expected = 0, lat_expected = 0;
  ReadImageRpc(image).Localize(123.25, -0.5, 40, &lon_expected, &lat_expected);
  EXPECT_NEAR(ground[0][0], lon_expected, 1e-11);
  EXPECT_NEAR(ground[0][1], lat_expected, 1e-11);

  char point[3][40];
  std::snprintf(point[0], sizeof(point[0]), "%.12f", ground[0][0]);
  std::snprintf(point[1], sizeof(point[1]), "%.12f", ground[0][1]);
  const auto back = RunCli({"rpc", "project", image, point[0], point[1], "40", "--json"});
  ASSERT_EQ(back.exit_code, 0) << back.err;
  const auto j = nlohmann::json::parse(back.out);
  ASSERT_EQ(j["points"].size(), 1u);
  // 1e-12 deg of print precision is ~1e-7 m on the ground, ~3e-7 px at 0.3 m GSD.
  EXPECT_NEAR(j["points"][0]["col"].get<double>(), 123.25, 1e-6);
  EXPECT_NEAR(j["points"][0]["row"].get<double>(), -0.5, 1e-6);
  EXPECT_EQ(j["points"][0]["h_m"], 40.0);
}

TEST(RpcCli, BadPointsAreInvalidInput) {
  SATSTEREO_DATA_OR_SKIP(image, kWv3);
  const int invalid = ExitCodeFor(ErrorCategory::kInvalidInput);
  auto r = RunCli({"rpc", "project", image, "-58.5", "-34.5"});
  EXPECT_EQ(r.exit_code, invalid);
  EXPECT_NE(r.err.find("expected three numbers LON LAT H"), std::string::npos) << r.err;
  r = RunCli({"rpc", "project", image, "-"}, "-58.5 -34.5 10\n-58.5 nan 10\n");
  EXPECT_EQ(r.exit_code, invalid);
  EXPECT_NE(r.err.find("stdin line 2"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << "no partial output: " << r.out;
  r = RunCli({"rpc", "localize", image, "1", "2", "abc"});
  EXPECT_EQ(r.exit_code, invalid);
  EXPECT_NE(r.err.find("'abc'"), std::string::npos) << r.err;
  // Far outside the RPC's volume a polynomial gives numbers, not positions (a latitude of 1e6 for a
  // height of 1e12 m, NaN at 1e300): refused, naming the point, nothing printed.
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"rpc", "localize", image, "500", "500", "1e12"},
        std::vector<std::string>{"rpc", "project", image, "-58.5", "-34.5", "1e300"},
        std::vector<std::string>{"rpc", "project", image, "120", "-34.5", "10"}}) {
    r = RunCli(args);
    EXPECT_EQ(r.exit_code, invalid) << args[1] << " " << args[3] << " " << args[4] << " " << args[5];
    EXPECT_NE(r.err.find("far outside the RPC's validity volume"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

TEST(RpcCli, ExternalRpcFileReplacesTheImagesOwn) {
  // WHU-TLC: PNG images without RPC, with the RPC in a separate text file; the dataset's VRT wrapper
  // gives GDAL the same RPC as metadata, an independent reading of it.
  SATSTEREO_DATA_OR_SKIP(png, "whu_tlc_dev/image/0/base0126block0066.png");
  SATSTEREO_DATA_OR_SKIP(vrt, "whu_tlc_dev/image/0/base0126block0066.rpc.vrt");
  SATSTEREO_DATA_OR_SKIP(rpc_file, "whu_tlc_dev/rpc/0/base0126block0066.rpc");

  const auto missing = RunCli({"rpc", "project", png, "-134.97", "30.0", "800"});
  EXPECT_EQ(missing.exit_code, ExitCodeFor(ErrorCategory::kMissingRpc));
  EXPECT_NE(missing.err.find("--rpc"), std::string::npos) << missing.err;

  const auto r = RunCli({"rpc", "project", png, "-134.97", "30.0", "800", "--rpc", rpc_file});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto pixel = ParseLines(r.out);
  ASSERT_EQ(pixel.size(), 1u);
  const GdalRpcReference gdal(vrt);
  double gdal_col = 0, gdal_row = 0;
  ASSERT_TRUE(gdal.Project(-134.97, 30.0, 800, &gdal_col, &gdal_row));
  EXPECT_NEAR(pixel[0][0], gdal_col - kGdalRpcPixelOffset, 1e-6);
  EXPECT_NEAR(pixel[0][1], gdal_row - kGdalRpcPixelOffset, 1e-6);

  const auto info = RunCli({"info", "--json", png, "--rpc", rpc_file});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const auto j = nlohmann::json::parse(info.out)["images"][0];
  EXPECT_EQ(j["has_rpc"], true);
  EXPECT_EQ(j["rpc_source"], rpc_file);
  EXPECT_EQ(j["rpc"]["HEIGHT_SCALE"], "811.35");  // shortest exact text, as in the file

  const auto check = RunCli({"rpc", "check", png, "--rpc", rpc_file});
  EXPECT_EQ(check.exit_code, 0) << check.err;
  EXPECT_NE(check.out.find("RPC OK"), std::string::npos) << check.out;
}

TEST(RpcCli, InfoNeedsOneRpcFilePerImage) {
  SATSTEREO_DATA_OR_SKIP(png, "whu_tlc_dev/image/0/base0126block0066.png");
  SATSTEREO_DATA_OR_SKIP(rpc_file, "whu_tlc_dev/rpc/0/base0126block0066.rpc");
  const auto r = RunCli({"info", png, png, "--rpc", rpc_file});
  EXPECT_EQ(r.exit_code, 2);  // usage error
  EXPECT_NE(r.err.find("one RPC file per image"), std::string::npos) << r.err;
  const auto nonexistent = RunCli({"rpc", "check", png, "--rpc", "/nonexistent/file.rpc"});
  EXPECT_EQ(nonexistent.exit_code, 8);  // a missing input: I/O
  EXPECT_NE(nonexistent.err.find("input file not found: /nonexistent/file.rpc"), std::string::npos) << nonexistent.err;
}

TEST(RpcCli, FitJsonHasTheDocumentedKeysAndReproducesTheRpc) {
  SATSTEREO_DATA_OR_SKIP(image, kWv3);
  const auto r = RunCli(
      {"rpc", "fit", image, "--window", "100", "120", "256", "200", "--height-range", "0", "100", "--json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["projection"].size(), 3u);
  for (const auto& row : j["projection"]) ASSERT_EQ(row.size(), 4u);
  EXPECT_EQ(j["window"], nlohmann::json({100.0, 120.0, 256.0, 200.0}));
  EXPECT_EQ(j["height_range"], nlohmann::json({0.0, 100.0}));
  const double max_px = j["max_px"].get<double>();
  EXPECT_LE(j["rms_px"].get<double>(), max_px);
  EXPECT_LT(max_px, 0.05);
  EXPECT_EQ(j["affine"]["matrix"].size(), 2u);
  EXPECT_FALSE(j["window_sizes"].empty());

  // The printed matrix reproduces the RPC at points of the window, within the reported max residual
  // (plus the print rounding), through the printed ENU origin.
  const RpcModel rpc = ReadImageRpc(image);
  const auto& o = j["enu_origin"];
  const LocalEnuFrame frame(GeodeticPoint{o["lon_deg"], o["lat_deg"], o["h_m"]});
  Eigen::Matrix<double, 3, 4> P;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 4; ++b) P(a, b) = j["projection"][a][b];
  }
  for (double col : {100.0, 227.5, 355.0}) {
    for (double row : {120.0, 319.0}) {
      for (double h : {0.0, 55.0, 100.0}) {
        double lon = 0, lat = 0;
        rpc.Localize(col, row, h, &lon, &lat);
        const EnuPoint e = frame.FromGeodetic(GeodeticPoint{lon, lat, h});
        const Eigen::Vector3d x = P * Eigen::Vector4d(e.east_m, e.north_m, e.up_m, 1.0);
        EXPECT_NEAR(x.x() / x.z(), col, max_px + 1e-6);
        EXPECT_NEAR(x.y() / x.z(), row, max_px + 1e-6);
      }
    }
  }

  // The CLI reports what the library computes for the same window.
  const ProjectionFit fit = FitProjection(rpc, ImageWindow{100, 120, 256, 200}, 0, 100);
  EXPECT_NEAR(j["rms_px"].get<double>(), fit.summary.rms_px, 1e-9);
}

TEST(RpcCli, FitRejectsAnEmptyWindow) {
  SATSTEREO_DATA_OR_SKIP(image, kWv3);
  const auto r = RunCli({"rpc", "fit", image, "--window", "0", "0", "0", "10"});
  EXPECT_EQ(r.exit_code, ExitCodeFor(ErrorCategory::kInvalidInput));
  EXPECT_NE(r.err.find("window"), std::string::npos) << r.err;
}

TEST(RpcCli, CheckReportsAVanishingDenominator) {
  SATSTEREO_DATA_OR_SKIP(image, kWv3);
  RpcModel rpc = ReadImageRpc(image);
  rpc.samp.den = {};
  rpc.samp.den[0] = 1.0;
  rpc.samp.den[1] = 2.0;  // 1 + 2 L vanishes at L = -0.5, inside the validity volume
  test::TempDir dir;
  const std::string rpc_file = dir.File("broken_RPC.TXT");
  WriteRpcText(rpc_file, rpc);
  const auto r = RunCli({"rpc", "check", image, "--rpc", rpc_file, "--json"});
  EXPECT_EQ(r.exit_code, ExitCodeFor(ErrorCategory::kMissingRpc)) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["ok"], false);
  bool denominator = false;
  for (const auto& issue : j["issues"]) denominator |= issue["check"] == "denominator";
  EXPECT_TRUE(denominator) << j.dump(2);
  // dsm runs the same checks on every view: exit 4 naming the RPC file, not a failed fit (7) or a
  // tile outside the image (6).
  const auto d = RunCli({"dsm", image, image + ":" + rpc_file, "--out", dir.File("run"), "-q"});
  EXPECT_EQ(d.exit_code, ExitCodeFor(ErrorCategory::kMissingRpc)) << d.err;
  EXPECT_NE(d.err.find("broken_RPC.TXT: the RPC is unusable"), std::string::npos) << d.err;
}

TEST(RpcCli, CheckRefusesAVolumeBeyondTheGlobe) {
  SATSTEREO_DATA_OR_SKIP(image, kWv3);
  test::TempDir dir;
  const auto refused = [&](void (*edit)(RpcModel*), const std::string& needle) {
    RpcModel rpc = ReadImageRpc(image);
    edit(&rpc);
    const std::string rpc_file = dir.File("edited_RPC.TXT");
    WriteRpcText(rpc_file, rpc);
    const auto r = RunCli({"rpc", "check", image, "--rpc", rpc_file});
    EXPECT_EQ(r.exit_code, ExitCodeFor(ErrorCategory::kMissingRpc)) << needle << ": " << r.out << r.err;
    EXPECT_NE((r.out + r.err).find(needle), std::string::npos) << r.out << r.err;
  };
  refused([](RpcModel* r) { r->lat_scale = 1e300; }, "LAT_SCALE");
  refused([](RpcModel* r) { r->lon_off = 400; }, "LONG_OFF 400");
  refused([](RpcModel* r) { r->height_scale = 5e4; }, "heights beyond 10 km");
}

}  // namespace
}  // namespace satstereo

namespace satstereo {
namespace {

TEST(RpcCli, EveryPixelOfAnRpcRefittedToACropLocalizesAsGdalDoes) {
  // s2p's Pleiades crops keep their scene's image offsets (SAMP_OFF 19999.5, SAMP_SCALE 512 for a
  // 1024-pixel crop): every pixel was refused as "far outside the RPC's validity volume".
  SATSTEREO_DATA_OR_SKIP(image, "s2p_pleiades/input_pair/img_01.tif");
  const GdalRpcReference gdal(image);
  for (const auto& [col, row] : std::vector<std::pair<double, double>>{{500, 500}, {0, 0}, {1023, 1023}, {0, 1023}}) {
    const auto r = test::RunCli({"rpc", "localize", image, std::to_string(col), std::to_string(row), "1300", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    // GDAL's transformer puts the first pixel's corner at (0, 0): +0.5.
    double x = col + 0.5, y = row + 0.5, z = 1300;
    int ok = 0;
    GDALRPCTransform(gdal.handle(), FALSE, 1, &x, &y, &z, &ok);
    ASSERT_TRUE(ok);
    EXPECT_NEAR(j["points"][0]["lon_deg"].get<double>(), x, 1e-7) << col << " " << row;
    EXPECT_NEAR(j["points"][0]["lat_deg"].get<double>(), y, 1e-7) << col << " " << row;
  }
}

}  // namespace
}  // namespace satstereo
