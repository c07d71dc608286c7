#pragma once

// The first stage of a run: everything decided once (views, AOI, grid, scene heights, pairs with
// their reasons, processing tiles, jobs with stable ids, fusion tiles), written as plan.json. The
// later stages (job.h, fusion_run.h, finish.h) read the plan and never decide again, so any number
// of processes on any number of machines can share one run folder.

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "satstereo/core/progress.h"
#include "satstereo/core/schema.h"
#include "satstereo/mvs/fusion.h"
#include "satstereo/mvs/pair_selection.h"
#include "satstereo/pipeline/pipeline_config.h"
#include "satstereo/rectify/rectification.h"

namespace satstereo {

// plan.json's format: a plan of another version is refused with a message naming both. Version 3:
// "epsg" (any projected CRS) replaced "utm_epsg". Version 5: the keys are the field lists below;
// boxes in the grid's CRS are "*_map" (they were "*_utm" before any projected CRS), "epsg" is the
// grid's, "input_fingerprints" and "tiles" are plain lists.
inline constexpr int kPlanFormatVersion = 5;

// One job: a pair over one processing tile of the AOI.
struct PlannedJob {
  int id = 0;
  std::string name;                  // "t003_p01": its folder under jobs/
  int tile = 0, pair = 0;            // indices into the plan's tiles and pairs
  int first = 0, second = 0;         // image indices (left, right)
  std::array<double, 4> core_map{};  // e_min n_min e_max n_max in the grid's CRS: the points kept
  // The 3x4 projections' worst residual against the RPCs over the job's windows and the plan's
  // heights (both images), and whether it exceeds the plan's target so that the job triangulates on
  // the RPCs themselves (TriangulationOptions::refine_on_rpc). NaN: the left image does not see the tile.
  double camera_fit_max_px = 0;
  bool triangulate_on_rpc = false;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"id", "", 0, 0, "the job's index in the plan"}, o.id);
    visit(Field{"name", "", 0, 0, "its folder under jobs/"}, o.name);
    visit(Field{"tile", "", 0, 0, "index of its processing tile"}, o.tile);
    visit(Field{"pair", "", 0, 0, "index of its pair"}, o.pair);
    auto images = std::tie(o.first, o.second);
    visit(Field{"images", "", 0, 0, "[left, right] image indices"}, images);
    visit(Field{"map", "m", 0, 0, "the core box [e_min, n_min, e_max, n_max] whose points it keeps"}, o.core_map);
    visit(Field{"camera_fit_max_px", "px", 0, 0, "worst residual of its 3x4 fits; null: the tile is not seen"},
          o.camera_fit_max_px);
    visit(Field{"triangulate_on_rpc", "", 0, 0, "the fit missed the plan's target: it triangulates on the RPCs"},
          o.triangulate_on_rpc);
  }
};

// A pair as the plan holds it: its figures and reason (with the views' indices), and its views'
// images and dates.
// A pair of the plan: its row of the pair table, the images the views' paths, absolute
// (config.images without ":RPCFILE").
using PlannedPair = PairTableRow;

// Who made a plan, and when: the files of a run say which satstereo, run how.
struct RunProvenance {
  std::string version;       // satstereo's (LibraryVersion)
  std::string command_line;  // the process's (Invocation), quoted for a shell; "" from a library call
  std::string time;          // UTC, ISO 8601

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"satstereo_version", "", 0, 0, "the library's version"}, o.version);
    visit(Field{"command_line", "", 0, 0, "the process's, quoted for a shell; empty from a library call"},
          o.command_line);
    visit(Field{"time", "", 0, 0, "UTC, ISO 8601"}, o.time);
  }
};

// One output tile of fusion: a window of the grid and the jobs whose points can reach it.
struct FusionTilePlan {
  int id = 0;
  std::string name;  // "f0003": its file under fused/
  int col0 = 0, row0 = 0, width = 0, height = 0;
  std::vector<int> jobs;  // ids of the jobs whose core box meets the tile's reach

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"id", "", 0, 0, "the tile's index in the plan"}, o.id);
    visit(Field{"name", "", 0, 0, "its file under fused/"}, o.name);
    auto cells = std::tie(o.col0, o.row0, o.width, o.height);
    visit(Field{"cells", "", 0, 0, "[col0, row0, width, height] on the grid"}, cells);
    visit(Field{"jobs", "", 0, 0, "ids of the jobs whose points can reach it"}, o.jobs);
  }
};

