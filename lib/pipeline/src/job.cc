#include "satstereo/pipeline/job.h"

#include <omp.h>
#include <unistd.h>

#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "ground_windows.h"
#include "input_fingerprint.h"
#include "run_inputs.h"
#include "satstereo/core/invocation.h"
#include "satstereo/core/log.h"
#include "satstereo/core/loop_failure.h"
#include "satstereo/core/pixel_fate.h"
#include "satstereo/core/version.h"
#include "satstereo/io/geotiff_writer.h"
#include "satstereo/io/json_file.h"
#include "satstereo/io/options_json.h"
#include "satstereo/mvs/label_consistency.h"
#include "satstereo/mvs/point_cloud_file.h"
#include "satstereo/mvs/triangulation.h"
#include "satstereo/pipeline/job_json.h"
#include "satstereo/pipeline/run_lock.h"
#include "satstereo/pipeline/threads.h"
#include "satstereo/rectify/rectification_json.h"
#include "satstereo/sgm/intensity_step.h"
#include "stage_clock.h"
#include "work_item.h"

namespace satstereo {

namespace {

// A failure of the machine, not of the job (writing its own output, memory): no other job would fare
// better, so the run stops with it instead of counting a failed job.
class ResourceFailure : public Error {
 public:
  explicit ResourceFailure(const Error& e) : Error(e) {}
  ResourceFailure(ErrorCategory category, const std::string& message) : Error(category, message) {}
};

namespace fs = std::filesystem;
using Clock = internal::StageClock;
using internal::RunInputs;
using internal::SecondsSince;
using internal::WindowOf;

std::string Duration(double seconds) {
  char text[32];
  if (seconds < 90) {
    std::snprintf(text, sizeof(text), "%.0f s", seconds);
  } else {
    std::snprintf(text, sizeof(text), "%.0f min %02.0f s", std::floor(seconds / 60), std::fmod(seconds, 60));
  }
  return text;
}

// `left_step`: the left crop's median horizontal step (MatchingConfig::p2_gamma is in its units).
SgmOptions MatchOptions(const PipelineConfig& c, const Rectification& r, int budget_mb, double left_step, int pairs) {
  SgmOptions o = c.matching.ForTile(left_step, pairs);
  o.min_disparity = r.min_disparity;
  o.max_disparity = r.max_disparity;
  o.memory_budget_mb = budget_mb;
  return o;
}

constexpr double kNoDay = std::numeric_limits<double>::quiet_NaN();

// PipelineConfig::label_consistency: the job's points against the label windows of the other views
// around its tile (at its rectification's heights).
LabelConsistencySummary CheckLabels(const RunPlan& plan, const RunInputs& in, const PlannedJob& job,
                                    const Rectification& r, PointCloud* points, std::vector<std::uint8_t>* kept) {
  const PipelineConfig& c = plan.config;
  if (kept != nullptr) kept->assign(points->size(), 1);
  if (c.labels.empty() || c.label_consistency.labels.empty()) return {};
  std::vector<Image<std::uint8_t>> windows;
  windows.reserve(in.views.size());
  std::vector<LabelledView> views;
  for (std::size_t v = 0; v < in.views.size(); ++v) {
    if (static_cast<int>(v) == job.first) continue;  // the labels' own view
    const ViewInfo& view = in.views[v];
    const PixelWindow w =
        WindowOf(view.rpc, view.width, view.height, job.core_map, plan.grid.crs, r.min_h_m, r.max_h_m);
    if (w.width == 0) continue;
    windows.push_back(RasterDataset(c.labels[v]).Read<std::uint8_t>(1, w));
    views.push_back({&view.rpc, windows.back().view(), w.x, w.y, view.time_days.value_or(kNoDay)});
  }
  // A fusion that picks a changed cell's state needs the points of both states.
  if (c.fusion.change_policy == ChangePolicy::kMedian) {
    return FilterByLabelConsistency(views, c.label_consistency, points, kept);
  }
  const std::array<double, 2> days = {in.views[static_cast<std::size_t>(job.first)].time_days.value_or(kNoDay),
                                      in.views[static_cast<std::size_t>(job.second)].time_days.value_or(kNoDay)};
  return FilterByLabelConsistency(views, c.label_consistency, points, kept, &days);
}

// PipelineConfig::diagnostics: fate.tif (PixelFate of each pixel of the rectified left crop),
// disparity.tif (the matcher's, NaN where none) and rectification.json (the maps from the full images,
// the crop, the job's core box and views), beside points.bin. `pixels`: each triangulated point's
// pixel; `in_core`: which of them the core box kept; `label_kept`: which of those the label check kept.
void WriteDiagnostics(const std::string& folder, const PlannedJob& job, const Rectification& r,
                      const DisparityMaps& maps, const std::vector<std::int32_t>& pixels,
                      const std::vector<std::uint8_t>& in_core, const std::vector<std::uint8_t>& label_kept) {
  const int width = maps.left.width(), height = maps.left.height();
  Image<std::uint8_t> fate(width, height, static_cast<std::uint8_t>(PixelFate::kNotMatched));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      // A matcher without fates (OpenCV, a hook) says only where it has a disparity.
      if (!maps.fate.empty()) fate(x, y) = maps.fate(x, y);
      if (std::isfinite(maps.left(x, y))) fate(x, y) = static_cast<std::uint8_t>(PixelFate::kTriangulation);
    }
  }
  std::size_t core = 0;  // the index among the core box's points
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    PixelFate f = PixelFate::kOtherTile;
    if (in_core[i]) f = label_kept[core++] ? PixelFate::kPoint : PixelFate::kLabelCheck;
    fate(pixels[i] % width, pixels[i] / width) = static_cast<std::uint8_t>(f);
  }
  const fs::path dir(folder);
  GeoTiffOptions plain;  // the crop's pixel grid, no CRS
  plain.cloud_optimized = false;
  WriteGeoTiff<std::uint8_t>((dir / "fate.tif").string(), fate.view(), GeoReference{}, plain);
  GeoTiffOptions disparity = plain;
  disparity.nodata = std::numeric_limits<double>::quiet_NaN();
  WriteGeoTiff<float>((dir / "disparity.tif").string(), maps.left.view(), GeoReference{}, disparity);
  nlohmann::json j = RectificationToJson(r);
  j["job"] = job.name;
  j["images"] = {job.first, job.second};
  j["pair"] = job.pair;
  j["core_map"] = job.core_map;
  WriteJsonFile((dir / "rectification.json").string(), j);
}

