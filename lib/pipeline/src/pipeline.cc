#include "satstereo/pipeline/pipeline.h"

#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>

#include "satstereo/core/error.h"
#include "satstereo/core/log.h"
#include "satstereo/geo/geoid.h"
#include "satstereo/io/json_file.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/mvs/fusion_files.h"
#include "satstereo/mvs/label_consistency.h"
#include "satstereo/mvs/pair_selection_json.h"
#include "satstereo/mvs/point_cloud_file.h"
#include "satstereo/mvs/view_files.h"
#include "satstereo/pipeline/preview.h"
#include "satstereo/rectify/ground_truth_disparity.h"
#include "satstereo/sgm/intensity_step.h"

namespace satstereo {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

// The files of a finished run, each staged then moved into place.
const char* const kOutputs[] = {"dsm.tif",   "labels.tif",  "count.tif",   "spread.tif",           "filled.tif",
                                "cloud.ply", "preview.png", "report.json", "config.effective.json"};

// The configuration that decides the jobs' results: a resumed run must have the same.
nlohmann::json PlanKey(const PipelineConfig& config) {
  nlohmann::json j = PipelineConfigToJson(config);
  j.erase("threads");
  j.erase("write_cloud");
  j.erase("fusion");        // fusion reruns every time
  j.erase("flat_regions");  // and so does what follows it
  return j;
}

void PrepareOutputFolder(const std::string& out_dir, const PipelineConfig& config, const PipelineRunOptions& o) {
  std::error_code ec;
  const bool exists = fs::exists(out_dir, ec);
  if (exists && !fs::is_directory(out_dir, ec)) {
    throw Error(ErrorCategory::kIo, out_dir + ": exists and is not a folder");
  }
  const bool empty = !exists || fs::is_empty(out_dir, ec);
  if (!empty && !o.resume && !o.overwrite) {
    throw Error(
        ErrorCategory::kInvalidInput,
        out_dir + ": the output folder exists: use --resume to reuse its finished tiles or --overwrite to start over");
  }
  if (!empty && o.overwrite) {
    for (const char* name : kOutputs) fs::remove(fs::path(out_dir) / name, ec);
    fs::remove_all(fs::path(out_dir) / "tiles", ec);
    fs::remove(fs::path(out_dir) / "tiles.json", ec);
    fs::remove_all(fs::path(out_dir) / ".staging", ec);
  }
  if (!empty && o.resume && !o.overwrite) {
    const fs::path plan = fs::path(out_dir) / "tiles.json";
    if (fs::exists(plan, ec)) {
      std::ifstream in(plan);
      nlohmann::json old;
      try {
        old = nlohmann::json::parse(in);
      } catch (const nlohmann::json::exception&) {
        throw Error(ErrorCategory::kIo, plan.string() + ": not a readable plan: use --overwrite");
      }
      if (old.value("config", nlohmann::json()) != PlanKey(config)) {
        throw Error(ErrorCategory::kInvalidInput, out_dir +
                                                      ": the folder holds a run of another configuration: use "
                                                      "--overwrite, or another folder");
      }
    }
  }
  fs::create_directories(fs::path(out_dir) / "tiles", ec);
  if (ec) throw Error(ErrorCategory::kIo, out_dir + ": cannot create the output folder: " + ec.message());
  // Writable? (a read-only folder must fail here, before any work)
  const fs::path probe = fs::path(out_dir) / ".write_test";
  {
    std::ofstream test(probe);
    if (!test) throw Error(ErrorCategory::kIo, out_dir + ": the output folder is not writable");
  }
  fs::remove(probe, ec);
}

// The AOI in UTM (bounds of the lon/lat box's edges) and its zone.
struct Aoi {
  UtmZone zone;
  UtmBounds utm;
  GroundVolume lonlat;
};

UtmBounds UtmBoundsOf(const GroundVolume& v, const UtmZone& zone) {
  UtmBounds b{1e300, 1e300, -1e300, -1e300};
  for (int i = 0; i <= 8; ++i) {
    for (int j = 0; j <= 8; ++j) {
      if (i != 0 && i != 8 && j != 0 && j != 8) continue;
      const double lon = v.min_lon_deg + (v.max_lon_deg - v.min_lon_deg) * i / 8.0;
      const double lat = v.min_lat_deg + (v.max_lat_deg - v.min_lat_deg) * j / 8.0;
      const UtmPoint p = GeodeticToUtm(lon, lat, zone);
      b.min_e = std::min(b.min_e, p.easting_m);
      b.max_e = std::max(b.max_e, p.easting_m);
      b.min_n = std::min(b.min_n, p.northing_m);
      b.max_n = std::max(b.max_n, p.northing_m);
    }
  }
  return b;
}

GroundVolume LonLatOf(const UtmBounds& b, const UtmZone& zone, double min_h, double max_h) {
  GroundVolume v{1e300, -1e300, 1e300, -1e300, min_h, max_h};
  for (const auto& [e, n] : {std::pair{b.min_e, b.min_n}, {b.max_e, b.min_n}, {b.min_e, b.max_n}, {b.max_e, b.max_n}}) {
    double lon = 0, lat = 0;
    UtmToGeodetic({e, n}, zone, &lon, &lat);
    v.min_lon_deg = std::min(v.min_lon_deg, lon);
    v.max_lon_deg = std::max(v.max_lon_deg, lon);
    v.min_lat_deg = std::min(v.min_lat_deg, lat);
    v.max_lat_deg = std::max(v.max_lat_deg, lat);
  }
  return v;
}

Aoi ResolveAoi(const PipelineConfig& c, const std::vector<ViewInfo>& views, double min_h, double max_h) {
  Aoi aoi;
  if (c.aoi_utm) {
    aoi.zone = UtmZoneFromEpsg(c.utm_epsg);
    const auto& a = *c.aoi_utm;
    aoi.utm = {a[0], a[1], a[2], a[3]};
    aoi.lonlat = LonLatOf(aoi.utm, aoi.zone, min_h, max_h);
    return aoi;
  }
  aoi.lonlat =
      c.aoi_lonlat
          ? GroundVolume{(*c.aoi_lonlat)[0], (*c.aoi_lonlat)[2], (*c.aoi_lonlat)[1], (*c.aoi_lonlat)[3], min_h, max_h}
          : StereoFootprint(views, 0.5 * (min_h + max_h), min_h, max_h);
  const double lon = 0.5 * (aoi.lonlat.min_lon_deg + aoi.lonlat.max_lon_deg);
  const double lat = 0.5 * (aoi.lonlat.min_lat_deg + aoi.lonlat.max_lat_deg);
  aoi.zone = c.utm_epsg ? UtmZoneFromEpsg(c.utm_epsg) : UtmZoneOf(lon, lat);
  aoi.utm = UtmBoundsOf(aoi.lonlat, aoi.zone);
  return aoi;
}

// Ground distance of one pixel of the first image at the AOI centre.
double GroundSampleDistance(const ViewInfo& v, const GroundVolume& aoi) {
  const double lon = 0.5 * (aoi.min_lon_deg + aoi.max_lon_deg), lat = 0.5 * (aoi.min_lat_deg + aoi.max_lat_deg);
  const double h = 0.5 * (aoi.min_h_m + aoi.max_h_m);
  const ImagePoint p = v.rpc.Project(lon, lat, h);
  double lon1 = 0, lat1 = 0, lon2 = 0, lat2 = 0;
  v.rpc.Localize(p.col + 1, p.row, h, &lon1, &lat1);
  v.rpc.Localize(p.col, p.row + 1, h, &lon2, &lat2);
  const double m_lat = 111320.0, m_lon = 111320.0 * std::cos(lat * std::numbers::pi / 180);
  const double gx = std::hypot((lon1 - lon) * m_lon, (lat1 - lat) * m_lat);
  const double gy = std::hypot((lon2 - lon) * m_lon, (lat2 - lat) * m_lat);
  return std::sqrt(gx * gy);
}

struct Plan {
  std::vector<std::array<double, 4>> tiles;  // core boxes
  std::vector<PairFigures> pairs;            // the pairs used, best first
  std::vector<PipelineJob> jobs;
  double tile_m = 0, margin_m = 0, gsd_m = 0;
  int tile_px = 0;
};

// The left-image window of a UTM box at the heights, clipped; empty when the image does not see it.
TileWindow WindowOf(const RpcModel& rpc, int width, int height, const std::array<double, 4>& box, const UtmZone& zone,
                    double min_h, double max_h) {
  std::vector<GeodeticPoint> points;
  for (int i = 0; i <= 2; ++i) {
    for (int j = 0; j <= 2; ++j) {
      double lon = 0, lat = 0;
      UtmToGeodetic({box[0] + (box[2] - box[0]) * i / 2.0, box[1] + (box[3] - box[1]) * j / 2.0}, zone, &lon, &lat);
      points.push_back({lon, lat, min_h});
      points.push_back({lon, lat, max_h});
    }
  }
  return WindowOfGroundPoints(rpc, width, height, points, 32);
}

struct Inputs {
  const PipelineConfig* config = nullptr;
  std::vector<ImageSpec> specs;
  std::vector<ViewInfo> views;
  Aoi aoi;
  double min_h = 0, max_h = 0;  // for windows (the given range, the DEM's, or the RPCs' guess)
  std::unique_ptr<DsmSurface> dem;
  std::unique_ptr<GeoidGrid> geoid;
  bool jobs_use_run_heights = false;  // one tile: the run's SIFT heights are the tile's
  std::string height_source;
  // The SIFT matches of the run's heights (full-image pixels of height_pair's images): with one tile,
  // that pair's job measures its pointing correction on them instead of matching again.
  std::array<int, 2> height_pair{-1, -1};
  std::vector<PointMatch> height_matches;
  int pairs = 0;  // the pairs of the run (MatchingConfig::many_pairs)
};

// `left_step`: the left crop's median horizontal step (MatchingConfig::p2_gamma is in its units).
SgmOptions MatchOptions(const PipelineConfig& c, const Rectification& r, int budget_mb, double left_step, int pairs) {
  SgmOptions o;
  o.min_disparity = r.min_disparity;
  o.max_disparity = r.max_disparity;
  o.aggregation = c.matching.method == "mgm" ? Aggregation::kMgm : Aggregation::kSgm;
  MatchingCostFromName(c.matching.cost, &o.cost);  // checked by PipelineConfig::Check
  o.paths = c.matching.paths;
  o.p1 = c.matching.p1;
  o.p2 = c.matching.p2;
  // At least one grey level: a flat crop (step 0) must not make every P2 P1.
  o.p2_gamma = c.matching.p2_gamma > 0.0 ? c.matching.p2_gamma * std::max(left_step, 1.0) : 0.0;
  o.refine_radius = c.matching.refine_radius;
  o.median_radius = c.matching.median_radius;
  o.lr_max_difference_px = c.matching.lr_max_difference_px;
  o.uniqueness_percent =
      pairs >= c.matching.many_pairs ? c.matching.uniqueness_percent_many_pairs : c.matching.uniqueness_percent;
  o.speckle_max_size = c.matching.speckle_max_size;
  o.memory_budget_mb = budget_mb;
  return o;
}

// PipelineConfig::label_consistency: the job's points against the label windows of the other views
// around its tile (at its rectification's heights).
LabelConsistencySummary CheckLabels(const Inputs& in, const PipelineJob& job, const Rectification& r,
                                    PointCloud* points) {
  const PipelineConfig& c = *in.config;
  if (c.labels.empty() || c.label_consistency.labels.empty()) return {};
  std::vector<Image<std::uint8_t>> windows;
  windows.reserve(in.views.size());
  std::vector<LabelledView> views;
  for (std::size_t v = 0; v < in.views.size(); ++v) {
    if (static_cast<int>(v) == job.first) continue;  // the labels' own view
    const ViewInfo& view = in.views[v];
    const TileWindow w = WindowOf(view.rpc, view.width, view.height, job.core_utm, in.aoi.zone, r.min_h_m, r.max_h_m);
    if (w.width == 0) continue;
    windows.push_back(RasterDataset(c.labels[v]).Read<std::uint8_t>(1, PixelWindow{w.x, w.y, w.width, w.height}));
    views.push_back({&view.rpc, windows.back().view(), w.x, w.y});
  }
  return FilterByLabelConsistency(views, c.label_consistency, points);
}

JobStatus RunJob(const Inputs& in, const PipelineJob& job, const PipelineHooks& hooks, int budget_mb,
                 const std::string& folder) {
  const auto start = Clock::now();
  const PipelineConfig& c = *in.config;
  JobStatus status;
  const ViewInfo& left = in.views[static_cast<std::size_t>(job.first)];
  const ViewInfo& right = in.views[static_cast<std::size_t>(job.second)];
  TileRectifyRequest q;
  q.tile = WindowOf(left.rpc, left.width, left.height, job.core_utm, in.aoi.zone, in.min_h, in.max_h);
  if (q.tile.width == 0) {
    status.status = "outside";
    status.reason = left.name + " does not see the tile";
    return status;
  }
  // The window of the core box widened by the overlap, in pixels.
  const int o = c.tile_overlap_px;
  const int x0 = std::max(0, q.tile.x - o), y0 = std::max(0, q.tile.y - o);
  q.tile = TileWindow{x0, y0, std::min(left.width, q.tile.x + q.tile.width + o) - x0,
                      std::min(left.height, q.tile.y + q.tile.height + o) - y0};
  q.has_height_range = c.height_range.has_value() || in.jobs_use_run_heights;
  if (c.height_range) {
    q.min_h = (*c.height_range)[0];
    q.max_h = (*c.height_range)[1];
  } else if (in.jobs_use_run_heights) {
    q.min_h = in.min_h;
    q.max_h = in.max_h;
  }
  q.dem = in.dem.get();
  q.geoid = in.geoid.get();
  q.dem_name = c.dem;
  q.geoid_name = c.geoid;
  q.dem_margin_m = c.height_margin_m;
  q.correct_pointing = c.pointing_correction;
  std::vector<PointMatch> known_matches;
  if (in.jobs_use_run_heights && in.height_pair[0] == job.first && in.height_pair[1] == job.second) {
    q.image_matches = &in.height_matches;
  } else if (in.jobs_use_run_heights && in.height_pair[0] == job.second && in.height_pair[1] == job.first) {
    for (const PointMatch& m : in.height_matches) known_matches.push_back({m.x2, m.y2, m.x1, m.y1, m.h});
    q.image_matches = &known_matches;
  }
  const RasterDataset left_image(in.specs[static_cast<std::size_t>(job.first)].image);
  const RasterDataset right_image(in.specs[static_cast<std::size_t>(job.second)].image);
  std::unique_ptr<RasterDataset> labels;
  if (!c.labels.empty()) {
    labels = std::make_unique<RasterDataset>(c.labels[static_cast<std::size_t>(job.first)]);
    q.left_labels = labels.get();
  }
  auto t = Clock::now();
  const auto rectify = [&](const TileRectifyRequest& request) {
    return hooks.rectify ? hooks.rectify(job, request)
                         : RectifyTile(left_image, right_image, left.rpc, right.rpc, request);
  };
  std::string fallback;
  RectifiedTile tile;
  try {
    tile = rectify(q);
  } catch (const Error& e) {
    // Too few SIFT matches for the heights (little texture, very different views), or outliers that
    // widen the range past the matcher's limit: the run's own height range instead.
    const bool sift_failed =
        e.category() == ErrorCategory::kNoOverlap || e.category() == ErrorCategory::kOutOfMemoryBudget;
    if (!sift_failed || q.has_height_range || q.dem) throw;
    fallback = e.what();
    q.has_height_range = true;
    q.min_h = in.min_h;
    q.max_h = in.max_h;
    tile = rectify(q);
    tile.height_range_source =
        "the run's heights " + std::to_string(in.min_h) + " - " + std::to_string(in.max_h) + " m (" + fallback + ")";
  }
  status.seconds_rectify = Since(t);
  const Rectification& r = tile.rect;

  t = Clock::now();
  const SgmOptions sgm =
      MatchOptions(c, r, budget_mb, MedianHorizontalStep(tile.left.view(), tile.left_mask.view()), in.pairs);
  SemanticPrior prior;
  const bool use_labels = c.matching.use_labels && !tile.left_labels.empty();
  if (use_labels) prior.labels = tile.left_labels.view();
  prior.water_invalid = c.matching.prior_water_invalid;
  prior.relax_across_boundaries = c.matching.prior_relax_boundaries;
  DisparityMaps maps = hooks.match ? hooks.match(tile, sgm, use_labels ? &prior : nullptr)
                                   : MatchStereo(tile.left.view(), tile.right.view(), sgm, tile.left_mask.view(),
                                                 tile.right_mask.view(), {}, nullptr, use_labels ? &prior : nullptr);
  status.seconds_match = Since(t);

  t = Clock::now();
  Image<float> intensity(tile.left.width(), tile.left.height());
  for (int y = 0; y < intensity.height(); ++y) {
    for (int x = 0; x < intensity.width(); ++x) intensity(x, y) = tile.left(x, y);
  }
  for (int y = 0; y < maps.confidence.height(); ++y) {
    for (int x = 0; x < maps.confidence.width(); ++x) maps.confidence(x, y) = std::max(0.0f, maps.confidence(x, y));
  }
  TriangulationLayers layers;
  if (!tile.left_labels.empty()) layers.labels = tile.left_labels.view();
  layers.intensity = intensity.view();
  if (!maps.confidence.empty()) layers.confidence = maps.confidence.view();
  const StereoGeometry geometry{&left.rpc, &right.rpc, r.left_map, r.right_map, r.min_h_m, r.max_h_m};
  TriangulationSummary ts;
  const PointCloud all = TriangulateDisparity(geometry, maps.left.view(), in.aoi.zone,
                                              static_cast<std::uint16_t>(job.pair), layers, c.triangulation, &ts);
  // Keep the points of the core box only: each point belongs to one tile.
  PointCloud kept;
  kept.zone = all.zone;
  const auto& b = job.core_utm;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const double e = all.easting_m[i], n = all.northing_m[i];
    if (e < b[0] || e >= b[2] || n < b[1] || n >= b[3]) continue;
    kept.Add(e, n, all.height_m[i], all.label[i], all.intensity[i], all.confidence[i], all.residual_m[i],
             all.pair_id[i]);
  }
  status.seconds_triangulate = Since(t);
  t = Clock::now();
  const LabelConsistencySummary consistency = CheckLabels(in, job, r, &kept);
  status.seconds_label_check = Since(t);
  WritePointCloudFile((fs::path(folder) / "points.bin").string(), kept);
  status.status = "done";
  status.points = static_cast<std::int64_t>(kept.size());
  status.seconds = Since(start);
  status.details = {{"window", {r.tile.x, r.tile.y, r.tile.width, r.tile.height}},
                    {"crop", {r.width, r.height}},
                    {"disparity_range", {r.min_disparity, r.max_disparity}},
                    {"height_range", {r.min_h_m, r.max_h_m}},
                    {"height_range_source", tile.height_range_source},
                    {"residual_max_px", r.residual_max_px},
                    {"pointing",
                     {{"applied", tile.pointing.applied},
                      {"shift_px", tile.pointing.shift_px},
                      {"after_median_abs_px", tile.pointing.after_median_abs_px},
                      {"matches", tile.pointing.matches},
                      {"matches_from", tile.pointing_matches},
                      {"note", tile.pointing.note}}},
                    {"matching", maps.summary.BriefReport()},
                    {"p2_gamma", sgm.p2_gamma},
                    {"uniqueness_percent", sgm.uniqueness_percent},
                    {"semantic_prior", use_labels},
                    {"label_consistency", {{"checked", consistency.checked}, {"dropped", consistency.dropped}}},
                    {"triangulation",
                     {{"valid_disparities", ts.valid_disparities},
                      {"triangulated", ts.triangulated},
                      {"dropped_residual", ts.dropped_residual},
                      {"dropped_angle", ts.dropped_angle},
                      {"median_residual_m", ts.median_residual_m},
                      {"projection_fit_max_px", std::max(ts.left_fit_max_px, ts.right_fit_max_px)}}}};
  return status;
}