// A window of the AOI whose SIFT matches gave the plan's heights: where it is and the heights found
// there, with the margin. A job whose tile has too few matches of its own takes the heights of the
// windows around it.
struct HeightWindow {
  std::array<double, 4> box{};  // e_min n_min e_max n_max in the grid's CRS
  double min_h = 0, max_h = 0;
  int matches = 0;  // consistent matches with support

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"box", "m", 0, 0, "[e_min, n_min, e_max, n_max] in the grid's CRS"}, o.box);
    auto range = std::tie(o.min_h, o.max_h);
    visit(Field{"height_range", "m", 0, 0, "the heights found there, with the margin"}, range);
    visit(Field{"matches", "", 0, 0, "consistent matches with support"}, o.matches);
  }
};

struct RunPlan {
  int format_version = kPlanFormatVersion;
  RunProvenance created;               // when MakePlan ran (plan.json's "created")
  PipelineConfig config;               // the effective configuration, paths absolute
  std::array<double, 4> aoi_map{};     // e_min n_min e_max n_max in grid.crs
  std::array<double, 4> aoi_lonlat{};  // lon_min lat_min lon_max lat_max
  double min_h = 0, max_h = 0;         // the scene's heights (given, the DEM's, SIFT's or the RPCs' guess)
  std::string height_source;
  // One processing tile: its jobs take the scene's SIFT heights, and the job of height_pair (either
  // order) measures its pointing correction on height_matches (full-image pixels of that pair).
  bool jobs_use_run_heights = false;
  std::array<int, 2> height_pair{-1, -1};
  std::vector<PointMatch> height_matches;
  std::vector<HeightWindow> height_windows;   // with SIFT heights; empty when given or from a DEM
  std::vector<PlannedPair> pairs;             // the pairs used, best first
  std::vector<PlannedPair> pairs_considered;  // every pair, with its reason
  FusionGrid grid;
  double gsd_m = 0, tile_m = 0;
  int tile_px = 0;
  double camera_fit_target_px = 0.05;
  std::string camera_certification;  // "each job", or "each view on N sampled tiles" (large plans)
  // Per view (config.images order): what the plan read of it (its files' sizes and times, its RPC);
  // a job is reused only while its views' fingerprints are those it ran with.
  std::vector<std::string> input_fingerprints;
  std::vector<std::array<double, 4>> tiles;  // processing tiles' core boxes
  std::vector<PlannedJob> jobs;
  std::vector<FusionTilePlan> fusion_tiles;
  std::map<std::string, double> seconds;  // views, heights, pairs, tiling, plan
  double peak_rss_mb = 0;                 // of the planning process