// The rectification a job asks for: its tile widened by the overlap, the heights it knows (given,
// or the plan's when it shares them), and the plan's SIFT matches when they are its pair's (in
// *known, turned round when the pair is).
TileRectifyRequest JobRequest(const RunPlan& plan, const RunInputs& in, const PlannedJob& job, const PixelWindow& tile,
                              std::vector<PointMatch>* known) {
  const PipelineConfig& c = plan.config;
  const ViewInfo& left = in.views[static_cast<std::size_t>(job.first)];
  TileRectifyRequest q;
  q.tile = internal::Widened(tile, c.tile_overlap_px, left.width, left.height);
  q.has_height_range = c.height_range.has_value() || plan.jobs_use_run_heights;
  if (c.height_range) {
    q.min_h = (*c.height_range)[0];
    q.max_h = (*c.height_range)[1];
  } else if (plan.jobs_use_run_heights) {
    q.min_h = plan.min_h;
    q.max_h = plan.max_h;
  }
  q.dem = in.dem.get();
  q.geoid = in.geoid.get();
  q.dem_name = c.dem;
  q.geoid_name = c.geoid;
  q.dem_margin_m = c.height_margin_m;
  q.correct_pointing = c.pointing_correction;
  if (plan.jobs_use_run_heights && plan.height_pair[0] == job.first && plan.height_pair[1] == job.second) {
    q.image_matches = &plan.height_matches;
  } else if (plan.jobs_use_run_heights && plan.height_pair[0] == job.second && plan.height_pair[1] == job.first) {
    for (const PointMatch& m : plan.height_matches) known->push_back({m.x2, m.y2, m.x1, m.y1, m.h});
    q.image_matches = known;
  }
  return q;
}

// A job's heights from SIFT on its tile (no crops), held to the scene's, and where they came from;
// the matches (for the pointing correction) in *matches.
std::pair<std::array<double, 2>, std::string> TileHeights(
    const RunPlan& plan, const PlannedJob& job, const std::function<RectifiedTile(const TileRectifyRequest&)>& rectify,
    const TileRectifyRequest& q, std::vector<PointMatch>* matches) {
  const PipelineConfig& c = plan.config;
  TileRectifyRequest heights = q;
  heights.crops = false;
  std::string source;
  std::array<double, 2> range{};
  try {
    const RectifiedTile measured = rectify(heights);
    *matches = measured.image_matches;
    range = {measured.rect.min_h_m, measured.rect.max_h_m};
    source = measured.height_range_source;
    // A tile's SIFT heights from a few matches (an edge tile that sees little of the scene) can span
    // hundreds of metres the scene does not hold. The plan's heights are the scene's, measured over
    // the whole AOI with the margin; a tile's range past them by more than the margin again is cut
    // there, which bounds the job's disparity range, and with it the matcher's memory and time.
    const double lowest = plan.min_h - c.height_margin_m, highest = plan.max_h + c.height_margin_m;
    if (range[0] < lowest || range[1] > highest) {
      char text[128];
      std::snprintf(text, sizeof(text), ": %.1f - %.1f m, cut to the scene's heights widened by the margin", range[0],
                    range[1]);
      source += text;
      range = {std::max(range[0], lowest), std::min(range[1], highest)};
    }
  } catch (const Error& e) {
    // Too few SIFT matches for the heights (little texture, very different views), or outliers that
    // widen the range past the matcher's limit: the heights of the plan's windows around the tile.
    if (e.category() != ErrorCategory::kNoOverlap && e.category() != ErrorCategory::kOutOfMemoryBudget) throw;
    range = NeighbourHeights(plan, job.core_map);
    char text[112];
    std::snprintf(text, sizeof(text), "the heights of the plan's windows around the tile, %.1f - %.1f m", range[0],
                  range[1]);
    source = std::string(text) + " (" + e.what() + ")";
  }
  // Coarse to fine: SIFT's heights are a hint. The coarsest level searches the heights the plan's dense
  // matches found around the tile as well, at little cost, and the finer levels search per pixel what
  // it found: the scene decides the range, not SIFT's few matches.
  if (c.matching.sgm.search == SearchMode::kCoarseToFine) {
    const std::array<double, 2> around = NeighbourHeights(plan, job.core_map);
    if (around[0] < range[0] || around[1] > range[1]) {
      range = {std::min(range[0], around[0]), std::max(range[1], around[1])};
      char text[112];
      std::snprintf(text, sizeof(text), "; with the plan's heights around the tile: %.1f - %.1f m", range[0], range[1]);
      source += text;
    }
  }
  return {range, source};
}

