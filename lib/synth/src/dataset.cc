#include "satstereo/synth/dataset.h"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "satstereo/core/error.h"
#include "satstereo/io/geotiff_writer.h"
#include "satstereo/io/image_metadata_json.h"
#include "satstereo/io/json_file.h"
#include "satstereo/io/nitf_writer.h"
#include "satstereo/io/options_json.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rpc/rpc_from_camera.h"
#include "satstereo/synth/ground_map.h"
#include "satstereo/synth/pushbroom_camera.h"
#include "satstereo/synth/visibility.h"

namespace satstereo {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kMaxIncidenceDeg = 40.0;

// Civil date of a day count from 1970-01-01 (Howard Hinnant's algorithm).
void CivilFromDays(long z, int* year, int* month, int* day) {
  z += 719468;
  const long era = (z >= 0 ? z : z - 146096) / 146097;
  const long doe = z - era * 146097;
  const long yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const long doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const long mp = (5 * doy + 2) / 153;
  *day = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  *month = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  *year = static_cast<int>(yoe + era * 400 + (*month <= 2 ? 1 : 0));
}

std::string Idatim(const AcquisitionTime& t) {
  char text[32];
  std::snprintf(text, sizeof(text), "%04d%02d%02d%02d%02d%02d", t.year, t.month, t.day, t.hour, t.minute,
                static_cast<int>(t.second));
  return text;
}

}  // namespace

bool SynthOptions::Check(std::string* why) const {
  if (preset != "tiny" && preset != "small" && preset != "us3d" && preset != "city") {
    return *why = "unknown preset '" + preset + "' (tiny, small, us3d, city)", false;
  }
  if (views < 0 || views > 64) return *why = "views must be in [2, 64] (0: the preset's)", false;
  if (views == 1) return *why = "one view makes no stereo: ask for 2 or more", false;
  if (!(pointing_error_px >= 0 && pointing_error_px <= 50)) return *why = "pointing error must be in [0, 50] px", false;
  if (aoi_m < 0 || gsd_m < 0 || max_building_m < 0 || years < 0)
    return *why = "negative size, GSD, height or years", false;
  if (gsd_m > 0 && aoi_m > 0 && aoi_m / gsd_m > 20000) return *why = "the AOI is more than 20000 px wide", false;
  return render.Check(why);
}

SynthOptions SynthOptions::Resolved() const {
  std::string why;
  if (!Check(&why)) throw Error(ErrorCategory::kInvalidInput, "synth: " + why);
  SynthOptions o = *this;
  struct Preset {
    double aoi, gsd, height;
    int views, years;
  };
  const Preset p = preset == "tiny"    ? Preset{100, 0.5, 20, 3, 1}
                   : preset == "small" ? Preset{700, 0.5, 80, 8, 2}
                   : preset == "city"  ? Preset{2000, 0.5, 80, 12, 2}
                                       : Preset{2048 * 0.3, 0.3, 80, 12, 2};
  if (o.aoi_m == 0) o.aoi_m = p.aoi;
  if (o.gsd_m == 0) o.gsd_m = p.gsd;
  if (o.max_building_m == 0) o.max_building_m = p.height;
  if (o.views == 0) o.views = p.views;
  if (o.years == 0) o.years = p.years;
  return o;
}

Scene GenerateSceneFor(const SynthOptions& options) {
  const SynthOptions o = options.Resolved();
  // The AOI plus a margin that every oblique ray of the AOI's pixels lands in.
  double margin = o.max_building_m * std::tan(kMaxIncidenceDeg * kDeg) + 25.0;  // + terrain and water
  CityOptions city;
  city.resolution_m = o.gsd_m;
  city.max_building_m = o.max_building_m;
  // A large AOI has more relief than the margin holds: the scene is grown until it does (the tiny
  // and small presets fit at once, so their scenes stay as they were).
  for (int attempt = 0;; ++attempt) {
    city.size_x_m = city.size_y_m = o.aoi_m + 2 * margin;
    Scene scene = GenerateCity(city, o.seed * 7919 + 1);
    const double relief = scene.max_height_m - scene.min_height_m;
    const double needed_margin = relief * std::tan(kMaxIncidenceDeg * kDeg) + 5.0;
    if (needed_margin <= margin || attempt == 3) return scene;
    margin = needed_margin + 10.0;
  }
}

SynthSummary GenerateDataset(const SynthOptions& options, const std::string& out_dir, const Progress& progress) {
  progress.Report(0.0, "scene");
  return GenerateDataset(GenerateSceneFor(options), options, out_dir, progress);
}