nlohmann::json StatusToJson(const JobStatus& s) {
  return {{"status", s.status},
          {"reason", s.reason},
          {"points", s.points},
          {"seconds", s.seconds},
          {"seconds_rectify", s.seconds_rectify},
          {"seconds_match", s.seconds_match},
          {"seconds_triangulate", s.seconds_triangulate},
          {"seconds_label_check", s.seconds_label_check},
          {"details", s.details}};
}

std::optional<JobStatus> FinishedJob(const std::string& folder) {
  std::error_code ec;
  const fs::path status = fs::path(folder) / "status.json";
  if (!fs::exists(status, ec) || !fs::exists(fs::path(folder) / "points.bin", ec)) return std::nullopt;
  try {
    std::ifstream in(status);
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("status") != "done") return std::nullopt;
    JobStatus s;
    s.status = "skipped";
    s.reason = "finished by an earlier run";
    s.points = j.at("points").get<std::int64_t>();
    s.details = j.value("details", nlohmann::json());
    return s;
  } catch (const std::exception&) {
    return std::nullopt;  // unreadable: run it again
  }
}

// The pairs to match: the given list (with their figures), else the selection's; `ranked` gets every
// pair's figures for the report.
std::vector<PairFigures> ChoosePairs(const PipelineConfig& config, const Inputs& in, PairSelection* ranked_out) {
  PairSelectionOptions selection = config.selection;
  if (!config.pairs.empty()) selection.max_pairs = 0;
  *ranked_out = SelectPairs(in.views, in.aoi.lonlat, selection);
  const PairSelection& ranked = *ranked_out;
  std::vector<PairFigures> pairs;
  if (!config.pairs.empty()) {
    for (const auto& p : config.pairs) {
      for (const PairFigures& f : ranked.pairs) {
        if ((f.first == p[0] && f.second == p[1]) || (f.first == p[1] && f.second == p[0])) {
          PairFigures chosen = f;
          chosen.first = p[0];
          chosen.second = p[1];
          chosen.selected = true;
          chosen.reason = "given";
          pairs.push_back(chosen);
        }
      }
    }
  } else {
    for (const int k : ranked.selected) pairs.push_back(ranked.pairs[static_cast<std::size_t>(k)]);
  }
  if (pairs.empty()) {
    std::string reasons;
    bool overlap = true;
    for (const PairFigures& f : ranked.pairs) {
      reasons +=
          (reasons.empty() ? "" : "; ") + in.views[f.first].name + " + " + in.views[f.second].name + ": " + f.reason;
      overlap = overlap && f.reason.rfind("overlap", 0) == 0;
    }
    throw Error(overlap ? ErrorCategory::kNoOverlap : ErrorCategory::kDegenerateGeometry,
                "no usable pair of images: " + reasons);
  }
  return pairs;
}