// The job's rectified crops: at the heights it knows, or (none given) at SIFT's heights of its tile,
// measured first.
RectifiedTile RectifyJob(const RunPlan& plan, const RunInputs& in, const PlannedJob& job, const PipelineHooks& hooks,
                         TileRectifyRequest q, const std::function<void()>& check) {
  const PipelineConfig& c = plan.config;
  const ViewInfo& left = in.views[static_cast<std::size_t>(job.first)];
  const ViewInfo& right = in.views[static_cast<std::size_t>(job.second)];
  const RasterDataset left_image(in.specs[static_cast<std::size_t>(job.first)].image);
  const RasterDataset right_image(in.specs[static_cast<std::size_t>(job.second)].image);
  std::unique_ptr<RasterDataset> labels;
  if (!c.labels.empty()) {
    labels = std::make_unique<RasterDataset>(c.labels[static_cast<std::size_t>(job.first)]);
    q.left_labels = labels.get();
  }
  const std::function<RectifiedTile(const TileRectifyRequest&)> rectify = [&](const TileRectifyRequest& request) {
    check();
    return hooks.rectify ? hooks.rectify(job, request)
                         : RectifyTile(left_image, right_image, left.rpc, right.rpc, request);
  };
  if (q.has_height_range || q.dem) return rectify(q);
  // The heights first, then the crops once, for the range decided here.
  std::vector<PointMatch> matches;  // the pointing correction measures on the heights' matches
  const auto [range, source] = TileHeights(plan, job, rectify, q, &matches);
  q.has_height_range = true;
  q.min_h = range[0];
  q.max_h = range[1];
  q.image_matches = matches.empty() ? nullptr : &matches;
  RectifiedTile tile = rectify(q);
  tile.height_range_source = source;
  return tile;
}

// The job's points in the grid's CRS, those of its core box only (in place: each point belongs to
// one tile); with diagnostics, each point's pixel in *pixels and which were in the core in *in_core.
PointCloud TriangulateJob(const RunPlan& plan, const RunInputs& in, const PlannedJob& job, const RectifiedTile& tile,
                          DisparityMaps* maps, TriangulationSummary* summary, std::vector<std::int32_t>* pixels,
                          std::vector<std::uint8_t>* in_core) {
  const PipelineConfig& c = plan.config;
  const Rectification& r = tile.rect;
  Image<float> intensity(tile.left.width(), tile.left.height());
  for (int y = 0; y < intensity.height(); ++y) {
    for (int x = 0; x < intensity.width(); ++x) intensity(x, y) = tile.left(x, y);
  }
  for (int y = 0; y < maps->confidence.height(); ++y) {
    for (int x = 0; x < maps->confidence.width(); ++x) maps->confidence(x, y) = std::max(0.0f, maps->confidence(x, y));
  }
  TriangulationLayers layers;
  if (!tile.left_labels.empty()) layers.labels = tile.left_labels.view();
  layers.intensity = intensity.view();
  if (!maps->confidence.empty()) layers.confidence = maps->confidence.view();
  const StereoGeometry geometry{&in.views[static_cast<std::size_t>(job.first)].rpc,
                                &in.views[static_cast<std::size_t>(job.second)].rpc,
                                r.left_map,
                                r.right_map,
                                r.min_h_m,
                                r.max_h_m};
  TriangulationOptions triangulation = c.triangulation;
  // The plan's certificate, and the target enforced on the job's own fit.
  triangulation.refine_on_rpc = triangulation.refine_on_rpc || job.triangulate_on_rpc;
  triangulation.rpc_above_fit_px = plan.camera_fit_target_px;
  PointCloud kept =
      TriangulateDisparity(geometry, maps->left.view(), plan.grid.crs, static_cast<std::uint16_t>(job.pair), layers,
                           triangulation, summary, c.diagnostics ? pixels : nullptr);
  const auto& b = job.core_map;
  in_core->assign(kept.size(), 0);
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const double e = kept.easting_m[i], n = kept.northing_m[i];
    (*in_core)[i] = e >= b[0] && e < b[2] && n >= b[1] && n < b[3];
  }
  kept.KeepIf(*in_core);
  return kept;
}