namespace {

// Every ray of the AOI's pixels must land in the grid: the AOI plus the parallax of the tallest
// point at the largest incidence.
void CheckSceneHoldsAoi(const Scene& scene, const SynthOptions& o) {
  const double relief = scene.max_height_m - scene.min_height_m;
  const double needed = o.aoi_m + 2 * (relief * std::tan(kMaxIncidenceDeg * kDeg) + 5.0);
  const double have = std::min(scene.grid.width, scene.grid.height) * scene.grid.resolution_m;
  if (have < needed) {
    throw Error(ErrorCategory::kInvalidInput, "synth: the scene (" + std::to_string(have) + " m) is too small for a " +
                                                  std::to_string(o.aoi_m) + " m AOI with " + std::to_string(relief) +
                                                  " m of relief (needs " + std::to_string(needed) + " m)");
  }
}

void MakeOutputFolder(const std::string& out_dir, bool overwrite) {
  std::error_code ec;
  if (out_dir.empty()) throw Error(ErrorCategory::kInvalidInput, "synth: the output folder is empty (\"\")");
  if (std::filesystem::is_directory(out_dir, ec) && !std::filesystem::is_empty(out_dir, ec) && !overwrite) {
    throw Error(ErrorCategory::kInvalidInput,
                out_dir + ": the folder holds files: synth writes into a new or empty folder (--overwrite: replace)");
  }
  std::filesystem::create_directories(std::filesystem::path(out_dir) / "gt", ec);
  if (ec) throw Error(ErrorCategory::kIo, out_dir + ": cannot create the output folder: " + ec.message());
}

// gt/{dsm,dtm,ndsm,labels}.tif.
void WriteGroundTruth(const Scene& scene, const GeoReference& geo, const std::string& out_dir) {
  GeoTiffOptions f32;
  f32.nodata = std::numeric_limits<double>::quiet_NaN();
  Image<float> ndsm(scene.grid.width, scene.grid.height);
  for (int j = 0; j < scene.grid.height; ++j) {
    for (int i = 0; i < scene.grid.width; ++i) ndsm(i, j) = scene.dsm(i, j) - scene.dtm(i, j);
  }
  const std::filesystem::path gt = std::filesystem::path(out_dir) / "gt";
  WriteGeoTiff<float>((gt / "dsm.tif").string(), scene.dsm.view(), geo, f32);
  WriteGeoTiff<float>((gt / "dtm.tif").string(), scene.dtm.view(), geo, f32);
  WriteGeoTiff<float>((gt / "ndsm.tif").string(), ndsm.view(), geo, f32);
  WriteGeoTiff<std::uint8_t>((gt / "labels.tif").string(), scene.labels.view(), geo);
}

// The AOI's ground volume (lon / lat box of the AOI, heights of the scene) for the RPC fits.
GroundVolume AoiVolume(const Scene& scene, const SynthOptions& o) {
  GroundVolume volume;
  double lon[4], lat[4];
  const double a = 0.5 * o.aoi_m + 10;
  const double corners[4][2] = {{-a, -a}, {a, -a}, {a, a}, {-a, a}};
  for (int k = 0; k < 4; ++k) {
    UtmToGeodetic({scene.center_e + corners[k][0], scene.center_n + corners[k][1]}, scene.grid.zone, &lon[k], &lat[k]);
  }
  volume.min_lon_deg = *std::min_element(lon, lon + 4);
  volume.max_lon_deg = *std::max_element(lon, lon + 4);
  volume.min_lat_deg = *std::min_element(lat, lat + 4);
  volume.max_lat_deg = *std::max_element(lat, lat + 4);
  volume.min_h_m = std::floor(scene.min_height_m - 5);
  volume.max_h_m = std::ceil(scene.max_height_m + 5);
  return volume;
}

// The stored RPC against the physical (biased) camera over the volume: its RMS and worst residual;
// Error(kNumericalFailure) from 0.01 px.
void MeasureRpcFit(const GeodeticPushbroom& camera, const RpcModel& rpc, const GroundVolume& volume, SynthView* sv) {
  double sum2 = 0, worst = 0;
  int count = 0;
  for (int a = 0; a < 17; ++a) {
    for (int b = 0; b < 17; ++b) {
      for (int c = 0; c < 7; ++c) {
        const GeodeticPoint g{volume.min_lon_deg + (a + 0.5) / 17 * (volume.max_lon_deg - volume.min_lon_deg),
                              volume.min_lat_deg + (b + 0.5) / 17 * (volume.max_lat_deg - volume.min_lat_deg),
                              volume.min_h_m + (c + 0.5) / 7 * (volume.max_h_m - volume.min_h_m)};
        const ImagePoint want = camera(g), got = rpc.Project(g.lon_deg, g.lat_deg, g.h_m);
        const double e = std::hypot(got.col - want.col, got.row - want.row);
        sum2 += e * e;
        worst = std::max(worst, e);
        ++count;
      }
    }
  }
  sv->rpc_rms_px = std::sqrt(sum2 / count);
  sv->rpc_max_px = worst;
  if (!(worst < 0.01)) {
    throw Error(ErrorCategory::kNumericalFailure,
                sv->name + ": the RPC misses the physical camera by " + std::to_string(worst) + " px (>= 0.01)");
  }
}

// A view's files (the NITF, labels, points, visible and sunlit cells) in `dir`.
void WriteViewFiles(const std::filesystem::path& dir, const SynthView& sv, const RenderedView& rendered,
                    const Image<std::uint8_t>& visible, const NitfOptions& nitf, const std::string& crs,
                    const GeoReference& geo) {
  WriteNitf((dir / sv.image).string(), rendered.image.view(), nitf);
  GeoReference image_geometry;  // pixel grid of the image, no CRS
  GeoTiffOptions plain;         // read whole, never streamed: no overviews
  plain.cloud_optimized = false;
  WriteGeoTiff<std::uint8_t>((dir / sv.labels).string(), rendered.labels.view(), image_geometry, plain);
  GeoTiffOptions points = plain;
  points.nodata = std::numeric_limits<double>::quiet_NaN();
  points.metadata = {{"POINT_CRS", crs}, {"BANDS", "easting northing ellipsoidal_height"}};
  WriteGeoTiff<double>((dir / sv.points).string(),
                       {rendered.east.view(), rendered.north.view(), rendered.height.view()}, image_geometry, points);
  WriteGeoTiff<std::uint8_t>((dir / sv.visible).string(), visible.view(), geo);
  WriteGeoTiff<std::uint8_t>((dir / sv.sunlit).string(), rendered.sunlit.view(), geo);
}

nlohmann::json Manifest(const Scene& scene, const SynthOptions& o, const GroundVolume& volume, const std::string& crs,
                        double map_error_m, double construction_day, const nlohmann::json& views) {
  nlohmann::json manifest;
  manifest["generator"] = "satstereo synth";
  manifest["preset"] = o.preset;
  manifest["seed"] = o.seed;
  manifest["pointing_error_px"] = o.pointing_error_px;
  manifest["pixel_convention"] = "RPC00B: centre of the first pixel at (0, 0)";
  manifest["scene"] = {{"crs", crs},
                       {"utm_zone", scene.grid.zone.Name()},
                       {"resolution_m", scene.grid.resolution_m},
                       {"origin", {scene.grid.origin_e, scene.grid.origin_n}},
                       {"size", {scene.grid.width, scene.grid.height}},
                       {"center_lon_lat", {scene.center_lon_deg, scene.center_lat_deg}},
                       {"aoi_utm",
                        {scene.center_e - 0.5 * o.aoi_m, scene.center_n - 0.5 * o.aoi_m, scene.center_e + 0.5 * o.aoi_m,
                         scene.center_n + 0.5 * o.aoi_m}},
                       {"aoi_lonlat", {volume.min_lon_deg, volume.min_lat_deg, volume.max_lon_deg, volume.max_lat_deg}},
                       {"height_range_m", {scene.min_height_m, scene.max_height_m}},
                       {"buildings", scene.buildings.size()},
                       {"trees", scene.trees.size()},
                       {"enu_to_utm_map_error_m", map_error_m}};
  manifest["ground_truth"] = {
      {"dsm", "gt/dsm.tif"}, {"dtm", "gt/dtm.tif"}, {"ndsm", "gt/ndsm.tif"}, {"labels", "gt/labels.tif"}};
  manifest["labels"] = {{"2", "ground"}, {"5", "high vegetation"}, {"6", "building"},
                        {"9", "water"},  {"17", "bridge"},         {"65", "unlabeled"}};
  manifest["views"] = views;
  if (scene.construction_building >= 0) {
    // Where the site is, so that an evaluation can score it alone: the building's footprint (its four
    // corners in the CRS) and the first day it stands.
    const Footprint& f = scene.buildings[static_cast<std::size_t>(scene.construction_building)].footprint;
    const double c = std::cos(f.angle_rad), s = std::sin(f.angle_rad);
    nlohmann::json corners = nlohmann::json::array();
    for (const auto& [u, v] : {std::pair{1, 1}, std::pair{-1, 1}, std::pair{-1, -1}, std::pair{1, -1}}) {
      const double x = f.cx + u * f.half_length * c - v * f.half_width * s;
      const double y = f.cy + u * f.half_length * s + v * f.half_width * c;
      corners.push_back({scene.center_e + x, scene.center_n + y});
    }
    int year = 0, month = 0, day = 0;
    CivilFromDays(static_cast<long>(std::ceil(construction_day)), &year, &month, &day);
    char built[16];
    std::snprintf(built, sizeof(built), "%04d-%02d-%02d", year, month, day);
    manifest["construction_site"] = {
        {"footprint", corners},
        {"built_from", built},
        {"note", "views before built_from see the site's ground (labelled ground), those from it the building"}};
  }
  return manifest;
}

}  // namespace

