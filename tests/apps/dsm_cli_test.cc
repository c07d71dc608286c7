// satstereo dsm as an analyst runs it on a synthetic set: the outputs, the report, resume and
// overwrite, and every bad input of the issue with its exit code and no partial output.

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>

#include "satstereo/core/label_codes.h"
#include "satstereo/core/pixel_fate.h"
#include "satstereo/core/version.h"
#include "satstereo/geo/geoid.h"
#include "satstereo/geo/utm.h"
#include "satstereo/io/image_metadata.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/mvs/vertical_datum.h"
#include "test_support.h"

namespace satstereo {
namespace {

namespace fs = std::filesystem;

class DsmCli : public test::TinyCitySuite {
 protected:
  static std::string F(const std::string& name) { return CityFile(name); }
  static std::vector<std::string> Images() { return {F("view_00.ntf"), F("view_01.ntf"), F("view_02.ntf")}; }
  static std::vector<std::string> Args(const std::string& out, std::vector<std::string> extra = {}) {
    std::vector<std::string> a = {"dsm"};
    for (const std::string& i : Images()) a.push_back(i);
    a.insert(a.end(), {"--out", out, "-q"});
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  // No final output of a run in `out`.
  static bool NoOutputs(const std::string& out) {
    for (const char* f : {"dsm.tif", "labels.tif", "count.tif", "cloud.ply", "preview.png", "report.json"}) {
      if (fs::exists(fs::path(out) / f)) return false;
    }
    return true;
  }
};

TEST_F(DsmCli, WritesTheDsmLabelsAndReport) {
  test::TempDir out;
  const std::string o = out.File("run");
  const auto r = test::RunCli(
      Args(o, {"--labels", F("view_00_labels.tif"), F("view_01_labels.tif"), F("view_02_labels.tif"), "--json"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"dsm.tif", "labels.tif", "count.tif", "spread.tif", "ortho.tif", "cloud.ply", "preview.png",
                        "report.json", "config.effective.json", "plan.json"}) {
    EXPECT_TRUE(fs::exists(fs::path(o) / f)) << f;
  }
  const nlohmann::json report = nlohmann::json::parse(r.out);
  for (const char* key : {"seconds", "pairs", "tiles", "peak_rss_mb"}) EXPECT_TRUE(report.contains(key)) << key;
  EXPECT_GT(report["peak_rss_mb"].get<double>(), 10);
  EXPECT_GE(report["pairs"].size(), 1u);
  for (const auto& t : report["tiles"]) {
    EXPECT_EQ(t["status"], "done") << t.dump();
    // The adaptive P2's gamma, in grey levels: 6 x the crop's median step, which is at least 1.
    EXPECT_GE(t["details"]["p2_gamma"].get<double>(), 6.0) << t.dump();
  }
  const RasterDataset dsm(fs::path(o) / "dsm.tif");
  EXPECT_NE(dsm.crs_wkt().find("UTM"), std::string::npos);
  // Against the truth: the accuracy a three-view, 100 m scene gives (figures printed).
  const auto e = test::RunCli({"eval", "dsm", "--dsm", o + "/dsm.tif", "--gt", F("gt/dsm.tif"), "--labels",
                               o + "/labels.tif", "--gt-labels", F("gt/labels.tif"), "--json", "-q"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const nlohmann::json m = nlohmann::json::parse(e.out);
  std::printf("tiny scene, 3 views: median |dZ| %.3f m, correctness %.3f, mIoU %.3f\n",
              m["median_abs_dz_m"].get<double>(), m["correctness"].get<double>(), m["miou"].get<double>());
  EXPECT_LT(m["median_abs_dz_m"].get<double>(), 1.0);
  EXPECT_GT(m["correctness"].get<double>(), 0.6);
  // Against the scene's visibility bound for the run's pairs: what both views of a pair see is what two
  // views see at most, and completeness is higher among the cells a pair sees.
  const auto v = test::RunCli({"eval", "dsm", "--dsm", o + "/dsm.tif", "--gt", F("gt/dsm.tif"), "--labels",
                               o + "/labels.tif", "--gt-labels", F("gt/labels.tif"), "--visibility", F("manifest.json"),
                               "--pairs-of", o + "/report.json", "--json", "-q"});
  ASSERT_EQ(v.exit_code, 0) << v.err;
  const nlohmann::json b = nlohmann::json::parse(v.out);
  EXPECT_DOUBLE_EQ(b["completeness"].get<double>(), m["completeness"].get<double>());
  const double by_pair = b["seen_by_pair"]["share"], by_two = b["seen_by_two_views"]["share"];
  EXPECT_GT(by_pair, 0.25);  // of the whole truth grid, margins beyond the AOI included
  EXPECT_LE(by_pair, by_two);
  EXPECT_GT(b["seen_by_pair"]["completeness"].get<double>(), b["completeness"].get<double>());
  EXPECT_TRUE(b["per_class"]["6"].contains("seen_by_pair")) << b["per_class"].dump();
  // Sunlit in both views of a pair: within what a pair sees; the buildings' shadows take some of it.
  const double lit = b["sunlit_by_pair"]["share"];
  EXPECT_LT(lit, by_pair);
  EXPECT_GT(lit, 0.5 * by_pair);
  EXPECT_TRUE(b["per_class"]["2"].contains("sunlit_by_pair")) << b["per_class"].dump();
  const auto text = test::RunCli({"eval", "dsm", "--dsm", o + "/dsm.tif", "--gt", F("gt/dsm.tif"), "--visibility",
                                  F("manifest.json"), "--pairs-of", o + "/report.json"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("visibility bound ("), std::string::npos) << text.out;
  // The pairs need the scene they are pairs of.
  EXPECT_EQ(
      test::RunCli({"eval", "dsm", "--dsm", o + "/dsm.tif", "--gt", F("gt/dsm.tif"), "--pairs-of", o + "/report.json"})
          .exit_code,
      2);
  const nlohmann::json config = nlohmann::json::parse(std::ifstream(fs::path(o) / "config.effective.json"));
  for (const char* key : {"images", "labels", "resolution_m", "matching", "fusion", "selection", "triangulation"}) {
    EXPECT_TRUE(config.contains(key)) << key;
  }

  // Every raster describes its bands and has a nodata value; the labels name their classes.
  for (const char* f : {"dsm.tif", "labels.tif", "count.tif", "spread.tif", "ortho.tif"}) {
    const ImageMetadata m = ReadImageMetadata((fs::path(o) / f).string());
    EXPECT_TRUE(m.nodata.has_value()) << f;
    for (int b = 0; b < m.band_count; ++b) EXPECT_FALSE(m.band_descriptions[b].empty()) << f << " band " << b + 1;
    // GeoTIFF holds all but the category names, which GDAL keeps in its sidecar.
    EXPECT_EQ(fs::exists(fs::path(o) / (std::string(f) + ".aux.xml")), std::string(f) == "labels.tif") << f;
  }
  const ImageMetadata labels = ReadImageMetadata((fs::path(o) / "labels.tif").string());
  ASSERT_EQ(labels.category_names.size(), 66u);  // up to 65, unlabeled
  EXPECT_EQ(labels.category_names[6], "building");
  EXPECT_EQ(labels.category_names[9], "water");
  EXPECT_EQ(ReadImageMetadata((fs::path(o) / "dsm.tif").string()).band_units, std::vector<std::string>{"m"});
  // The ortho image has an intensity wherever the cell has points of its own, in the views' 11 bits.
  const Image<std::uint16_t> count = RasterDataset(fs::path(o) / "count.tif").Read<std::uint16_t>();
  const Image<float> ortho = RasterDataset(fs::path(o) / "ortho.tif").Read<float>();
  std::int64_t with_points = 0;
  for (int y = 0; y < ortho.height(); ++y) {
    for (int x = 0; x < ortho.width(); ++x) {
      if (count(x, y) == 0) continue;
      ++with_points;
      ASSERT_TRUE(ortho(x, y) >= 0 && ortho(x, y) < 2048) << x << " " << y << ": " << ortho(x, y);
    }
  }
  EXPECT_GT(with_points, 1000);

  // cloud.las holds cloud.ply's points, point by point: the same coordinates to the millimetre, the
  // labels as ASPRS classes (and as they are in the user data), the pairs as point sources.
  const std::string ply = test::FileBytes((fs::path(o) / "cloud.ply").string());
  const std::string las = test::FileBytes((fs::path(o) / "cloud.las").string());
  const std::size_t ply_data = ply.find("end_header\n") + 11;
  const std::size_t ply_record = 3 * 8 + 1 + 3 * 4 + 2;
  const std::size_t points = (ply.size() - ply_data) / ply_record;
  ASSERT_GT(points, 1000u);
  std::uint64_t las_points = 0;
  std::memcpy(&las_points, las.data() + 247, 8);
  ASSERT_EQ(las_points, points);
  std::uint32_t las_data = 0;
  std::memcpy(&las_data, las.data() + 96, 4);
  double offset[3], scale[3];
  std::memcpy(scale, las.data() + 131, 24);
  std::memcpy(offset, las.data() + 155, 24);
  // Point format 6 (30 bytes) and two extra float fields, confidence and residual.
  constexpr std::size_t kLasRecord = 38;
  ASSERT_EQ(las.size(), las_data + kLasRecord * points);
  for (std::size_t i = 0; i < points; ++i) {
    const char* a = ply.data() + ply_data + i * ply_record;
    const char* b = las.data() + las_data + i * kLasRecord;
    for (int k = 0; k < 3; ++k) {
      double v = 0;
      std::int32_t stored = 0;
      std::memcpy(&v, a + 8 * k, 8);
      std::memcpy(&stored, b + 4 * k, 4);
      ASSERT_NEAR(offset[k] + stored * scale[k], v, 0.0005 + 1e-9) << i;
    }
    const auto label = static_cast<std::uint8_t>(a[24]);
    std::uint16_t ply_pair = 0, las_source = 0;
    std::memcpy(&ply_pair, a + 37, 2);
    std::memcpy(&las_source, b + 20, 2);
    ASSERT_EQ(static_cast<std::uint8_t>(b[16]), AsprsClassOfLabel(label)) << i;
    ASSERT_EQ(static_cast<std::uint8_t>(b[17]), label) << i;
    ASSERT_EQ(las_source, ply_pair) << i;
    float ply_confidence = 0, las_confidence = 0, ply_residual = 0, las_residual = 0;
    std::memcpy(&ply_confidence, a + 25, 4);
    std::memcpy(&ply_residual, a + 33, 4);
    std::memcpy(&las_confidence, b + 30, 4);
    std::memcpy(&las_residual, b + 34, 4);
    ASSERT_EQ(las_confidence, ply_confidence) << i;
    ASSERT_EQ(las_residual, ply_residual) << i;
  }
}

// --fill-holes on a resumed run (fusion always reruns): only empty cells change, each flagged in
// filled.tif with no points of its own, and the effective configuration says so.
// The run's files say which satstereo made them, run how and when; its pairs name their images by
// index and absolute path; and config.effective.json, from a run given relative paths, runs again
// from the run's own folder.
// With diagnostics each job records what became of every pixel it matched: as many points as its
// cloud holds, as many label-check drops as its status counts. The loss budget charges every truth
// cell to one step, its "measured" share is the DSM's completeness, and a matcher made to refuse
// almost everything is seen refusing.
TEST_F(DsmCli, DiagnosticsRecordEachPixelsFateAndTheLossBudgetFindsTheStepThatLostACell) {
  test::TempDir out;
  const std::vector<std::string> labels = {"--labels", F("view_00_labels.tif"), F("view_01_labels.tif"),
                                           F("view_02_labels.tif"), "--diagnostics"};
  const std::string o = out.File("run");
  const auto r = test::RunCli(Args(o, labels));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int jobs = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(o) / "jobs")) {
    if (!fs::exists(entry.path() / "status.json")) continue;  // .locks
    const nlohmann::json status = nlohmann::json::parse(std::ifstream(entry.path() / "status.json"));
    if (status["status"] != "done") continue;
    ++jobs;
    const Image<std::uint8_t> fate = RasterDataset(entry.path() / "fate.tif").Read<std::uint8_t>();
    const Image<float> disparity = RasterDataset(entry.path() / "disparity.tif").Read<float>();
    ASSERT_EQ(fate.width(), disparity.width());
    std::int64_t count[kPixelFates] = {};
    for (int y = 0; y < fate.height(); ++y) {
      for (int x = 0; x < fate.width(); ++x) {
        const int f = fate(x, y);
        ASSERT_LT(f, kPixelFates);
        ++count[f];
        // A disparity exactly where the fate says the matcher gave one.
        ASSERT_EQ(std::isfinite(disparity(x, y)), f >= static_cast<int>(PixelFate::kMatched)) << x << " " << y;
      }
    }
    EXPECT_EQ(count[static_cast<int>(PixelFate::kPoint)], status["points"].get<std::int64_t>()) << entry.path();
    EXPECT_EQ(count[static_cast<int>(PixelFate::kLabelCheck)],
              status["details"]["label_consistency"]["dropped"].get<std::int64_t>());
    EXPECT_GT(count[static_cast<int>(PixelFate::kPoint)], fate.width() * fate.height() / 10);
    const nlohmann::json rect = nlohmann::json::parse(std::ifstream(entry.path() / "rectification.json"));
    EXPECT_EQ(rect["job"], entry.path().filename().string());
  }
  ASSERT_GT(jobs, 0);

  const auto budget_of = [&](const std::string& run) {
    const auto b = test::RunCli({"eval", "losses", "--run", run, "--scene", F("manifest.json"), "--json", "-q"});
    EXPECT_EQ(b.exit_code, 0) << b.err;
    return nlohmann::json::parse(b.out);
  };
  const nlohmann::json b = budget_of(o);
  std::int64_t sum = 0;
  for (const auto& [step, cells] : b["steps"].items()) sum += cells.get<std::int64_t>();
  EXPECT_EQ(sum, b["cells"].get<std::int64_t>());
  const double measured = b["steps"]["measured"].get<double>() / b["cells"].get<double>();
  EXPECT_NEAR(measured, b["metrics"]["completeness"].get<double>(), 1e-9);
  EXPECT_GT(measured, 0.4);  // three views of a 100 m city: about half
  // The cells no pair saw are at most those outside the visibility bound.
  EXPECT_LE(b["steps"]["no pair saw it"].get<double>() / b["cells"].get<double>(),
            1 - b["metrics"]["seen_by_pair"]["share"].get<double>() + 1e-9);
  // What some pair matched right: the measured cells and those lost after a right match.
  const std::int64_t right = b["some_pair_right"];
  EXPECT_EQ(right, b["steps"]["measured"].get<std::int64_t>() + b["steps"]["fused: hole filling"].get<std::int64_t>() +
                       b["steps"]["fused: flat-region levelling"].get<std::int64_t>() +
                       b["steps"]["fused: outvoted"].get<std::int64_t>() +
                       b["steps"]["dropped: triangulation"].get<std::int64_t>() +
                       b["steps"]["dropped: label check"].get<std::int64_t>());
  EXPECT_GE(right, b["steps"]["measured"].get<std::int64_t>());
  const auto text = test::RunCli({"eval", "losses", "--run", o, "--scene", F("manifest.json")});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("matched wrong"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("a pair matched it right"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("of it sunlit in both views"), std::string::npos) << text.out;

  // A uniqueness test that almost nothing passes: the budget charges the losses to it.
  test::TempDir strict_out;
  const std::string config = strict_out.File("strict.json");
  std::ofstream(config) << R"({"matching": {"uniqueness_percent": 95, "uniqueness_percent_many_pairs": 95}})";
  std::vector<std::string> strict = labels;
  strict.insert(strict.end(), {"--config", config});
  const std::string s = strict_out.File("run");
  ASSERT_EQ(test::RunCli(Args(s, strict)).exit_code, 0);
  const nlohmann::json sb = budget_of(s);
  std::int64_t largest = 0;
  std::string largest_step;
  for (const auto& [step, cells] : sb["steps"].items()) {
    if (cells.get<std::int64_t>() > largest) largest = cells.get<std::int64_t>(), largest_step = step;
  }
  EXPECT_EQ(largest_step, "rejected: uniqueness") << sb["steps"].dump();

  // Heights capped at -5 m, below the roofs: the roofs are lost at the range's end or matched too low,
  // never too high.
  test::TempDir capped_out;
  std::vector<std::string> capped = labels;
  capped.insert(capped.end(), {"--height-range", "-30", "-5"});
  const std::string c = capped_out.File("run");
  ASSERT_EQ(test::RunCli(Args(c, capped)).exit_code, 0);
  const nlohmann::json roofs = budget_of(c)["per_class"]["6"];
  const double roof_cells = roofs["cells"].get<double>();
  const nlohmann::json free_roofs = b["per_class"]["6"];
  const double low = roofs["steps"]["matched wrong: too low"].get<double>() / roof_cells;
  const double high = roofs["steps"]["matched wrong: too high"].get<double>() / roof_cells;
  const double free_low =
      free_roofs["steps"]["matched wrong: too low"].get<double>() / free_roofs["cells"].get<double>();
  std::printf("roofs matched too low: %.2f %% with the heights free, %.2f %% capped (too high %.2f %%)\n",
              100 * free_low, 100 * low, 100 * high);
  EXPECT_GT(low, 5 * high) << roofs.dump();
  EXPECT_GT(low, 2 * free_low) << roofs.dump();

  // A run without diagnostics has no budget: said so, exit 3.
  test::TempDir plain_out;
  const std::string p = plain_out.File("run");
  ASSERT_EQ(test::RunCli(Args(p)).exit_code, 0);
  const auto none = test::RunCli({"eval", "losses", "--run", p, "--scene", F("manifest.json"), "-q"});
  EXPECT_EQ(none.exit_code, 3);
  EXPECT_NE(none.err.find("--diagnostics"), std::string::npos) << none.err;
}

TEST_F(DsmCli, DescribesItselfAndItsConfigurationRerunsFromItsOwnFolder) {
  test::TempDir out;
  const std::string o = out.File("run");
  const fs::path cwd = fs::current_path();
  fs::current_path(fs::path(F("view_00.ntf")).parent_path());
  const auto r = test::RunCli({"dsm", "view_00.ntf", "view_01.ntf", "view_02.ntf", "--out", o, "-q"});
  fs::current_path(cwd);
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const nlohmann::json report = nlohmann::json::parse(std::ifstream(fs::path(o) / "report.json"));
  EXPECT_EQ(report["satstereo_version"], SATSTEREO_VERSION_STRING);
  EXPECT_NE(report["command_line"].get<std::string>().find(" dsm view_00.ntf view_01.ntf view_02.ntf --out " + o),
            std::string::npos)
      << report["command_line"];
  const std::regex iso(R"(20[0-9]{2}-[01][0-9]-[0-3][0-9]T[0-2][0-9]:[0-5][0-9]:[0-5][0-9]Z)");
  const std::string started = report["started"], finished = report["finished"];
  EXPECT_TRUE(std::regex_match(started, iso)) << started;
  EXPECT_TRUE(std::regex_match(finished, iso)) << finished;
  EXPECT_LE(started, finished);  // ISO 8601 strings order as their times
  EXPECT_EQ(report["plan"]["time"], started);
  ASSERT_GE(report["pairs"].size(), 1u);
  for (const auto& pair : report["pairs"]) {
    for (int k = 0; k < 2; ++k) {
      const std::string image = pair["images"][k];
      EXPECT_EQ(image, F("view_0" + std::to_string(pair["indices"][k].get<int>()) + ".ntf")) << pair.dump();
    }
  }

  const nlohmann::json config = nlohmann::json::parse(std::ifstream(fs::path(o) / "config.effective.json"));
  for (const auto& image : config["images"]) EXPECT_TRUE(fs::path(image.get<std::string>()).is_absolute()) << image;
  fs::current_path(o);
  const auto again = test::RunCli({"plan", "--config", "config.effective.json", "--out", out.File("replan"), "-q"});
  fs::current_path(cwd);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const nlohmann::json replan = nlohmann::json::parse(std::ifstream(fs::path(out.File("replan")) / "plan.json"));
  EXPECT_EQ(replan["config"]["images"], config["images"]);
}

// --vertical-datum egm96: every height of the DSM and of the clouds is the ellipsoidal one less the
// EGM96 undulation PROJ gives at its place (within 1 mm), and the files say so in their CRS.
TEST_F(DsmCli, WritesOrthometricHeightsAboveEgm96) {
  test::TempDir out;
  ASSERT_EQ(test::RunCli(Args(out.File("ellipsoid"))).exit_code, 0);
  const auto r = test::RunCli(Args(out.File("egm96"), {"--vertical-datum", "egm96"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const RasterDataset ellipsoidal(out.File("ellipsoid/dsm.tif")), orthometric(out.File("egm96/dsm.tif"));
  EXPECT_NE(orthometric.crs_wkt().find("EGM96 height"), std::string::npos) << orthometric.crs_wkt();
  EXPECT_EQ(ellipsoidal.crs_wkt().find("EGM96"), std::string::npos);
  const Image<float> a = ellipsoidal.Read<float>(), b = orthometric.Read<float>();
  const auto gt = *orthometric.geotransform();
  const nlohmann::json plan = nlohmann::json::parse(std::ifstream(fs::path(out.File("egm96")) / "plan.json"));
  const UtmZone zone = UtmZoneFromEpsg(plan["grid"]["epsg"].get<int>());
  const GeoidGrid geoid(VerticalDatum{"egm96"}.GridPath());
  std::int64_t cells = 0;
  double worst = 0;
  for (int y = 0; y < a.height(); y += 3) {
    for (int x = 0; x < a.width(); x += 3) {
      ASSERT_EQ(std::isnan(a(x, y)), std::isnan(b(x, y)));
      if (std::isnan(a(x, y))) continue;
      double lon = 0, lat = 0;
      UtmToGeodetic({gt[0] + (x + 0.5) * gt[1], gt[3] + (y + 0.5) * gt[5]}, zone, &lon, &lat);
      worst = std::max(worst, std::abs((a(x, y) - b(x, y)) - geoid.UndulationM(lon, lat)));
      ++cells;
    }
  }
  EXPECT_GT(cells, 1000);
  EXPECT_LT(worst, 2e-3) << "float32 heights: 1 mm of the lattice and the rounding of two values";
  const nlohmann::json report = nlohmann::json::parse(std::ifstream(fs::path(out.File("egm96")) / "report.json"));
  EXPECT_EQ(report["vertical_datum"]["name"], "egm96");
  EXPECT_EQ(report["crs"], "EPSG:" + std::to_string(zone.Epsg()) + "+5773");
  const std::string las = test::FileBytes(out.File("egm96/cloud.las"));
  EXPECT_NE(las.find("COMPD_CS[\"WGS 84 / UTM zone"), std::string::npos);
  EXPECT_NE(las.find("VERT_CS[\"EGM96 height\""), std::string::npos);
  EXPECT_NE(test::FileBytes(out.File("egm96/cloud.ply")).find("comment z height above the EGM96 geoid"),
            std::string::npos);
  // A geoid grid that is not there: I/O, before any work.
  const auto missing = test::RunCli(Args(out.File("missing"), {"--vertical-datum", out.File("no_geoid.gtx")}));
  EXPECT_EQ(missing.exit_code, 8) << missing.err;
  EXPECT_NE(missing.err.find("no_geoid.gtx"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(out.File("missing")));
}

// --epsg lays the grid in any projected CRS in metres: here NAD83 / Florida GDL Albers (an equal-area
// conic) over the Jacksonville scene, against the default UTM run and the truth (both in UTM; eval
// warps the DSM onto the truth's grid).
TEST_F(DsmCli, LaysItsGridInAnyProjectedCrs) {
  test::TempDir out;
  ASSERT_EQ(test::RunCli(Args(out.File("utm"))).exit_code, 0);
  const auto r = test::RunCli(Args(out.File("albers"), {"--epsg", "3086"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const RasterDataset dsm(out.File("albers/dsm.tif"));
  EXPECT_NE(dsm.crs_wkt().find("Florida GDL Albers"), std::string::npos) << dsm.crs_wkt();
  EXPECT_EQ((*dsm.geotransform())[1], 0.5);
  const nlohmann::json plan = nlohmann::json::parse(std::ifstream(out.File("albers/plan.json")));
  EXPECT_EQ(plan["grid"]["epsg"], 3086);
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(out.File("albers/report.json")))["crs"], "EPSG:3086");
  EXPECT_NE(test::FileBytes(out.File("albers/cloud.las")).find("PROJCS[\"NAD83 / Florida GDL Albers\""),
            std::string::npos);
  EXPECT_NE(test::FileBytes(out.File("albers/cloud.ply")).find("comment crs EPSG:3086"), std::string::npos);
  const auto eval = [&](const std::string& dsm_file, const std::string& truth) {
    const auto e = test::RunCli({"eval", "dsm", "--dsm", dsm_file, "--gt", truth, "--json", "-q"});
    EXPECT_EQ(e.exit_code, 0) << e.err;
    return nlohmann::json::parse(e.out);
  };
  // The two runs' DSMs agree: no shift between them beyond a fraction of a cell (a wrong conversion
  // would be one), heights within the bilinear warp's centimetre.
  const nlohmann::json between = eval(out.File("albers/dsm.tif"), out.File("utm/dsm.tif"));
  std::printf("Albers DSM against the UTM DSM: shift (%.3f, %.3f) m, median |dZ| %.3f m, completeness %.3f\n",
              between["registration"]["dx_m"].get<double>(), between["registration"]["dy_m"].get<double>(),
              between["median_abs_dz_m"].get<double>(), between["completeness"].get<double>());
  EXPECT_LT(std::abs(between["registration"]["dx_m"].get<double>()), 0.1);
  EXPECT_LT(std::abs(between["registration"]["dy_m"].get<double>()), 0.1);
  EXPECT_LT(between["median_abs_dz_m"].get<double>(), 0.05);
  EXPECT_GT(between["completeness"].get<double>(), 0.95);
  // And score alike against the truth.
  const nlohmann::json utm = eval(out.File("utm/dsm.tif"), F("gt/dsm.tif"));
  const nlohmann::json albers = eval(out.File("albers/dsm.tif"), F("gt/dsm.tif"));
  std::printf("against the truth: UTM median |dZ| %.3f m, completeness %.3f; Albers %.3f m, %.3f\n",
              utm["median_abs_dz_m"].get<double>(), utm["completeness"].get<double>(),
              albers["median_abs_dz_m"].get<double>(), albers["completeness"].get<double>());
  EXPECT_NEAR(albers["median_abs_dz_m"].get<double>(), utm["median_abs_dz_m"].get<double>(), 0.02);
  EXPECT_NEAR(albers["completeness"].get<double>(), utm["completeness"].get<double>(), 0.01);

  // A CRS made for elsewhere, and codes that are no grid's: invalid input, nothing written.
  const auto france = test::RunCli(Args(out.File("france"), {"--epsg", "2154"}));
  EXPECT_EQ(france.exit_code, 3) << france.err;
  EXPECT_NE(france.err.find("outside the area of use of EPSG:2154 (RGF93 v1 / Lambert-93)"), std::string::npos)
      << france.err;
  EXPECT_FALSE(fs::exists(out.File("france")));
  const auto geographic = test::RunCli(Args(out.File("geographic"), {"--epsg", "4326"}));
  EXPECT_EQ(geographic.exit_code, 3) << geographic.err;
  EXPECT_NE(geographic.err.find("not a projected CRS"), std::string::npos) << geographic.err;
  EXPECT_FALSE(fs::exists(out.File("geographic")));
}

TEST_F(DsmCli, FillsHolesOnlyWhereTheDsmWasEmpty) {
  test::TempDir out;
  const std::string o = out.File("run");
  ASSERT_EQ(test::RunCli(Args(o)).exit_code, 0);
  const Image<float> before = RasterDataset(fs::path(o) / "dsm.tif").Read<float>();
  EXPECT_FALSE(fs::exists(fs::path(o) / "filled.tif"));
  const auto filled_run = test::RunCli(Args(o, {"--resume", "--fill-holes"}));
  ASSERT_EQ(filled_run.exit_code, 0) << filled_run.err;
  const Image<float> after = RasterDataset(fs::path(o) / "dsm.tif").Read<float>();
  const Image<std::uint8_t> flags = RasterDataset(fs::path(o) / "filled.tif").Read<std::uint8_t>();
  const Image<std::uint16_t> count = RasterDataset(fs::path(o) / "count.tif").Read<std::uint16_t>();
  ASSERT_EQ(after.width(), before.width());
  ASSERT_EQ(after.height(), before.height());
  std::int64_t filled = 0;
  for (int y = 0; y < after.height(); ++y) {
    for (int x = 0; x < after.width(); ++x) {
      ASSERT_EQ(flags(x, y) == 255, std::isnan(after(x, y))) << x << " " << y;  // nodata: no height
      if (flags(x, y) == 1) {
        ++filled;
        ASSERT_TRUE(std::isnan(before(x, y))) << x << " " << y;
        ASSERT_TRUE(std::isfinite(after(x, y))) << x << " " << y;
        ASSERT_EQ(count(x, y), 0);
      } else {
        ASSERT_TRUE(after(x, y) == before(x, y) || (std::isnan(after(x, y)) && std::isnan(before(x, y))))
            << x << " " << y;
      }
    }
  }
  std::printf("tiny scene, 3 views: %lld cells filled\n", static_cast<long long>(filled));
  EXPECT_GT(filled, 0);
  const nlohmann::json config = nlohmann::json::parse(std::ifstream(fs::path(o) / "config.effective.json"));
  EXPECT_TRUE(config["fusion"]["fill_holes"].get<bool>());
}

TEST_F(DsmCli, ResumesOverwritesAndRefusesAnExistingFolder) {
  test::TempDir out;
  const std::string o = out.File("run");
  ASSERT_EQ(test::RunCli(Args(o)).exit_code, 0);
  std::ifstream first_file(fs::path(o) / "dsm.tif", std::ios::binary);
  const std::string first((std::istreambuf_iterator<char>(first_file)), std::istreambuf_iterator<char>());
  const auto again = test::RunCli(Args(o));
  EXPECT_EQ(again.exit_code, 3);
  EXPECT_NE(again.err.find("--resume"), std::string::npos) << again.err;
  const auto resumed = test::RunCli(Args(o, {"--resume", "--json"}));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const nlohmann::json report = nlohmann::json::parse(resumed.out);
  for (const auto& t : report["tiles"]) EXPECT_EQ(t["status"], "skipped") << t.dump();
  std::ifstream second_file(fs::path(o) / "dsm.tif", std::ios::binary);
  const std::string second((std::istreambuf_iterator<char>(second_file)), std::istreambuf_iterator<char>());
  EXPECT_EQ(first, second) << "a resumed run fuses the same points";
  // Another configuration in the same folder: refused on resume, accepted with --overwrite.
  EXPECT_EQ(test::RunCli(Args(o, {"--resume", "--resolution", "1"})).exit_code, 3);
  const auto over = test::RunCli(Args(o, {"--overwrite", "--resolution", "1", "--json"}));
  ASSERT_EQ(over.exit_code, 0) << over.err;
  const nlohmann::json over_report = nlohmann::json::parse(over.out);  // not a temporary: the loop reads into it
  for (const auto& t : over_report["tiles"]) EXPECT_EQ(t["status"], "done");
}

TEST_F(DsmCli, ResumeRecomputesTheJobsOfAViewThatChangedAndSaysSo) {
  test::TempDir out;
  std::vector<std::string> args = {"dsm"};
  for (int v = 0; v < 3; ++v) {
    const std::string copy = out.File("view_0" + std::to_string(v) + ".ntf");
    fs::copy_file(F("view_0" + std::to_string(v) + ".ntf"), copy);
    args.push_back(copy);
  }
  // Heights given: the plan reads no pixels, so a view's new pixels leave it as it was.
  const std::string o = out.File("run");
  const nlohmann::json manifest = nlohmann::json::parse(std::ifstream(F("manifest.json")));
  const double h0 = manifest["scene"]["height_range_m"][0], h1 = manifest["scene"]["height_range_m"][1];
  args.insert(args.end(), {"--out", o, "--height-range", std::to_string(h0 - 2), std::to_string(h1 + 2)});
  const auto first = test::RunCli(args);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  std::vector<std::string> resume = args;
  resume.insert(resume.end(), {"--resume", "--json"});
  // The same files: every job reused.
  const auto same = test::RunCli(resume);
  ASSERT_EQ(same.exit_code, 0) << same.err;
  const nlohmann::json same_report = nlohmann::json::parse(same.out);  // not a temporary: the loop reads into it
  for (const auto& t : same_report["tiles"]) EXPECT_NE(t["status"], "done") << t.dump();
  // view_01 rewritten (a new modification time): its jobs run again, the others are reused.
  std::map<std::string, fs::file_time_type> fused_before;
  for (const auto& e : fs::directory_iterator(fs::path(o) / "fused")) {
    if (e.path().extension() == ".tile") fused_before[e.path().string()] = fs::last_write_time(e.path());
  }
  ASSERT_FALSE(fused_before.empty());
  fs::last_write_time(args[2], fs::last_write_time(args[2]) + std::chrono::seconds(5));
  const auto changed = test::RunCli(resume);
  ASSERT_EQ(changed.exit_code, 0) << changed.err;
  EXPECT_NE(changed.err.find("changed since it ran: run again"), std::string::npos) << changed.err;
  const nlohmann::json plan = nlohmann::json::parse(std::ifstream(fs::path(o) / "plan.json"));
  std::map<std::string, bool> uses_view_01;
  for (const auto& j : plan["jobs"]) uses_view_01[j["name"]] = j["images"][0] == 1 || j["images"][1] == 1;
  int redone = 0, reused = 0;
  const nlohmann::json changed_report = nlohmann::json::parse(changed.out);
  for (const auto& t : changed_report["tiles"]) {
    if (t["status"] == "outside") continue;
    if (uses_view_01[t["name"]]) {
      EXPECT_EQ(t["status"], "done") << t.dump();
      ++redone;
    } else {
      EXPECT_EQ(t["status"], "skipped") << t.dump();
      ++reused;
    }
  }
  EXPECT_GT(redone, 0);
  EXPECT_GT(reused, 0);
  // The fusion tiles those jobs reach are fused again, not reused from their old points.
  for (const auto& [tile, time] : fused_before) EXPECT_NE(fs::last_write_time(tile), time) << tile << " reused";
  // A plan made before the change is not run on the changed view.
  const std::string staged = out.File("staged");
  std::vector<std::string> plan_args = args;
  plan_args[0] = "plan";
  plan_args[std::find(plan_args.begin(), plan_args.end(), "--out") - plan_args.begin() + 1] = staged;
  ASSERT_EQ(test::RunCli(plan_args).exit_code, 0);
  fs::last_write_time(args[3], fs::last_write_time(args[3]) + std::chrono::seconds(5));
  const auto refused = test::RunCli({"run", staged, "-q"});
  EXPECT_EQ(refused.exit_code, 3) << refused.err;
  EXPECT_NE(refused.err.find("inputs changed since the plan was made (" + args[3] + ")"), std::string::npos)
      << refused.err;
}

TEST_F(DsmCli, ResourceFailuresFailTheRunWithTheirExitCode) {
  // A file-size limit (ulimit -f): the first job's points cannot be written. Not a killed process (SIGXFSZ),
  // not a run that counts failed tiles and exits 0: exit 8 naming the write, no output.
  test::TempDir out;
  const std::string o = out.File("run");
  const auto small_files = test::RunCliWithLimit(Args(o), RLIMIT_FSIZE, 64 * 1024);
  EXPECT_EQ(small_files.exit_code, 8) << small_files.err;
  EXPECT_NE(small_files.err.find("job "), std::string::npos) << small_files.err;
  EXPECT_TRUE(NoOutputs(o));
  // An address-space limit the matcher cannot fit in: exit 9, no output (the run needs about 260 MB of
  // address space, the program alone about 210 MB to start). AddressSanitizer reserves
  // terabytes of shadow memory at start, so a sanitized satstereo cannot start under any such limit.
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "an address-space limit (RLIMIT_AS) cannot hold an AddressSanitizer build";
#endif
  const std::string m = out.File("memory");
  const auto small_memory = test::RunCliWithLimit(Args(m, {"--threads", "1"}), RLIMIT_AS, 245ull * 1024 * 1024);
  EXPECT_EQ(small_memory.exit_code, 9) << small_memory.err;
  EXPECT_TRUE(NoOutputs(m));
}

TEST_F(DsmCli, AbsurdThreadCountsAreCappedAndRepeatedPairsRunOnce) {
  // 100000 threads crashed inside libgomp; 0 means all of them.
  test::TempDir out;
  std::vector<std::string> loud = Args(out.File("many"), {"--threads", "100000"});
  std::erase(loud, std::string("-q"));  // the cap is a note, not a warning: -q silences it
  const auto many = test::RunCli(loud);
  ASSERT_EQ(many.exit_code, 0) << many.err;
  EXPECT_NE(many.err.find("100000 threads asked: capped at"), std::string::npos) << many.err;
  EXPECT_EQ(test::RunCli(Args(out.File("all"), {"--threads", "0"})).exit_code, 0);
  // One pair given three times, in both orders: one job.
  std::ofstream(out.File("pairs.json")) << R"({"pairs": [[0, 1], [0, 1], [1, 0]], "threads": 100000})";
  const auto once = test::RunCli(Args(out.File("once"), {"--config", out.File("pairs.json"), "--json"}));
  ASSERT_EQ(once.exit_code, 0) << once.err;
  EXPECT_NE(once.err.find("pairs: 2 given again (in either order), each runs once"), std::string::npos) << once.err;
  const nlohmann::json report = nlohmann::json::parse(once.out);
  const nlohmann::json plan = nlohmann::json::parse(std::ifstream(out.File("once/plan.json")));
  EXPECT_EQ(report["jobs"]["total"], plan["tiles"].size()) << report["jobs"].dump();  // one pair per tile
}

TEST_F(DsmCli, BadInputsGiveTheirExitCodesAndNoOutput) {
  test::TempDir out;
  const auto expect = [&](const std::vector<std::string>& args, int code, const std::string& needle) {
    const std::string o = args[std::find(args.begin(), args.end(), "--out") - args.begin() + 1];
    const auto r = test::RunCli(args);
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.err;
    EXPECT_TRUE(NoOutputs(o)) << o;
    // A run that fails before any job finished leaves no folder behind: the next run needs no --overwrite.
    EXPECT_FALSE(fs::exists(o)) << o << " was left behind";
  };
  const std::string a = F("view_00.ntf"), b = F("view_01.ntf");
  // A missing file, an image without RPC, a single image, the same image twice.
  expect({"dsm", a, F("missing.ntf"), "--out", out.File("1"), "-q"}, 8, "missing.ntf");
  // A missing file behind an option is an I/O error too (it was a usage error, exit 2).
  expect({"dsm", a, b, "--dem", F("missing_dem.tif"), "--out", out.File("1b"), "-q"}, 8,
         "input file not found: " + F("missing_dem.tif"));
  expect({"dsm", a, F("gt/dsm.tif"), "--out", out.File("2"), "-q"}, 4, "dsm.tif");
  expect({"dsm", a, "--out", out.File("3"), "-q"}, 3, "two images");
  expect({"dsm", a, a, "--out", out.File("4"), "-q"}, 5, "too little parallax");
  // Values out of their field's range are usage errors (exit 2), named with the range.
  expect({"dsm", a, b, "--resolution", "-1", "--out", out.File("r1"), "-q"}, 2, "must be in [0, 1000], got -1");
  expect({"dsm", a, b, "--resolution", "nan", "--out", out.File("r2"), "-q"}, 2, "must be a finite number");
  expect({"dsm", a, b, "--max-pairs", "-1", "--out", out.File("r3"), "-q"}, 2, "must be a whole number >= 0");
  expect({"dsm", a, b, "--threads", "2e9", "--out", out.File("r4"), "-q"}, 2, "must be a whole number >= 0, got 2e9");
  // An RPC of another place (the Pléiades pair's) and an AOI outside every image.
  SATSTEREO_DATA_OR_SKIP(pleiades, "s2p_pleiades/input_pair/img_01.tif");
  WriteRpcText(out.File("elsewhere_rpc.txt"), ReadImageRpc(pleiades));
  expect({"dsm", a, b + ":" + out.File("elsewhere_rpc.txt"), "--out", out.File("5"), "-q"}, 6, "");
  expect({"dsm", a, b, "--aoi", "10", "10", "10.01", "10.01", "--out", out.File("6"), "-q"}, 6, "outside every image");
  expect({"dsm", a, b, "--aoi", "0", "0", "1", "1", "--out", out.File("6a"), "-q"}, 6, "outside every image");
  // An RPC whose denominator vanishes inside its volume: the checks of `rpc check` refuse it (it gave 7,
  // "did not converge", or 6).
  RpcModel vanishing = ReadImageRpc(b);
  vanishing.samp.den = {};
  vanishing.samp.den[0] = 1.0;
  vanishing.samp.den[1] = 2.0;  // 1 + 2 L vanishes at L = -0.5
  WriteRpcText(out.File("vanishing_rpc.txt"), vanishing);
  expect({"dsm", a, b + ":" + out.File("vanishing_rpc.txt"), "--out", out.File("6b"), "-q"}, 4,
         "vanishing_rpc.txt: the RPC is unusable");
  // A corrupt (truncated) NITF.
  {
    std::ifstream in(b, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(out.File("truncated.ntf"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  expect({"dsm", a, out.File("truncated.ntf"), "--out", out.File("7"), "-q"}, 8, "truncated.ntf");
  // An output folder that cannot be created (under a file).
  std::ofstream(out.File("file")) << "x";
  const auto unwritable = test::RunCli({"dsm", a, b, "--out", out.File("file") + "/run", "-q"});
  EXPECT_EQ(unwritable.exit_code, 8) << unwritable.err;
  // An empty --out (it was the current folder, past the existing-folder check), refused before any work.
  for (const char* verb : {"dsm", "plan"}) {
    const auto r = test::RunCli({verb, a, b, "--out", ""});  // not quiet: any planning would show
    EXPECT_EQ(r.exit_code, 3) << verb << ": " << r.err;
    EXPECT_NE(r.err.find("the output folder is empty"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("plan:"), std::string::npos) << verb << " planned first: " << r.err;
    EXPECT_FALSE(std::filesystem::exists("plan.json"));
  }
  // Tiles too large for the memory budget: refused by the plan's estimate (exit 9), before any job.
  std::ofstream(out.File("big_tiles.json")) << R"({"tile_size_px": 8192, "memory_budget_mb": 256})";
  expect({"dsm", a, b, "--config", out.File("big_tiles.json"), "--out", out.File("m"), "-q"}, 9,
         "tiles of 8192 px need about");
  // An unknown configuration key.
  std::ofstream(out.File("config.json")) << R"({"resolution_m": 0.5, "matchng": {}})";
  expect({"dsm", a, b, "--config", out.File("config.json"), "--out", out.File("8"), "-q"}, 3, "matchng");
  // A value out of its set: the key is named.
  std::ofstream(out.File("cost.json")) << R"({"matching": {"cost": "census7x7"}})";
  expect({"dsm", a, b, "--config", out.File("cost.json"), "--out", out.File("8b"), "-q"}, 3, "matching.cost");
  std::ofstream(out.File("gamma.json")) << R"({"matching": {"p2_gamma": -1}})";
  expect({"dsm", a, b, "--config", out.File("gamma.json"), "--out", out.File("8c"), "-q"}, 3, "matching.p2_gamma");
  // A full disk: a 300 kB file-size limit (SIGXFSZ ignored, so writes fail with EFBIG).
  const std::string full = out.File("9");
  const std::string command = "trap '' XFSZ; ulimit -f 300; exec '" + test::CliPath() + "' dsm '" + a + "' '" + b +
                              "' --out '" + full + "' -q 2>'" + out.File("full.err") + "'";
  const int status = std::system(("bash -c \"" + command + "\"").c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 8);
  EXPECT_TRUE(NoOutputs(full));
}

}  // namespace
}  // namespace satstereo