JobDetails DetailsOf(const PlannedJob& job, const RectifiedTile& tile, const MatchSummary& matched,
                     const SgmOptions& sgm, bool use_labels) {
  const Rectification& r = tile.rect;
  JobDetails d;
  d.window = r.tile;
  d.crop_width = r.width;
  d.crop_height = r.height;
  d.min_disparity = r.min_disparity;
  d.max_disparity = r.max_disparity;
  d.min_h_m = r.min_h_m;
  d.max_h_m = r.max_h_m;
  d.height_range_source = tile.height_range_source;
  d.residual_max_px = r.residual_max_px;
  d.pointing = tile.pointing;
  d.matching = matched.BriefReport();
  const std::int64_t pixels = static_cast<std::int64_t>(matched.width) * matched.height - matched.masked_pixels;
  d.searched_per_pixel =
      static_cast<double>(matched.searched_cells) / static_cast<double>(std::max<std::int64_t>(pixels, 1));
  d.pyramid_levels = matched.pyramid_levels;
  d.p2_gamma = sgm.p2_gamma;
  d.uniqueness_percent = sgm.uniqueness_percent;
  d.semantic_prior = use_labels;
  d.plan_camera_fit_max_px = job.camera_fit_max_px;
  return d;
}

// One job into `folder` (which exists): points.bin and the status it returns. `stop` is asked between
// the steps whether to stop (Error kCancelled), so that a SIGTERM ends a job in flight within a step,
// not at its end. The matcher is not given it: on the demo's run that cost about 7 % of matching
// (benchmarks/README.md, "Operating a run").
JobStatus RunJob(const RunPlan& plan, const RunInputs& in, const PlannedJob& job, const PipelineHooks& hooks,
                 int budget_mb, const std::string& folder, const Progress& stop) {
  const auto start = Clock::now();
  const std::string stopped = "job " + job.name;
  const std::function<void()> check = [&] { stop.Report(0, stopped.c_str()); };
  const PipelineConfig& c = plan.config;
  JobStatus status;
  const ViewInfo& left = in.views[static_cast<std::size_t>(job.first)];
  const ViewInfo& right = in.views[static_cast<std::size_t>(job.second)];
  const PixelWindow seen_left =
      WindowOf(left.rpc, left.width, left.height, job.core_map, plan.grid.crs, plan.min_h, plan.max_h);
  // A view that does not see the tile makes the job "outside", not failed: it is the same in every run.
  const PixelWindow seen_right =
      WindowOf(right.rpc, right.width, right.height, job.core_map, plan.grid.crs, plan.min_h, plan.max_h);
  if (seen_left.width == 0 || seen_right.width == 0) {
    status.state = JobState::kOutside;
    status.reason = (seen_left.width == 0 ? left.name : right.name) + " does not see the tile";
    return status;
  }
  auto t = Clock::now();
  std::vector<PointMatch> known_matches;
  RectifiedTile tile = RectifyJob(plan, in, job, hooks, JobRequest(plan, in, job, seen_left, &known_matches), check);
  status.seconds_rectify = SecondsSince(t);
  const Rectification& r = tile.rect;

  check();
  t = Clock::now();
  // The crop's pixels right of the tile's box see ground beyond the tile, whose points the job drops:
  // they are not matched (the coarse-to-fine matcher then does no work there at all).
  for (int y = 0; y < tile.left_mask.height(); ++y) {
    for (int x = std::max(0, r.tile_box_width); x < tile.left_mask.width(); ++x) tile.left_mask(x, y) = 0;
  }
  const int pairs = static_cast<int>(plan.pairs.size());
  const SgmOptions sgm =
      MatchOptions(c, r, budget_mb, MedianHorizontalStep(tile.left.view(), tile.left_mask.view()), pairs);
  SemanticPrior prior;
  const bool use_labels = c.matching.use_labels && !tile.left_labels.empty();
  if (use_labels) prior.labels = tile.left_labels.view();
  prior.water_invalid = c.matching.prior_water_invalid;
  prior.relax_across_boundaries = c.matching.prior_relax_boundaries;
  DisparityMaps maps = hooks.match ? hooks.match(tile, sgm, use_labels ? &prior : nullptr)
                                   : MatchStereo(tile.left.view(), tile.right.view(), sgm, tile.left_mask.view(),
                                                 tile.right_mask.view(), {}, nullptr, use_labels ? &prior : nullptr);
  status.seconds_match = SecondsSince(t);

  check();
  t = Clock::now();
  TriangulationSummary ts;
  std::vector<std::int32_t> pixels;  // with diagnostics: each point's pixel
  std::vector<std::uint8_t> in_core;
  PointCloud kept = TriangulateJob(plan, in, job, tile, &maps, &ts, &pixels, &in_core);
  status.seconds_triangulate = SecondsSince(t);
  check();
  t = Clock::now();
  std::vector<std::uint8_t> label_kept;
  const LabelConsistencySummary consistency =
      CheckLabels(plan, in, job, r, &kept, c.diagnostics ? &label_kept : nullptr);
  status.seconds_label_check = SecondsSince(t);
  try {
    if (c.diagnostics) WriteDiagnostics(folder, job, r, maps, pixels, in_core, label_kept);
    WritePointCloudFile((fs::path(folder) / "points.bin").string(), kept);
  } catch (const Error& e) {
    throw ResourceFailure(e);  // the job's own outputs: the disk, not the job, failed
  }
  status.state = JobState::kDone;
  status.points = static_cast<std::int64_t>(kept.size());
  status.seconds = SecondsSince(start);
  JobDetails& d = status.details.emplace(DetailsOf(job, tile, maps.summary, sgm, use_labels));
  d.label_consistency = consistency;
  d.triangulation = ts;
  return status;
}