// The pair whose SIFT matches give the scene's heights: the best one of the selection (the heights
// are the scene's, whichever pairs are matched: a given pair of 7 degrees gave a range of 2.6 km),
// else the first given pair, else (the footprints measured at wrong heights can hide every overlap)
// the pair with the most overlap and enough parallax. None when no two images overlap at all.
std::optional<std::array<int, 2>> HeightPair(const PipelineConfig& config, const Inputs& in) {
  const PairSelection ranked = SelectPairs(in.views, in.aoi.lonlat, config.selection);
  if (!ranked.selected.empty()) {
    const PairFigures& f = ranked.pairs[static_cast<std::size_t>(ranked.selected.front())];
    return std::array<int, 2>{f.first, f.second};
  }
  if (!config.pairs.empty()) return config.pairs.front();
  const PairFigures* best = nullptr;
  for (const PairFigures& f : ranked.pairs) {
    if (f.overlap > 0 && f.intersection_deg >= config.selection.min_intersection_deg &&
        (!best || f.overlap > best->overlap)) {
      best = &f;
    }
  }
  if (!best) return std::nullopt;
  return std::array<int, 2>{best->first, best->second};
}

std::string Duration(double seconds) {
  char text[32];
  if (seconds < 90) {
    std::snprintf(text, sizeof(text), "%.0f s", seconds);
  } else {
    std::snprintf(text, sizeof(text), "%.0f min %02.0f s", std::floor(seconds / 60), std::fmod(seconds, 60));
  }
  return text;
}

}  // namespace

