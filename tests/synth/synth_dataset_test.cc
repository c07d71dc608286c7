// The synthetic dataset as a user reads it back from its files: RPCs that send the ground-truth
// points to their pixels, metadata that `satstereo info` reads as the manifest says, labels that
// agree with the ground truth through the RPC, the same bytes for a seed on 1 and 2 threads, and
// seasons that change vegetation only.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "satstereo/core/error.h"
#include "satstereo/eval/visibility_maps.h"
#include "satstereo/geo/utm.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/synth/dataset.h"
#include "satstereo/synth/render.h"
#include "test_support.h"

namespace satstereo {
namespace {

namespace fs = std::filesystem;

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::string Bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class TinyDataset : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>();
    SynthOptions o;
    o.preset = "tiny";
    o.seed = 5;
    summary_ = GenerateDataset(o, dir_->path());
    manifest_ = ReadJson(dir_->File("manifest.json"));
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static std::unique_ptr<test::TempDir> dir_;
  static SynthSummary summary_;
  static nlohmann::json manifest_;
};
std::unique_ptr<test::TempDir> TinyDataset::dir_;
SynthSummary TinyDataset::summary_;
nlohmann::json TinyDataset::manifest_;

// The cells a UInt8 map on the truth's grid marks (visible, sunlit): the sum of its 0 / 1 values.
std::int64_t CellsSet(const Image<std::uint8_t>& map) {
  std::int64_t count = 0;
  for (int y = 0; y < map.height(); ++y)
    for (int x = 0; x < map.width(); ++x) count += map(x, y);
  return count;
}

UtmZone ZoneOf(const nlohmann::json& manifest) {
  const std::string crs = manifest["scene"]["crs"];
  return UtmZoneFromEpsg(std::stoi(crs.substr(5)));
}

TEST_F(TinyDataset, ManifestListsEveryFile) {
  ASSERT_EQ(manifest_["views"].size(), 3u);
  for (const std::string key : {"dsm", "dtm", "ndsm", "labels"}) {
    EXPECT_TRUE(fs::exists(dir_->File(manifest_["ground_truth"][key].get<std::string>()))) << key;
  }
  for (const auto& v : manifest_["views"]) {
    for (const std::string key : {"image", "labels", "points", "visible", "sunlit"}) {
      EXPECT_TRUE(fs::exists(dir_->File(v[key]))) << v[key];
    }
    EXPECT_GE(v["incidence_deg"].get<double>(), 5.0);
    EXPECT_LE(v["incidence_deg"].get<double>(), 40.0);
    EXPECT_LT(v["rpc_fit_max_px"].get<double>(), 0.01);
    EXPECT_EQ(v["pixels_without_ground_truth"].get<int>(), 0);
  }
  // The DSM holds buildings, trees and water of the scene.
  const RasterDataset labels(dir_->File("gt/labels.tif"));
  EXPECT_NE(labels.crs_wkt().find("UTM zone 17N"), std::string::npos);
  const Image<std::uint8_t> l = labels.Read<std::uint8_t>();
  int count[256] = {};
  for (int y = 0; y < l.height(); ++y)
    for (int x = 0; x < l.width(); ++x) ++count[l(x, y)];
  EXPECT_GT(count[2], 0);
  EXPECT_GT(count[5], 0);
  EXPECT_GT(count[6], 0);
}

// The visibility oracle on the truth's grid against the rendered pixels: the cells the pixels' centre
// rays hit are the cells the maps call seen, and every pair of views bounds what two views see.
TEST_F(TinyDataset, TheVisibilityMapsHoldTheCellsThePixelsSee) {
  const RasterDataset truth(dir_->File("gt/dsm.tif"));
  const auto gt = *truth.geotransform();
  for (const auto& v : manifest_["views"]) {
    const RasterDataset file(dir_->File(v["visible"]));
    ASSERT_EQ(file.width(), truth.width());
    ASSERT_EQ(file.height(), truth.height());
    EXPECT_EQ(*file.geotransform(), gt);
    const Image<std::uint8_t> seen = file.Read<std::uint8_t>();
    const std::int64_t count = CellsSet(seen);
    EXPECT_EQ(count, v["visible_cells"].get<std::int64_t>());
    const RasterDataset points(dir_->File(v["points"]));
    const Image<double> east = points.Read<double>(1), north = points.Read<double>(2), up = points.Read<double>(3);
    const Image<float> surface = truth.Read<float>();
    std::int64_t hit = 0, hit_seen = 0;
    for (int y = 0; y < east.height(); ++y) {
      for (int x = 0; x < east.width(); ++x) {
        const int i = static_cast<int>(std::floor((east(x, y) - gt[0]) / gt[1]));
        const int j = static_cast<int>(std::floor((north(x, y) - gt[3]) / gt[5]));
        // The pixels that see a cell's own surface; those on walls (a quarter of them at 39 degrees)
        // see no cell's height.
        if (!(std::abs(up(x, y) - surface(i, j)) < 0.5)) continue;
        ++hit;
        hit_seen += seen(i, j);
      }
    }
    ASSERT_GT(hit, east.width() * east.height() / 2);
    // The rest hit a hidden cell's edge beside the wall that hides its centre: a few per thousand.
    EXPECT_GT(static_cast<double>(hit_seen) / static_cast<double>(hit), 0.99) << v["name"];
    // A view sees more cells than its pixels hit (oblique pixels are longer than a cell on the ground).
    EXPECT_GT(count, hit / 2) << v["name"];
  }
  const VisibilityMaps every = ReadVisibilityMaps(dir_->File("manifest.json"), "");
  EXPECT_EQ(every.pairs.size(), 3u);
  std::int64_t differ = 0, two = 0;
  for (int y = 0; y < every.seen_by_two.height(); ++y) {
    for (int x = 0; x < every.seen_by_two.width(); ++x) {
      differ += every.seen_by_pair(x, y) != every.seen_by_two(x, y);
      two += every.seen_by_two(x, y);
    }
  }
  EXPECT_EQ(differ, 0);  // with every pair of views, "a pair sees it" is "two views see it"
  EXPECT_GT(two, truth.width() * truth.height() / 4);
  // Sunlit by a pair: seen by that pair, with the sun on the cell at both its views' dates.
  ASSERT_EQ(every.sunlit_by_view.size(), 3u);
  std::int64_t lit = 0, lit_unseen = 0, lit_wrong = 0;
  for (int y = 0; y < every.seen_by_pair.height(); ++y) {
    for (int x = 0; x < every.seen_by_pair.width(); ++x) {
      bool want = false;
      for (const auto& [a, b] : every.pairs) {
        want = want || (every.seen_by_view[a](x, y) && every.seen_by_view[b](x, y) && every.sunlit_by_view[a](x, y) &&
                        every.sunlit_by_view[b](x, y));
      }
      lit += every.sunlit_by_pair(x, y);
      lit_unseen += every.sunlit_by_pair(x, y) && !every.seen_by_pair(x, y);
      lit_wrong += (every.sunlit_by_pair(x, y) != 0) != want;
    }
  }
  EXPECT_EQ(lit_unseen, 0);
  EXPECT_EQ(lit_wrong, 0);
  EXPECT_GT(lit, two / 2);
  EXPECT_LT(lit, two);  // the buildings cast shadows
}

// Each view's sunlit map lies on the truth's grid, counts what the manifest says, and is where the
// image is bright: the ground the rendered pixels see in shadow is darker than the sunlit ground.
TEST_F(TinyDataset, TheSunlitMapsHoldTheImagesShadows) {
  const RasterDataset truth(dir_->File("gt/dsm.tif"));
  const auto gt = *truth.geotransform();
  const RasterDataset truth_labels(dir_->File("gt/labels.tif"));
  const Image<std::uint8_t> labels = truth_labels.Read<std::uint8_t>();
  for (const auto& v : manifest_["views"]) {
    const RasterDataset file(dir_->File(v["sunlit"]));
    ASSERT_EQ(file.width(), truth.width());
    ASSERT_EQ(file.height(), truth.height());
    EXPECT_EQ(*file.geotransform(), gt);
    const Image<std::uint8_t> lit = file.Read<std::uint8_t>();
    const std::int64_t count = CellsSet(lit);
    EXPECT_EQ(count, v["sunlit_cells"].get<std::int64_t>());
    EXPECT_LT(count, static_cast<std::int64_t>(lit.width()) * lit.height());
    const RasterDataset points(dir_->File(v["points"]));
    const Image<double> east = points.Read<double>(1), north = points.Read<double>(2);
    const Image<std::uint16_t> image = RasterDataset(dir_->File(v["image"])).Read<std::uint16_t>();
    double sum[2] = {0, 0};
    std::int64_t n[2] = {0, 0};
    for (int y = 0; y < east.height(); ++y) {
      for (int x = 0; x < east.width(); ++x) {
        const int i = static_cast<int>(std::floor((east(x, y) - gt[0]) / gt[1]));
        const int j = static_cast<int>(std::floor((north(x, y) - gt[3]) / gt[5]));
        if (i < 0 || j < 0 || i >= lit.width() || j >= lit.height() || labels(i, j) != 2) continue;  // ground
        sum[lit(i, j)] += image(x, y);
        ++n[lit(i, j)];
      }
    }
    ASSERT_GT(n[0], 100) << v["name"];
    ASSERT_GT(n[1], 1000) << v["name"];
    EXPECT_LT(sum[0] / n[0], 0.7 * sum[1] / n[1]) << v["name"];
  }
}

TEST_F(TinyDataset, TheNitfRpcSendsEveryGroundTruthPointToItsPixel) {
  const UtmZone zone = ZoneOf(manifest_);
  for (const auto& v : manifest_["views"]) {
    const RpcModel rpc = ReadImageRpc(dir_->File(v["image"]));
    const RasterDataset points(dir_->File(v["points"]));
    const Image<double> e = points.Read<double>(1), n = points.Read<double>(2), h = points.Read<double>(3);
    double worst = 0;
    std::int64_t checked = 0;
    for (int y = 0; y < e.height(); ++y) {
      for (int x = 0; x < e.width(); ++x) {
        if (!std::isfinite(e(x, y))) continue;
        double lon, lat;
        UtmToGeodetic({e(x, y), n(x, y)}, zone, &lon, &lat);
        const ImagePoint p = rpc.Project(lon, lat, h(x, y));
        worst = std::max(worst, std::hypot(p.col - x, p.row - y));
        ++checked;
      }
    }
    EXPECT_EQ(checked, static_cast<std::int64_t>(e.width()) * e.height());
    EXPECT_LT(worst, 0.01) << v["name"];
  }
}

TEST_F(TinyDataset, InfoReadsTheDatesAnglesAndRpcOfTheManifest) {
  for (const auto& v : manifest_["views"]) {
    const auto r = test::RunCli({"info", "--json", dir_->File(v["image"])});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto info = nlohmann::json::parse(r.out)["images"][0];
    EXPECT_EQ(info["acquisition_time"], v["datetime"]);
    EXPECT_EQ(info["bit_depth"], 11);
    EXPECT_TRUE(info["has_rpc"].get<bool>());
    // USE00A keeps tenths of a degree (hundredths for the obliquity).
    EXPECT_NEAR(info["sun_azimuth_deg"].get<double>(), v["sun_azimuth_deg"].get<double>(), 0.05);
    EXPECT_NEAR(info["sun_elevation_deg"].get<double>(), v["sun_elevation_deg"].get<double>(), 0.05);
    EXPECT_NEAR(info["satellite_obliquity_deg"].get<double>(), v["incidence_deg"].get<double>(), 0.005);
  }
}

TEST_F(TinyDataset, ImageLabelsAgreeWithTheGroundTruthLabelsThroughTheRpc) {
  const UtmZone zone = ZoneOf(manifest_);
  const RasterDataset gt_labels(dir_->File("gt/labels.tif")), gt_dsm(dir_->File("gt/dsm.tif"));
  const Image<std::uint8_t> labels = gt_labels.Read<std::uint8_t>();
  const Image<float> dsm = gt_dsm.Read<float>();
  const auto g = *gt_dsm.geotransform();
  for (const auto& v : manifest_["views"]) {
    const RpcModel rpc = ReadImageRpc(dir_->File(v["image"]));
    const Image<std::uint8_t> seen = RasterDataset(dir_->File(v["labels"])).Read<std::uint8_t>();
    const RasterDataset points(dir_->File(v["points"]));
    const Image<double> e = points.Read<double>(1), n = points.Read<double>(2), h = points.Read<double>(3);
    std::int64_t agree = 0, visible = 0;
    for (int j = 0; j < labels.height(); ++j) {
      for (int i = 0; i < labels.width(); ++i) {
        const double ce = g[0] + (i + 0.5) * g[1], cn = g[3] + (j + 0.5) * g[5];
        double lon, lat;
        UtmToGeodetic({ce, cn}, zone, &lon, &lat);
        const ImagePoint p = rpc.Project(lon, lat, dsm(i, j));
        const int x = static_cast<int>(std::lround(p.col)), y = static_cast<int>(std::lround(p.row));
        if (x < 0 || y < 0 || x >= seen.width() || y >= seen.height()) continue;
        // Visible: the pixel sees this cell's point (not something in front of it).
        if (std::hypot(e(x, y) - ce, n(x, y) - cn, h(x, y) - dsm(i, j)) > 0.6) continue;
        ++visible;
        agree += seen(x, y) == labels(i, j);
      }
    }
    ASSERT_GT(visible, 1000) << v["name"];
    EXPECT_GT(static_cast<double>(agree) / visible, 0.99) << v["name"] << ": " << agree << " of " << visible;
  }
}

TEST(SynthDataset, SameSeedSameBytesOnOneAndTwoThreads) {
  test::TempDir one, two;
  const auto a = test::RunCli(
      {"synth", "--out", one.path(), "--preset", "tiny", "--views", "2", "--seed", "9", "--threads", "1", "-q"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto b = test::RunCli(
      {"synth", "--out", two.path(), "--preset", "tiny", "--views", "2", "--seed", "9", "--threads", "2", "-q"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(one.path())) {
    if (entry.is_regular_file()) files.push_back(fs::relative(entry.path(), one.path()).string());
  }
  ASSERT_GE(files.size(), 11u);  // 4 ground truths, 3 files per view, the manifest
  for (const std::string& f : files)
    EXPECT_TRUE(Bytes(fs::path(one.path()) / f) == Bytes(fs::path(two.path()) / f)) << f;
  // Another seed is another city.
  test::TempDir three;
  ASSERT_EQ(test::RunCli({"synth", "--out", three.path(), "--preset", "tiny", "--views", "2", "--seed", "10", "-q"})
                .exit_code,
            0);
  EXPECT_FALSE(Bytes(fs::path(one.path()) / "gt/dsm.tif") == Bytes(fs::path(three.path()) / "gt/dsm.tif"));
}

TEST(SynthDataset, PointingErrorBiasesTheRpcByTheManifestsShift) {
  test::TempDir dir;
  SynthOptions o;
  o.preset = "tiny";
  o.views = 2;
  o.pointing_error_px = 3.0;
  GenerateDataset(o, dir.path());
  const nlohmann::json manifest = ReadJson(dir.File("manifest.json"));
  const UtmZone zone = ZoneOf(manifest);
  for (const auto& v : manifest["views"]) {
    const double bc = v["pointing_bias_px"][0], br = v["pointing_bias_px"][1];
    EXPECT_NEAR(std::hypot(bc, br), 3.0, 1e-9);
    const RpcModel rpc = ReadImageRpc(dir.File(v["image"]));
    const RasterDataset points(dir.File(v["points"]));
    const Image<double> e = points.Read<double>(1), n = points.Read<double>(2), h = points.Read<double>(3);
    double worst = 0;
    for (int y = 0; y < e.height(); y += 7) {
      for (int x = 0; x < e.width(); x += 7) {
        double lon, lat;
        UtmToGeodetic({e(x, y), n(x, y)}, zone, &lon, &lat);
        const ImagePoint p = rpc.Project(lon, lat, h(x, y));
        worst = std::max(worst, std::hypot(p.col - x - bc, p.row - y - br));
      }
    }
    EXPECT_LT(worst, 0.01);
  }
}

TEST(SynthRender, SeasonsChangeVegetationAndNothingElse) {
  CityOptions city;
  city.size_x_m = city.size_y_m = 120;
  city.max_building_m = 20;
  const Scene scene = GenerateCity(city, 3);
  const LocalEnuFrame frame({scene.center_lon_deg, scene.center_lat_deg, city.ground_h_m});
  const EnuToGridMap map(frame, scene.grid.zone, Eigen::Vector3d(-90, -90, -30), Eigen::Vector3d(90, 90, 40));
  // A near-nadir camera over the scene centre.
  PushbroomCamera cam;
  cam.position = Eigen::Vector3d(3e4, 1e4, 6e5);
  cam.velocity = Eigen::Vector3d(-800, -7400, 0);
  const Eigen::Vector3d z = -cam.position.normalized();
  const Eigen::Vector3d y = (cam.velocity - cam.velocity.dot(z) * z).normalized();
  cam.rotation.col(0) = y.cross(z);
  cam.rotation.col(1) = y;
  cam.rotation.col(2) = z;
  cam.focal_px = cam.position.norm() / 0.5;
  cam.line_rate_hz = 14800;
  cam.col0 = 90;
  cam.row0 = 90;
  ViewConditions summer;
  summer.sun = {135, 60};
  summer.month = 7;
  ViewConditions winter = summer;
  winter.month = 1;
  RenderOptions options;
  const RenderedView a = RenderView(scene, cam, map, 180, 180, summer, options);
  const RenderedView b = RenderView(scene, cam, map, 180, 180, winter, options);
  // Vegetation (canopy and grass) seen by any of a pixel's rays (its centre and the renderer's 2 x 2
  // supersamples), grown by the blur's reach.
  const SceneRayCaster caster(scene, map);
  Image<std::uint8_t> vegetation(180, 180, 0);
  for (int py = 0; py < 180; ++py) {
    for (int px = 0; px < 180; ++px) {
      bool any = false;
      for (const auto& [ox, oy] : {std::pair{0.0, 0.0}, {-0.25, -0.25}, {0.25, -0.25}, {-0.25, 0.25}, {0.25, 0.25}}) {
        Eigen::Vector3d o, d, hit;
        cam.Ray(px + ox, py + oy, &o, &d);
        if (!caster.Cast(o, d, &hit, 1e-3)) continue;
        const int i = static_cast<int>(std::lround(scene.grid.ColumnOf(hit.x())));
        const int j = static_cast<int>(std::lround(scene.grid.RowOf(hit.y())));
        const auto m = static_cast<Material>(scene.material(i, j));
        any = any || m == Material::kCanopy || m == Material::kGrass;
      }
      if (!any) continue;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx)
          if (px + dx >= 0 && py + dy >= 0 && px + dx < 180 && py + dy < 180) vegetation(px + dx, py + dy) = 1;
    }
  }
  std::int64_t elsewhere_changed = 0, elsewhere = 0, canopy = 0;
  double canopy_change = 0;
  for (int py = 0; py < 180; ++py) {
    for (int px = 0; px < 180; ++px) {
      const int change = std::abs(static_cast<int>(a.image(px, py)) - static_cast<int>(b.image(px, py)));
      if (!vegetation(px, py)) {
        ++elsewhere;
        elsewhere_changed += change != 0;
      }
      if (a.labels(px, py) == us3d::kHighVegetation) {
        ++canopy;
        canopy_change += change;
      }
    }
  }
  ASSERT_GT(elsewhere, 1000);
  ASSERT_GT(canopy, 100);
  EXPECT_EQ(elsewhere_changed, 0);
  EXPECT_GT(canopy_change / canopy, 40.0);  // leaf-off crowns are much brighter
}

TEST(SynthDataset, ACustomSceneOneBoxOnFlatGround) {
  Scene scene = MakeFlatScene(2.35, 48.85, 110, 110, 0.5, 60.0);  // Paris, zone 31N
  Building box;
  box.footprint = Footprint{0, 0, 10, 7, 0.2};
  box.height_m = 12;
  AddBuilding(&scene, box);
  test::TempDir dir;
  SynthOptions o;
  o.preset = "tiny";
  o.views = 2;
  o.aoi_m = 60;
  const SynthSummary summary = GenerateDataset(scene, o, dir.path());
  ASSERT_EQ(summary.views.size(), 2u);
  const nlohmann::json manifest = ReadJson(dir.File("manifest.json"));
  EXPECT_EQ(manifest["scene"]["crs"], "EPSG:32631");
  for (const auto& v : manifest["views"]) {
    const RasterDataset points(dir.File(v["points"]));
    const Image<double> h = points.Read<double>(3);
    const Image<std::uint8_t> labels = RasterDataset(dir.File(v["labels"])).Read<std::uint8_t>();
    // Every pixel sees the ground (60 m), the roof (72 m) or a wall between them.
    std::int64_t roof = 0, ground = 0;
    for (int y = 0; y < h.height(); ++y) {
      for (int x = 0; x < h.width(); ++x) {
        ASSERT_TRUE(h(x, y) >= 60 - 1e-6 && h(x, y) <= 72 + 1e-6) << h(x, y);
        if (std::abs(h(x, y) - 72) < 1e-6) {
          ++roof;
          EXPECT_EQ(labels(x, y), us3d::kBuilding);
        }
        ground += std::abs(h(x, y) - 60) < 1e-6;
      }
    }
    // The roof is 20 x 14 m: 1120 px at 0.5 m, fewer seen obliquely.
    EXPECT_GT(roof, 700);
    EXPECT_LT(roof, 1200);
    EXPECT_GT(ground, 5000);
  }
  // A scene too small for its AOI is refused, naming the sizes.
  o.aoi_m = 105;
  EXPECT_THROW(GenerateDataset(scene, o, dir.File("small")), Error);
}

TEST(SynthCli, BadPresetAndUnwritableOutputHaveTheirExitCodes) {
  EXPECT_EQ(test::RunCli({"synth", "--out", "/tmp/x", "--preset", "huge"}).exit_code, 2);
  test::TempDir dir;
  { std::ofstream(dir.File("a_file")) << "x"; }
  const auto r = test::RunCli({"synth", "--out", dir.File("a_file") + "/sub", "--preset", "tiny", "-q"});
  EXPECT_EQ(r.exit_code, 8) << r.err;
  EXPECT_NE(r.err.find("a_file"), std::string::npos) << r.err;
}

TEST(SynthCli, NoFolderOrAFolderThatHoldsFilesIsRefusedUnlessOverwrite) {
  // --out "" wrote into the current folder; into an earlier city it replaced manifest.json silently.
  const auto empty = test::RunCli({"synth", "--out", "", "--preset", "tiny", "-q"});
  EXPECT_EQ(empty.exit_code, 3) << empty.err;
  EXPECT_NE(empty.err.find("the output folder is empty"), std::string::npos) << empty.err;
  test::TempDir dir;
  ASSERT_EQ(test::RunCli({"synth", "--out", dir.path(), "--preset", "tiny", "--views", "2", "-q"}).exit_code, 0);
  const std::string manifest = test::FileBytes(dir.File("manifest.json"));
  const auto again =
      test::RunCli({"synth", "--out", dir.path(), "--preset", "tiny", "--views", "2", "--seed", "4", "-q"});
  EXPECT_EQ(again.exit_code, 3) << again.err;
  EXPECT_NE(again.err.find("--overwrite"), std::string::npos) << again.err;
  EXPECT_EQ(test::FileBytes(dir.File("manifest.json")), manifest);
  const auto replaced = test::RunCli(
      {"synth", "--out", dir.path(), "--preset", "tiny", "--views", "2", "--seed", "4", "--overwrite", "-q"});
  EXPECT_EQ(replaced.exit_code, 0) << replaced.err;
  EXPECT_NE(test::FileBytes(dir.File("manifest.json")), manifest);
}

}  // namespace
}  // namespace satstereo