std::string LocksFolder(const std::string& run_dir) { return (fs::path(run_dir) / "jobs" / ".locks").string(); }

// Whether the job's folder holds a result of this job from views that have changed since.
bool ViewsChangedSince(const RunPlan& plan, const std::string& run_dir, const PlannedJob& job) {
  try {
    const nlohmann::json j = nlohmann::json::parse(std::ifstream(fs::path(JobFolder(run_dir, job)) / "status.json"));
    return j.value("name", std::string()) == job.name &&
           j.value("inputs", std::string()) != internal::JobInputsKey(plan.input_fingerprints, job.first, job.second);
  } catch (const std::exception&) {
    return false;
  }
}

// Asks the run's progress, from inside the jobs, whether to stop: its callback sees the last fraction
// and message RunJobs reported again (so nothing new is printed), under the lock of those reports.
struct StopProbe {
  const Progress* run = nullptr;
  std::mutex* mutex = nullptr;
  double fraction = 0;
  std::string message;
};

int AskToStop(double, const char*, void* user) {
  auto* probe = static_cast<StopProbe*>(user);
  std::lock_guard<std::mutex> lock(*probe->mutex);
  try {
    probe->run->Report(probe->fraction, probe->message.c_str());
  } catch (const Error& e) {
    if (e.category() == ErrorCategory::kCancelled) return 0;
    throw;
  }
  return 1;
}

// Records in a finished job's status.json (under its lock) that a later run kept it: the first such
// run's time, once. A folder the reader cannot update is left as it is: the record is a report's.
void MarkReused(const std::string& folder) {
  const fs::path path = fs::path(folder) / "status.json";
  try {
    nlohmann::json j = nlohmann::json::parse(std::ifstream(path));
    j["reused_after_unix_s"] = UnixSecondsNow();
    WriteJsonFile(path.string(), j);
  } catch (const std::exception& e) {
    LogWarning(path.string() + ": cannot record that this run kept the job: " + e.what());
  }
}

// jobs/<job>/log.txt: who ran the job and when, what it logged (at the info level, whatever the
// console's), each step with its figures and seconds, and how it ended: an operator's account of one
// job, beside the machine's (status.json).
void WriteJobLog(const std::string& path, const PlannedJob& job, const JobStatus& s, const std::string& started,
                 const std::vector<std::string>& lines) {
  std::string text = "job " + job.name + " (tile " + std::to_string(job.tile) + ", pair " + std::to_string(job.pair) +
                     ", images " + std::to_string(job.first) + " - " + std::to_string(job.second) + ")\n";
  text += "run by " + internal::HostName() + " pid " + std::to_string(::getpid()) + ", satstereo " + LibraryVersion() +
          ", started " + started + ", ended " + UtcTimeNow() + "\n";
  for (const std::string& line : lines) text += line + "\n";
  char buffer[512];
  if (s.details) {
    const JobDetails& d = *s.details;
    std::snprintf(buffer, sizeof(buffer),
                  "rectify      %6.2f s: crop %d x %d, heights %.1f - %.1f m (%s), disparities %d - %d, "
                  "pointing %s %.2f px from %d matches\n",
                  s.seconds_rectify, d.crop_width, d.crop_height, d.min_h_m, d.max_h_m, d.height_range_source.c_str(),
                  d.min_disparity, d.max_disparity, d.pointing.applied ? "corrected by" : "not corrected,",
                  d.pointing.shift_px, d.pointing.matches);
    text += buffer;
    std::snprintf(buffer, sizeof(buffer), "match        %6.2f s: %s, %.0f disparities searched per pixel\n",
                  s.seconds_match, d.matching.c_str(), d.searched_per_pixel);
    text += buffer;
    std::snprintf(buffer, sizeof(buffer), "triangulate  %6.2f s: %lld of %lld disparities, median residual %.3f m%s\n",
                  s.seconds_triangulate, static_cast<long long>(d.triangulation.triangulated),
                  static_cast<long long>(d.triangulation.valid_disparities), d.triangulation.median_residual_m,
                  d.triangulation.refined_on_rpc ? ", on the RPCs" : "");
    text += buffer;
    std::snprintf(buffer, sizeof(buffer), "label check  %6.2f s: %lld of %lld points dropped\n", s.seconds_label_check,
                  static_cast<long long>(d.label_consistency.dropped),
                  static_cast<long long>(d.label_consistency.checked));
    text += buffer;
  }
  std::snprintf(buffer, sizeof(buffer), "%s: %lld points in %.2f s, peak %.0f MB", EnumName(s.state),
                static_cast<long long>(s.points), s.seconds, s.peak_rss_mb);
  text += buffer;
  text += s.reason.empty() ? "\n" : " (" + s.reason + ")\n";
  std::ofstream out(path);
  out << text;
  if (!out) throw Error(ErrorCategory::kIo, path + ": cannot write the job's log");
}