  // plan.json's keys (plan_json.h).
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"format_version", "", 0, 0, "plan.json's format"}, o.format_version);
    visit(Field{"created", "", 0, 0, "who made the plan, and when"}, o.created);
    visit(Field{"config", "", 0, 0, "the effective configuration, paths absolute"}, o.config);
    visit(Field{"aoi_map", "m", 0, 0, "the AOI [e_min, n_min, e_max, n_max] in the grid's CRS"}, o.aoi_map);
    visit(Field{"aoi_lonlat", "deg", 0, 0, "the AOI [lon_min, lat_min, lon_max, lat_max]"}, o.aoi_lonlat);
    auto range = std::tie(o.min_h, o.max_h);
    visit(Field{"height_range", "m", 0, 0, "the scene's ellipsoidal heights"}, range);
    visit(Field{"height_range_source", "", 0, 0, "where they come from"}, o.height_source);
    visit(Field{"jobs_use_run_heights", "", 0, 0, "one processing tile: its jobs take the scene's SIFT heights"},
          o.jobs_use_run_heights);
    visit(Field{"height_pair", "", 0, 0, "the pair whose matches measured them; [-1, -1]: none"}, o.height_pair);
    visit(Field{"height_matches", "px", 0, 0, "that pair's matches, [x1, y1, x2, y2, h] in full images"},
          o.height_matches);
    visit(Field{"height_windows", "", 0, 0, "the windows of the AOI whose SIFT matches gave heights"},
          o.height_windows);
    visit(Field{"pairs", "", 0, 0, "the pairs used, best first"}, o.pairs);
    visit(Field{"pairs_considered", "", 0, 0, "every pair, with its reason"}, o.pairs_considered);
    visit(Field{"grid", "", 0, 0, "the output grid"}, o.grid);
    visit(Field{"gsd_m", "m", 0, 0, "the first image's GSD at the AOI's centre"}, o.gsd_m);
    visit(Field{"tile_m", "m", 0, 0, "processing tiles' side"}, o.tile_m);
    visit(Field{"tile_px", "px", 0, 0, "the same in pixels of the GSD"}, o.tile_px);
    visit(Field{"camera_fit_target_px", "px", 0, 0, "what a job's 3x4 fits must reach"}, o.camera_fit_target_px);
    visit(Field{"camera_certification", "", 0, 0, "\"each job\", or \"each view on N sampled tiles\""},
          o.camera_certification);
    visit(Field{"input_fingerprints", "", 0, 0, "per image (config order): its files' sizes and times, its RPC"},
          o.input_fingerprints);
    visit(Field{"tiles", "m", 0, 0, "processing tiles' core boxes"}, o.tiles);
    visit(Field{"jobs", "", 0, 0, "a pair over a processing tile, each"}, o.jobs);
    visit(Field{"fusion_tiles", "", 0, 0, "output tiles of fusion"}, o.fusion_tiles);
    visit(Field{"seconds", "s", 0, 0, "planning's steps"}, o.seconds);
    visit(Field{"peak_rss_mb", "MiB", 0, 0, "of the planning process"}, o.peak_rss_mb);
  }

  // What the jobs' results depend on (hex of a 64-bit hash of the plan without its timings and
  // without the settings of fusion and finish): a job folder of another plan is not reused.
  std::string JobsKey() const;
  // What the fused tiles depend on: the jobs' key and the fusion options.
  std::string FusionKey() const;
  // Computes the keys once (MakePlan and PlanFromJson do); later changes to the plan are not seen.
  void FreezeKeys();
  // The options every job runs with (the configuration without the settings of fusion, finish and
  // threads): plans that share it may share jobs.
  std::string OptionsKey() const;
  // What one job's result depends on: the options, its own entry (name, tile box, images, camera
  // fit), the plan's heights and CRS, and the fingerprints of the views it reads (its two, and every
  // view when the label check reads theirs). A finished job is reused by a plan, this one or one made
  // again on changed inputs, only while its key is unchanged.
  std::string JobKey(const PlannedJob& job) const;

 private:
  std::string jobs_key_, fusion_key_, options_key_;
};

struct PlanSummary {
  int jobs = 0, tiles = 0, pairs = 0, fusion_tiles = 0;
  int jobs_on_rpc = 0;  // jobs whose camera fit missed the target
  double camera_fit_max_px = 0;
  double seconds = 0;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"jobs", "", 0, 0, "jobs planned"}, o.jobs);
    visit(Field{"tiles", "", 0, 0, "processing tiles"}, o.tiles);
    visit(Field{"pairs", "", 0, 0, "pairs used"}, o.pairs);
    visit(Field{"fusion_tiles", "", 0, 0, "output tiles"}, o.fusion_tiles);
    visit(Field{"jobs_on_rpc", "", 0, 0, "jobs whose camera fit missed the target"}, o.jobs_on_rpc);
    visit(Field{"camera_fit_max_px", "px", 0, 0, "the worst job's fit"}, o.camera_fit_max_px);
    visit(Field{"seconds", "s", 0, 0, "planning's time"}, o.seconds);
  }
};

// The heights a job of tile `box` (grid CRS) takes when its own SIFT matches are too few: those of
// the plan's height windows that overlap the box (the nearest one when none does), within the plan's
// heights; the plan's heights when it has no windows.
std::array<double, 2> NeighbourHeights(const RunPlan& plan, const std::array<double, 4>& box);

// What fusion knows of the planned pairs (FusionPairs): each one's date, the mean of its views' (NaN
// when either is unknown), and its intersection angle.
FusionPairs PlannedFusionPairs(const RunPlan& plan);

// Plans the configuration. Errors: kInvalidInput (configuration), kIo, kMissingRpc, kNoOverlap (no
// AOI or no pair sees it), kDegenerateGeometry (no usable pair), kCancelled.
RunPlan MakePlan(const PipelineConfig& config, const Progress& progress = {}, PlanSummary* summary = nullptr);

// plan.json inside a run folder.
std::string PlanPath(const std::string& run_dir);
void WritePlanFile(const RunPlan& plan, const std::string& path);  // atomic; Error(kIo)
RunPlan ReadPlanFile(const std::string& path);                     // Error(kIo) unreadable, kInvalidInput

}  // namespace satstereo