PipelineSummary RunPipeline(const PipelineConfig& config, const std::string& out_dir, const PipelineRunOptions& options,
                            const PipelineHooks& hooks) {
  const auto start = Clock::now();
  std::string why;
  if (!config.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "configuration: " + why);
  if (config.threads > 0) omp_set_num_threads(config.threads);
  nlohmann::json seconds;

  // Views.
  auto t = Clock::now();
  Inputs in;
  in.config = &config;
  for (const std::string& text : config.images) {
    in.specs.push_back(ParseImageSpec(text));
    in.views.push_back(ReadViewInfo(in.specs.back()));
  }
  for (std::size_t i = 0; i < config.labels.size(); ++i) {
    const RasterDataset labels(config.labels[i]);
    if (labels.width() != in.views[i].width || labels.height() != in.views[i].height) {
      throw Error(ErrorCategory::kInvalidInput,
                  config.labels[i] + ": the label image is " + std::to_string(labels.width()) + " x " +
                      std::to_string(labels.height()) + ", its image " + std::to_string(in.views[i].width) + " x " +
                      std::to_string(in.views[i].height));
    }
  }
  PrepareOutputFolder(out_dir, config, options);
  if (!config.dem.empty()) {
    in.dem = std::make_unique<DsmSurface>(config.dem);
    if (!config.geoid.empty()) in.geoid = std::make_unique<GeoidGrid>(config.geoid);
  }
  // Heights for the AOI and the windows: the given range, the DEM's range, or the RPCs' height
  // offsets +- 100 m (SIFT gives each tile its own range later).
  if (config.height_range) {
    in.min_h = (*config.height_range)[0];
    in.max_h = (*config.height_range)[1];
  } else if (in.dem) {
    in.min_h = in.dem->min_h() - config.height_margin_m;
    in.max_h = in.dem->max_h() + config.height_margin_m;
    if (in.geoid) {
      in.min_h -= 120;  // the geoid's range of undulation, until the tiles measure it
      in.max_h += 120;
    }
  } else {
    double mean = 0;
    for (const ViewInfo& v : in.views) mean += v.rpc.height_off / static_cast<double>(in.views.size());
    in.min_h = mean - 100;
    in.max_h = mean + 100;
  }
  in.aoi = ResolveAoi(config, in.views, in.min_h, in.max_h);
  seconds["views"] = Since(t);

  // Heights when none are given: SIFT matches of one pair over the whole AOI. The RPCs' height offsets
  // can be far from the scene (cropped or refitted RPCs: 770 m on the ZY-3 blocks, 1 km on the
  // Pléiades crops), which moves every footprint: the AOI and the pairs' overlaps are measured again
  // with the heights found.
  in.height_source = config.height_range ? "given" : in.dem ? "DEM " + config.dem : "the RPCs' height offsets +- 100 m";
  if (!config.height_range && !in.dem) {
    t = Clock::now();
    if (const std::optional<std::array<int, 2>> pair = HeightPair(config, in)) {
      const ViewInfo& l = in.views[static_cast<std::size_t>((*pair)[0])];
      const ViewInfo& r = in.views[static_cast<std::size_t>((*pair)[1])];
      const std::array<double, 4> box{in.aoi.utm.min_e, in.aoi.utm.min_n, in.aoi.utm.max_e, in.aoi.utm.max_n};
      TileRectifyRequest q;
      q.tile = WindowOf(l.rpc, l.width, l.height, box, in.aoi.zone, l.rpc.height_off - l.rpc.height_scale,
                        l.rpc.height_off + l.rpc.height_scale);
      q.has_height_range = false;
      q.dem_margin_m = config.height_margin_m;
      q.correct_pointing = false;
      q.crops = false;
      if (q.tile.width > 0) {
        try {
          const RasterDataset li(in.specs[static_cast<std::size_t>((*pair)[0])].image);
          const RasterDataset ri(in.specs[static_cast<std::size_t>((*pair)[1])].image);
          const RectifiedTile estimate = RectifyTile(li, ri, l.rpc, r.rpc, q);
          in.min_h = estimate.rect.min_h_m;
          in.max_h = estimate.rect.max_h_m;
          in.height_source = "run: " + estimate.height_range_source + " (" + l.name + " + " + r.name + ")";
          in.jobs_use_run_heights = true;  // refined per tile below when there are several
          in.height_pair = *pair;
          in.height_matches = estimate.image_matches;
          in.aoi = ResolveAoi(config, in.views, in.min_h, in.max_h);
        } catch (const Error& e) {
          LogWarning(std::string("scene heights from SIFT failed, using the RPCs' height offsets: ") + e.what());
        }
      }
    }
    seconds["heights"] = Since(t);
  }

  // Pairs.
  t = Clock::now();
  bool seen = false;
  for (const ViewInfo& v : in.views) {
    const std::vector<bool> mask = FootprintMask(v.rpc, v.width, v.height, in.aoi.lonlat);
    seen = seen || std::count(mask.begin(), mask.end(), true) > 0;
  }
  if (!seen) throw Error(ErrorCategory::kNoOverlap, "the AOI is outside every image");
  Plan plan;
  PairSelection ranked;
  plan.pairs = ChoosePairs(config, in, &ranked);
  in.pairs = static_cast<int>(plan.pairs.size());
  seconds["pairs"] = Since(t);

  // Tiles: squares of tile_px pixels of the first image's GSD, aligned to the grid.
  plan.gsd_m = GroundSampleDistance(in.views[0], in.aoi.lonlat);
  const double resolution =
      config.resolution_m > 0 ? config.resolution_m : std::max(0.1, std::round(plan.gsd_m * 10) / 10);
  const FusionGrid grid = MakeFusionGrid(in.aoi.zone, in.aoi.utm, resolution);
  plan.tile_px = config.tile_size_px;
  if (plan.tile_px == 0) {
    // The matcher needs about 3 bytes per padded disparity (128 assumed) per pixel of the crop, per job in
    // flight: the budget decides, up to 768 px (affine rectification stays within 0.02 px there).
    const int in_flight = std::max(1, omp_get_max_threads());
    const double pixels = config.memory_budget_mb * 1048576.0 / in_flight / (3.0 * 128.0);
    plan.tile_px = std::clamp(static_cast<int>(std::sqrt(pixels)) - 2 * config.tile_overlap_px, 128, 768);
  }
  plan.tile_m =
      std::max(grid.resolution_m, std::round(plan.tile_px * plan.gsd_m / grid.resolution_m) * grid.resolution_m);
  const UtmBounds b = grid.Bounds();
  const int nx = std::max(1, static_cast<int>(std::ceil((b.max_e - b.min_e) / plan.tile_m - 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::ceil((b.max_n - b.min_n) / plan.tile_m - 1e-9)));
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      plan.tiles.push_back({b.min_e + i * plan.tile_m, std::max(b.min_n, b.max_n - (j + 1) * plan.tile_m),
                            std::min(b.max_e, b.min_e + (i + 1) * plan.tile_m), b.max_n - j * plan.tile_m});
    }
  }
  // Several tiles: each measures its own heights with SIFT (tighter disparity ranges), within the run's.
  if (plan.tiles.size() > 1) in.jobs_use_run_heights = false;
  for (std::size_t ti = 0; ti < plan.tiles.size(); ++ti) {
    for (std::size_t pi = 0; pi < plan.pairs.size(); ++pi) {
      PipelineJob job;
      job.id = static_cast<int>(plan.jobs.size());
      char name[64];
      std::snprintf(name, sizeof(name), "t%03zu_p%02zu", ti, pi);
      job.name = name;
      job.tile = static_cast<int>(ti);
      job.pair = static_cast<int>(pi);
      job.first = plan.pairs[pi].first;
      job.second = plan.pairs[pi].second;
      job.core_utm = plan.tiles[ti];
      plan.jobs.push_back(job);
    }
  }
  nlohmann::json pairs_json = nlohmann::json::array();
  for (const PairFigures& f : plan.pairs) pairs_json.push_back(PairFiguresToJson(f, in.views));
  {
    nlohmann::json tiles = nlohmann::json::array(), jobs = nlohmann::json::array();
    for (std::size_t i = 0; i < plan.tiles.size(); ++i) tiles.push_back({{"id", i}, {"utm", plan.tiles[i]}});
    for (const PipelineJob& j : plan.jobs) {
      jobs.push_back(
          {{"id", j.id}, {"name", j.name}, {"tile", j.tile}, {"pair", j.pair}, {"images", {j.first, j.second}}});
    }
    WriteJsonFile((fs::path(out_dir) / "tiles.json").string(), {{"config", PlanKey(config)},
                                                                {"crs", grid.Crs()},
                                                                {"resolution_m", grid.resolution_m},
                                                                {"tile_m", plan.tile_m},
                                                                {"tile_px", plan.tile_px},
                                                                {"gsd_m", plan.gsd_m},
                                                                {"tiles", tiles},
                                                                {"pairs", pairs_json},
                                                                {"jobs", jobs}});
  }

  // Jobs: in parallel when there are enough of them, else one at a time with parallel kernels.
  t = Clock::now();
  const int threads = std::max(1, omp_get_max_threads());
  const int n = static_cast<int>(plan.jobs.size());
  const bool outer = n >= 2 * threads;
  const int budget_mb = outer ? config.memory_budget_mb / threads : config.memory_budget_mb;
  std::vector<JobStatus> statuses(static_cast<std::size_t>(n));
  std::mutex mutex;
  int finished = 0;
  std::optional<Error> cancelled;
  const auto run = [&](int k) {
    const PipelineJob& job = plan.jobs[static_cast<std::size_t>(k)];
    const std::string folder = (fs::path(out_dir) / "tiles" / job.name).string();
    JobStatus s;
    if (auto reused = options.resume ? FinishedJob(folder) : std::nullopt) {
      s = *reused;
    } else {
      try {
        std::error_code ec;
        fs::create_directories(folder, ec);
        if (ec) throw Error(ErrorCategory::kIo, folder + ": cannot create the tile folder: " + ec.message());
        s = RunJob(in, job, hooks, budget_mb, folder);
      } catch (const Error& e) {
        if (e.category() == ErrorCategory::kCancelled) throw;
        s.status = "failed";
        s.category = e.category();
        s.reason = std::string(ErrorCategoryName(e.category())) + ": " + e.what();
      } catch (const std::exception& e) {
        s.status = "failed";
        s.reason = std::string("internal: ") + e.what();
      }
      WriteJsonFile((fs::path(folder) / "status.json").string(), StatusToJson(s));
    }
    std::lock_guard<std::mutex> lock(mutex);
    statuses[static_cast<std::size_t>(k)] = s;
    if (s.status == "failed") LogWarning("tile " + job.name + " failed: " + s.reason);
    if (options.on_job) options.on_job(job, s);
    ++finished;
    const double elapsed = Since(t);
    const double left = finished < n ? elapsed / finished * (n - finished) : 0.0;
    const std::string message = "tiles " + std::to_string(finished) + "/" + std::to_string(n) + ", " +
                                Duration(elapsed) + " elapsed, " + Duration(left) + " left";
    options.progress.Report(0.9 * finished / n, message.c_str());
  };
  if (outer) {
#pragma omp parallel for schedule(dynamic, 1)
    for (int k = 0; k < n; ++k) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (cancelled) continue;
      }
      try {
        run(k);
      } catch (const Error& e) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!cancelled) cancelled = e;
      }
    }
  } else {
    for (int k = 0; k < n && !cancelled; ++k) {
      try {
        run(k);
      } catch (const Error& e) {
        cancelled = e;
      }
    }
  }
  if (cancelled) throw *cancelled;
  seconds["tiles"] = Since(t);
  double rectify = 0, match = 0, triangulate = 0, label_check = 0;
  std::int64_t labels_checked = 0, labels_dropped = 0;  // PipelineConfig::label_consistency
  PipelineSummary summary;
  summary.jobs = n;
  std::string first_failure;
  ErrorCategory first_category = ErrorCategory::kNumericalFailure;
  for (const JobStatus& s : statuses) {
    rectify += s.seconds_rectify;
    match += s.seconds_match;
    triangulate += s.seconds_triangulate;
    label_check += s.seconds_label_check;
    if (s.details.contains("label_consistency")) {
      labels_checked += s.details["label_consistency"].value("checked", std::int64_t{0});
      labels_dropped += s.details["label_consistency"].value("dropped", std::int64_t{0});
    }
    summary.done += s.status == "done" || s.status == "skipped";
    summary.reused += s.status == "skipped";
    summary.failed += s.status == "failed";
    summary.outside += s.status == "outside";
    if (s.status == "failed" && first_failure.empty()) {
      first_failure = s.reason;
      first_category = s.category;
    }
  }
  seconds["rectify_job_seconds"] = rectify;
  seconds["match_job_seconds"] = match;
  seconds["triangulate_job_seconds"] = triangulate;
  seconds["label_check_job_seconds"] = label_check;
  if (summary.done == 0) {
    throw Error(summary.failed ? first_category : ErrorCategory::kNoOverlap,
                summary.failed ? "every tile failed; the first: " + first_failure : "no pair sees any tile of the AOI");
  }

  // Fusion, from the jobs' files.
  t = Clock::now();
  std::vector<CloudChunk> chunks;
  std::vector<std::string> point_files;
  for (std::size_t k = 0; k < plan.jobs.size(); ++k) {
    if (statuses[k].status != "done" && statuses[k].status != "skipped") continue;
    const std::string file = (fs::path(out_dir) / "tiles" / plan.jobs[k].name / "points.bin").string();
    const auto& c = plan.jobs[k].core_utm;
    CloudChunk chunk;
    chunk.bounds = {c[0], c[1], c[2], c[3]};
    chunk.load = [file] { return std::make_shared<const PointCloud>(ReadPointCloudFile(file)); };
    chunks.push_back(chunk);
    point_files.push_back(file);
  }
  FusionSummary fusion;
  FusedRasters fused = FuseInMemory(grid, chunks, config.fusion, &fusion, options.progress.Sub(0.9, 0.97));
  const FlatRegionSummary flat =
      config.labels.empty() ? FlatRegionSummary{} : FlattenRegions(config.flat_regions, &fused);
  seconds["fusion"] = Since(t);

  // Files: staged, then moved into place together.
  t = Clock::now();
  const fs::path staging = fs::path(out_dir) / ".staging";
  std::error_code ec;
  fs::remove_all(staging, ec);
  fs::create_directories(staging, ec);
  if (ec) throw Error(ErrorCategory::kIo, staging.string() + ": cannot create: " + ec.message());
  try {
    const bool labels = !config.labels.empty();
    FusionFileOptions files;
    files.labels = labels;
    files.filled = config.fusion.fill_holes;
    WriteFusedRasters(staging.string(), grid, fused, files);
    if (config.write_cloud) {
      std::vector<PointCloud> clouds;
      std::vector<const PointCloud*> pointers;
      // One tile's points at a time would need a streaming writer across files; the clouds of one
      // run are read back here (the fusion above never held them all).
      for (const std::string& f : point_files) clouds.push_back(ReadPointCloudFile(f));
      for (const PointCloud& c : clouds) pointers.push_back(&c);
      WriteCloudPly((staging / "cloud.ply").string(), pointers);
    }
    WritePreview((staging / "preview.png").string(), grid, fused, labels);
    WriteJsonFile((staging / "config.effective.json").string(), PipelineConfigToJson(config));
    seconds["write"] = Since(t);
    summary.completeness = static_cast<double>(fusion.cells_valid) / std::max<std::int64_t>(1, fusion.cells_total);
    for (const JobStatus& s : statuses) summary.points += s.points;
    summary.seconds = Since(start);
    seconds["total"] = summary.seconds;
    nlohmann::json tiles = nlohmann::json::array();
    for (std::size_t k = 0; k < plan.jobs.size(); ++k) {
      nlohmann::json j = StatusToJson(statuses[k]);
      j["name"] = plan.jobs[k].name;
      j["tile"] = plan.jobs[k].tile;
      j["pair"] = plan.jobs[k].pair;
      j["utm"] = plan.jobs[k].core_utm;
      tiles.push_back(j);
    }
    nlohmann::json shifts = nlohmann::json::array();
    for (const PairShift& s : fusion.shifts) {
      shifts.push_back(
          {{"pair", s.pair_id}, {"dx_m", s.dx_m}, {"dy_m", s.dy_m}, {"dz_m", s.dz_m}, {"applied", s.applied}});
    }
    const nlohmann::json report = {
        {"seconds", seconds},
        {"peak_rss_mb", PeakRssMb()},
        {"crs", grid.Crs()},
        {"resolution_m", grid.resolution_m},
        {"grid", {{"geotransform", grid.Geotransform()}, {"width", grid.width}, {"height", grid.height}}},
        {"aoi_lonlat",
         {in.aoi.lonlat.min_lon_deg, in.aoi.lonlat.min_lat_deg, in.aoi.lonlat.max_lon_deg, in.aoi.lonlat.max_lat_deg}},
        {"height_range", {in.min_h, in.max_h}},
        {"height_range_source", in.height_source},
        {"aoi_utm", {in.aoi.utm.min_e, in.aoi.utm.min_n, in.aoi.utm.max_e, in.aoi.utm.max_n}},
        {"images", config.images},
        {"pairs", pairs_json},
        {"pairs_considered", PairSelectionToJson(ranked, in.views)["pairs"]},
        {"tile_m", plan.tile_m},
        {"tiles", tiles},
        {"jobs",
         {{"total", n},
          {"done", summary.done},
          {"reused", summary.reused},
          {"failed", summary.failed},
          {"outside", summary.outside}}},
        {"label_consistency", {{"checked", labels_checked}, {"dropped", labels_dropped}}},
        {"fusion",
         {{"cells", fusion.cells_total},
          {"cells_valid", fusion.cells_valid},
          {"cells_filled", fusion.cells_filled},
          {"cells_from_neighbours", fusion.cells_from_neighbours},
          {"ground_points_dropped", fusion.ground_points_dropped},
          {"completeness", summary.completeness},
          {"points", summary.points},
          {"shifts", shifts},
          {"flat_regions", {{"regions", flat.regions}, {"cells", flat.cells}, {"heights", flat.heights}}}}}};
    WriteJsonFile((staging / "report.json").string(), report);
    for (const char* name : kOutputs) {
      const fs::path from = staging / name;
      if (!fs::exists(from, ec)) continue;
      fs::rename(from, fs::path(out_dir) / name, ec);
      if (ec)
        throw Error(ErrorCategory::kIo,
                    (fs::path(out_dir) / name).string() + ": cannot move into place: " + ec.message());
    }
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
  fs::remove_all(staging, ec);
  options.progress.Report(1.0, "done");
  summary.report = (fs::path(out_dir) / "report.json").string();
  return summary;
}

}  // namespace satstereo