// One attempt at a job into `temp`: its status, or an Error that ends the worker (cancelled, out of
// memory, the machine's I/O), after removing `temp`.
JobStatus AttemptJob(const RunPlan& plan, const RunInputs& in, const PlannedJob& job, const PipelineHooks& hooks,
                     int budget_mb, const fs::path& temp, const Progress& stop) {
  std::error_code ec;
  JobStatus s;
  try {
    s = RunJob(plan, in, job, hooks, budget_mb, temp.string(), stop);
  } catch (const ResourceFailure& e) {
    fs::remove_all(temp, ec);
    throw Error(e.category(), "job " + job.name + ": " + e.what());
  } catch (const std::bad_alloc&) {
    fs::remove_all(temp, ec);
    throw Error(ErrorCategory::kOutOfMemoryBudget, "job " + job.name + ": out of memory");
  } catch (const cv::Exception& e) {
    if (e.code == cv::Error::StsNoMem) {
      fs::remove_all(temp, ec);
      throw Error(ErrorCategory::kOutOfMemoryBudget, "job " + job.name + ": out of memory (" + e.err + ")");
    }
    s = JobStatus{};
    s.state = JobState::kFailed;
    s.reason = std::string("internal: ") + e.what();
  } catch (const Error& e) {
    // Stopped, or past the memory budget (which a retry of another job would meet too): the run ends.
    if (e.category() == ErrorCategory::kCancelled || e.category() == ErrorCategory::kOutOfMemoryBudget) {
      fs::remove_all(temp, ec);
      throw;
    }
    s = JobStatus{};
    s.state = JobState::kFailed;
    s.category = e.category();
    s.reason = std::string(EnumName(e.category())) + ": " + e.what();
  } catch (const std::exception& e) {
    s = JobStatus{};
    s.state = JobState::kFailed;
    s.reason = std::string("internal: ") + e.what();
  }
  return s;
}