SynthSummary GenerateDataset(const Scene& scene, const SynthOptions& options, const std::string& out_dir,
                             const Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  const SynthOptions o = options.Resolved();
  CheckSceneHoldsAoi(scene, o);
  MakeOutputFolder(out_dir, options.overwrite);
  std::mt19937_64 rng(o.seed);
  auto uniform = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  // The ENU frame's origin: the scene centre on its ground.
  const double frame_h = scene.dtm(scene.grid.width / 2, scene.grid.height / 2);
  SynthSummary summary;
  summary.grid_width = scene.grid.width;
  summary.grid_height = scene.grid.height;

  const std::string crs = "EPSG:" + std::to_string(scene.grid.zone.Epsg());
  GeoReference geo;
  geo.geotransform = {scene.grid.origin_e,     scene.grid.resolution_m, 0, scene.grid.origin_n, 0,
                      -scene.grid.resolution_m};
  geo.crs = crs;
  WriteGroundTruth(scene, geo, out_dir);

  const LocalEnuFrame frame({scene.center_lon_deg, scene.center_lat_deg, frame_h});
  const double half = 0.5 * std::max(scene.grid.width, scene.grid.height) * scene.grid.resolution_m + 30;
  const EnuToGridMap map(frame, scene.grid.zone, Eigen::Vector3d(-half, -half, scene.min_height_m - 10 - frame_h),
                         Eigen::Vector3d(half, half, scene.max_height_m + 10 - frame_h));
  const GroundVolume volume = AoiVolume(scene, o);

  nlohmann::json views = nlohmann::json::array();
  const long first_day = 16436;  // 2015-01-01
  const double construction_day = first_day + 365.0 * o.years * 0.5;
  std::future<void> writing;       // the previous view's files
  std::unique_ptr<Scene> unbuilt;  // UnbuiltScene, made for the first view before the site's day
  for (int v = 0; v < o.views; ++v) {
    Progress view_progress = progress.Sub(0.05 + 0.95 * v / o.views, 0.05 + 0.95 * (v + 1) / o.views);
    view_progress.Report(0.0, "view");
    SynthView sv;
    char name[32];
    std::snprintf(name, sizeof(name), "view_%02d", v);
    sv.name = name;
    const long day = first_day + static_cast<long>(uniform(0, 365.0 * o.years));
    CivilFromDays(day, &sv.time.year, &sv.time.month, &sv.time.day);
    // About 10:30 local solar time, as sun-synchronous imaging satellites pass.
    const double hours = std::fmod(10.5 + uniform(-0.4, 0.4) - scene.center_lon_deg / 15.0 + 48.0, 24.0);
    sv.time.hour = static_cast<int>(hours);
    sv.time.minute = static_cast<int>((hours - sv.time.hour) * 60);
    sv.time.second = std::floor(((hours - sv.time.hour) * 60 - sv.time.minute) * 60);
    sv.incidence_deg = uniform(5, kMaxIncidenceDeg);
    sv.satellite_azimuth_deg = uniform(0, 360);
    const double heading = 188 + uniform(-6, 6);  // descending, sun-synchronous
    const double bias_angle = uniform(0, 2 * std::numbers::pi);
    sv.bias_col_px = o.pointing_error_px * std::cos(bias_angle);
    sv.bias_row_px = o.pointing_error_px * std::sin(bias_angle);
    const double utc = sv.time.hour + sv.time.minute / 60.0 + sv.time.second / 3600.0;
    sv.sun = SunPosition(sv.time.year, sv.time.month, sv.time.day, utc, scene.center_lon_deg, scene.center_lat_deg);
    sv.construction_done = day >= construction_day;

    PushbroomCamera camera = SatelliteCamera(sv.incidence_deg, sv.satellite_azimuth_deg, heading, o.gsd_m);
    // The image window: the AOI's projection at the ground height, starting at pixel (0, 0).
    FrameSquare(o.aoi_m, &camera, &sv.width, &sv.height);

    // The RPC of the (biased) camera, as the NITF will store it, and its residual.
    GeodeticPushbroom geodetic{&camera, &frame, sv.bias_col_px, sv.bias_row_px};
    RpcFitOptions fit;
    fit.rpc00b_normalization = true;
    const RpcModel rpc = RoundedForRpc00b(FitRpcToCamera(geodetic, volume, fit));
    MeasureRpcFit(geodetic, rpc, volume, &sv);
    view_progress.Report(0.1, "render");

    ViewConditions conditions;
    conditions.sun = sv.sun;
    conditions.month = sv.time.month;
    conditions.construction_done = sv.construction_done;
    conditions.seed = o.seed * 1000003 + static_cast<std::uint64_t>(v);
    conditions.haze = uniform(0.01, 0.04);
    conditions.water_glint = uniform(0.0, 0.03);
    // A view before the site was built sees its ground (the truth is the finished building).
    if (!sv.construction_done && !unbuilt) unbuilt = std::make_unique<Scene>(UnbuiltScene(scene));
    const Scene& seen = sv.construction_done ? scene : *unbuilt;
    auto rendered =
        std::make_shared<RenderedView>(RenderView(seen, camera, map, sv.width, sv.height, conditions, o.render));
    sv.missed_pixels = rendered->missed_pixels;
    // The oracle's visibility: the truth cells this view sees, by the renderer's own ray casting.
    auto visible = std::make_shared<Image<std::uint8_t>>(VisibleCells(seen, camera, map, sv.width, sv.height));
    for (int j = 0; j < visible->height(); ++j) {
      for (int i = 0; i < visible->width(); ++i) sv.visible_cells += (*visible)(i, j);
    }
    for (int j = 0; j < rendered->sunlit.height(); ++j) {
      for (int i = 0; i < rendered->sunlit.width(); ++i) sv.sunlit_cells += rendered->sunlit(i, j);
    }
    view_progress.Report(0.85, "write");

    // Angle to north: from the image's up direction to north, clockwise.
    const ImagePoint c0 = camera.Project(Eigen::Vector3d::Zero());
    const ImagePoint c1 = camera.Project(Eigen::Vector3d(0, 10, 0));  // ENU north is true north;
    sv.angle_to_north_deg = std::atan2(c1.col - c0.col, -(c1.row - c0.row)) / kDeg;
    sv.gsd_m = o.gsd_m;
    NitfOptions nitf;
    nitf.bits_per_pixel = o.render.bits;
    nitf.idatim = Idatim(sv.time);
    nitf.file_datetime = nitf.idatim;  // same seed, same bytes
    nitf.has_rpc = true;
    nitf.rpc = rpc;
    nitf.tres.push_back({"USE00A", Use00aTre(sv.angle_to_north_deg, o.gsd_m, sv.incidence_deg, sv.sun.elevation_deg,
                                             std::fmod(sv.sun.azimuth_deg, 360.0))});
    sv.image = sv.name + ".ntf";
    sv.labels = sv.name + "_labels.tif";
    sv.points = sv.name + "_points.tif";
    sv.visible = sv.name + "_visible.tif";
    sv.sunlit = sv.name + "_sunlit.tif";
    // The files are written while the next view renders (the writers compress on one core).
    if (writing.valid()) writing.get();
    writing = std::async(std::launch::async, [rendered, visible, nitf, sv, dir = std::filesystem::path(out_dir), crs,
                                              geo] { WriteViewFiles(dir, sv, *rendered, *visible, nitf, crs, geo); });
    views.push_back(RecordToJson(sv));
    summary.views.push_back(sv);
  }

  if (writing.valid()) writing.get();
  summary.manifest = (std::filesystem::path(out_dir) / "manifest.json").string();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  WriteJsonFile(summary.manifest, Manifest(scene, o, volume, crs, map.max_error_m(), construction_day, views));
  progress.Report(1.0, "done");
  return summary;
}

}  // namespace satstereo