// One job under the protocol of work_item.h. `ran`: whether this call ran it (false when it was
// busy, finished, or failed by another worker since `started_unix_s`).
JobStatus RunLocked(const RunPlan& plan, const RunInputs& in, const std::string& run_dir, const PlannedJob& job,
                    const RunJobsOptions& options, const PipelineHooks& hooks, int budget_mb, double started_unix_s,
                    const Progress& stop, bool* ran) {
  *ran = false;
  const fs::path jobs = fs::path(run_dir) / "jobs";
  internal::WorkItemLock lock((fs::path(LocksFolder(run_dir)) / (job.name + ".lock")).string());
  if (!lock.held()) {
    JobStatus busy;
    busy.state = JobState::kBusy;
    busy.reason = "another process runs it";
    return busy;
  }
  const std::string folder = JobFolder(run_dir, job);
  std::vector<std::string> log_lines;  // what this job logs, for its log.txt
  const ScopedLogCapture capture(&log_lines);
  const std::string started = UtcTimeNow();
  std::optional<JobStatus> earlier = ReadJobStatus(plan, run_dir, job);
  if (!earlier && options.reuse && ViewsChangedSince(plan, run_dir, job)) {
    LogInfo("job " + job.name + ": " + plan.config.images[static_cast<std::size_t>(job.first)] + " or " +
            plan.config.images[static_cast<std::size_t>(job.second)] + " changed since it ran: run again");
  }
  if (earlier && options.reuse && earlier->state != JobState::kFailed) {
    if (earlier->state == JobState::kDone) {
      earlier->state = JobState::kReused;
      if (earlier->ended_unix_s >= started_unix_s) {
        earlier->reason = "finished by another worker of this run";
      } else {
        earlier->reason = "finished by an earlier run";
        if (earlier->reused_after_unix_s == 0) MarkReused(folder);  // recorded once
      }
    }
    return *earlier;
  }
  if (earlier && options.reuse && earlier->ended_unix_s >= started_unix_s) return *earlier;  // failed since
  *ran = true;
  std::error_code ec;
  const fs::path temp = jobs / internal::TemporaryName(job.name);
  JobStatus s;
  std::vector<std::string> retried, interrupted;
  for (int attempt = 0;; ++attempt) {
    for (const std::string& holder : internal::RemoveTemporaries(jobs.string(), job.name)) {
      interrupted.push_back(holder);
      LogInfo("job " + job.name + ": the attempt of " + holder + " died before it ended; its temporary removed");
    }
    fs::create_directories(temp, ec);
    if (ec) throw Error(ErrorCategory::kIo, temp.string() + ": cannot create the job folder: " + ec.message());
    // The machine's failures (I/O, memory) may pass; the data's would fail again.
    std::string machine_failure;
    try {
      s = AttemptJob(plan, in, job, hooks, budget_mb, temp, stop);
      if (s.state == JobState::kFailed && s.category == ErrorCategory::kIo) machine_failure = s.reason;
    } catch (const Error& e) {
      if (e.category() == ErrorCategory::kCancelled || attempt >= options.retries) throw;
      machine_failure = std::string(EnumName(e.category())) + ": " + e.what();
    }
    if (machine_failure.empty() || attempt >= options.retries) break;
    fs::remove_all(temp, ec);
    retried.push_back(machine_failure);
    LogWarning("job " + job.name + ": " + machine_failure + "; running it again (retry " + std::to_string(attempt + 1) +
               " of " + std::to_string(options.retries) + ")");
    std::this_thread::sleep_for(std::chrono::seconds(std::min(attempt + 1, 5)));
  }
  s.retried = retried;
  s.interrupted = interrupted;
  s.peak_rss_mb = internal::PeakRssMb();
  s.ended_unix_s = UnixSecondsNow();
  const JobStatusFile file{s, plan.JobKey(job), plan.JobsKey(),
                           internal::JobInputsKey(plan.input_fingerprints, job.first, job.second), job.name};
  WriteJobLog((temp / "log.txt").string(), job, s, started, log_lines);
  WriteJsonFile((temp / "status.json").string(), RecordToJson(file));
  fs::remove_all(folder, ec);  // an earlier failure, or a result of another plan
  fs::rename(temp, folder, ec);
  if (ec) {
    fs::remove_all(temp, ec);
    throw Error(ErrorCategory::kIo, folder + ": cannot move the finished job into place: " + ec.message());
  }
  return s;
}

}  // namespace

std::string JobFolder(const std::string& run_dir, const PlannedJob& job) {
  return (fs::path(run_dir) / "jobs" / job.name).string();
}

std::optional<JobStatus> ReadJobStatus(const RunPlan& plan, const std::string& run_dir, const PlannedJob& job) {
  const fs::path folder = JobFolder(run_dir, job);
  std::error_code ec;
  const fs::path path = folder / "status.json";
  if (!fs::exists(path, ec)) return std::nullopt;
  try {
    std::ifstream in(path);
    const JobStatusFile file = JobStatusFileFromJson(nlohmann::json::parse(in), path.string());
    // Its key, not the whole plan's: a plan made again on changed inputs reuses the jobs it left as
    // they were.
    if (file.key != plan.JobKey(job) || file.name != job.name) return std::nullopt;
    const JobStatus& s = file.status;
    if (s.state != JobState::kDone && s.state != JobState::kFailed && s.state != JobState::kOutside) {
      return std::nullopt;
    }
    // A finished job's points must be whole (a truncated or damaged file is run again, not reused).
    if (s.state == JobState::kDone && !PointCloudFileHolds((folder / "points.bin").string(), s.points)) {
      return std::nullopt;
    }
    return s;
  } catch (const std::exception&) {
    return std::nullopt;  // unreadable: run it again
  }
}

void CheckSomeJobFinished(const std::vector<JobStatus>& statuses) {
  const JobStatus* failed = nullptr;
  bool not_run = false;
  for (const JobStatus& s : statuses) {
    if (s.finished()) return;
    const bool never_ran = s.state == JobState::kFailed && s.reason == kJobNotRun;
    not_run = not_run || s.state == JobState::kBusy || never_ran;
    if (s.state == JobState::kFailed && !never_ran && !failed) failed = &s;
  }
  if (failed) {
    throw Error(failed->category.value_or(ErrorCategory::kNumericalFailure),
                "every tile failed; the first: " + failed->reason);
  }
  if (not_run) throw Error(ErrorCategory::kInvalidInput, "no job has finished: run satstereo run first");
  throw Error(ErrorCategory::kNoOverlap, "no pair sees any tile of the AOI");
}

bool RunJobsOptions::Check(std::string* why) const { return CheckFieldRanges(*this, why); }

RunJobsSummary RunJobs(const RunPlan& plan, const std::string& run_dir, const std::vector<int>& ids,
                       const RunJobsOptions& options, const PipelineHooks& hooks) {
  const auto start = Clock::now();
  const double started_unix_s = options.started_unix_s > 0 ? options.started_unix_s : UnixSecondsNow();
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "run: " + why);
  for (const int id : ids) {
    if (id < 0 || id >= static_cast<int>(plan.jobs.size())) {
      throw Error(ErrorCategory::kInvalidInput,
                  "job " + std::to_string(id) + " is not in the plan (" + std::to_string(plan.jobs.size()) + " jobs)");
    }
  }
  UseThreads(options.threads.value_or(plan.config.threads));
  const RunFolderLock folder(run_dir, RunFolderLock::Mode::kShared, "run");
  std::error_code ec;
  fs::create_directories(LocksFolder(run_dir), ec);
  if (ec) throw Error(ErrorCategory::kIo, run_dir + ": cannot create jobs/: " + ec.message());
  const RunInputs in = internal::LoadRunInputs(plan.config);
  // The views as the plan read them, or the plan's decisions (heights, cameras, tiles) would not be theirs.
  const std::string changed =
      internal::ChangedViews(plan.config.images, plan.input_fingerprints, internal::ViewFingerprints(plan.config, in));
  if (!changed.empty()) {
    throw Error(ErrorCategory::kInvalidInput,
                run_dir + ": inputs changed since the plan was made (" + changed +
                    "): plan again (satstereo plan --overwrite), or run satstereo dsm --resume");
  }

  // In parallel when there are enough jobs, else one at a time with parallel kernels.
  const int threads = std::max(1, omp_get_max_threads());
  const int n = static_cast<int>(ids.size());
  const bool outer = n >= 2 * threads;
  const int budget_mb = outer ? plan.config.memory_budget_mb / threads : plan.config.memory_budget_mb;
  RunJobsSummary summary;
  summary.selected = n;
  summary.statuses.resize(static_cast<std::size_t>(n));
  std::mutex mutex;
  int finished = 0;
  StopProbe probe{&options.progress, &mutex, 0.0, "jobs 0/" + std::to_string(n)};
  const Progress stop = options.progress.has_callback() ? Progress(&AskToStop, &probe) : Progress();
  const auto run = [&](int k) {
    const PlannedJob& job = plan.jobs[static_cast<std::size_t>(ids[static_cast<std::size_t>(k)])];
    bool ran = false;
    const JobStatus s = RunLocked(plan, in, run_dir, job, options, hooks, budget_mb, started_unix_s, stop, &ran);
    std::lock_guard<std::mutex> lock(mutex);
    summary.statuses[static_cast<std::size_t>(k)] = s;
    if (s.state == JobState::kFailed && ran) LogWarning("job " + job.name + " failed: " + s.reason);
    summary.failed_elsewhere += s.state == JobState::kFailed && !ran;
    if (ran) summary.retried += static_cast<int>(s.retried.size());
    if (ran) summary.interrupted += static_cast<int>(s.interrupted.size());
    if (options.on_job) options.on_job(job, s);
    ++finished;
    const double elapsed = SecondsSince(start);
    const double left = finished < n ? elapsed / finished * (n - finished) : 0.0;
    const std::string message = "jobs " + std::to_string(finished) + "/" + std::to_string(n) + ", " +
                                Duration(elapsed) + " elapsed, " + Duration(left) + " left";
    probe.fraction = static_cast<double>(finished) / n;
    probe.message = message;
    options.progress.Report(probe.fraction, message.c_str());
  };
  if (outer) {
    LoopFailure failure;
#pragma omp parallel for schedule(dynamic, 1)
    for (int k = 0; k < n; ++k) failure.Run([&] { run(k); });
    failure.Rethrow();
  } else {
    for (int k = 0; k < n; ++k) run(k);
  }
  for (std::size_t k = 0; k < summary.statuses.size(); ++k) {
    const JobStatus& s = summary.statuses[k];
    if (s.state == JobState::kFailed) {
      summary.failures.push_back({ids[k], plan.jobs[static_cast<std::size_t>(ids[k])].name, s.reason});
    }
    summary.done += s.state == JobState::kDone;
    const bool reused = s.state == JobState::kReused;
    summary.reused += reused && s.ended_unix_s < started_unix_s;
    summary.finished_elsewhere += reused && s.ended_unix_s >= started_unix_s;
    summary.failed += s.state == JobState::kFailed;
    summary.outside += s.state == JobState::kOutside;
    summary.busy += s.state == JobState::kBusy;
    if (s.finished()) summary.points += s.points;
  }
  summary.seconds = SecondsSince(start);
  return summary;
}

}  // namespace satstereo
