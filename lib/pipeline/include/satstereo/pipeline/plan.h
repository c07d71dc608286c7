#pragma once

// The first stage of a run: everything decided once (views, AOI, grid, scene heights, pairs with
// their reasons, processing tiles, jobs with stable ids, fusion tiles), written as plan.json. The
// later stages (job.h, fusion_run.h, finish.h) read the plan and never decide again, so any number
// of processes on any number of machines can share one run folder.

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "satstereo/core/progress.h"
#include "satstereo/mvs/fusion.h"
#include "satstereo/mvs/pair_selection.h"
#include "satstereo/pipeline/pipeline_config.h"
#include "satstereo/rectify/rectification.h"

namespace satstereo {

// plan.json's format: a plan of another version is refused with a message naming both. Version 3:
// "epsg" (any projected CRS) replaced "utm_epsg".
inline constexpr int kPlanFormatVersion = 4;

// One job: a pair over one processing tile of the AOI.
struct PlannedJob {
  int id = 0;
  std::string name;                  // "t003_p01": its folder under jobs/
  int tile = 0, pair = 0;            // indices into the plan's tiles and pairs
  int first = 0, second = 0;         // image indices (left, right)
  std::array<double, 4> core_utm{};  // e_min n_min e_max n_max: the points kept
  // The 3x4 projections' worst residual against the RPCs over the job's windows and the plan's
  // heights (both images), and whether it exceeds the plan's target so that the job triangulates on
  // the RPCs themselves (TriangulationOptions::refine_on_rpc). NaN: the left image does not see the tile.
  double camera_fit_max_px = 0;
  bool triangulate_on_rpc = false;
};

// A pair as the plan holds it: its figures and reason (with the views' indices), and its views'
// images and dates.
struct PlannedPair {
  PairFigures figures;
  std::array<std::string, 2> images;  // the views' image paths, absolute (config.images without ":RPCFILE")
  std::array<std::string, 2> dates;   // ISO 8601; "" when unknown
};

// Who made a plan, and when: the files of a run say which satstereo, run how.
struct RunProvenance {
  std::string version;       // satstereo's (LibraryVersion)
  std::string command_line;  // the process's (Invocation), quoted for a shell; "" from a library call
  std::string time;          // UTC, ISO 8601
};

// One output tile of fusion: a window of the grid and the jobs whose points can reach it.
struct FusionTilePlan {
  int id = 0;
  std::string name;  // "f0003": its file under fused/
  int col0 = 0, row0 = 0, width = 0, height = 0;
  std::vector<int> jobs;  // ids of the jobs whose core box meets the tile's reach
};

// A window of the AOI whose SIFT matches gave the plan's heights: where it is and the heights found
// there, with the margin. A job whose tile has too few matches of its own takes the heights of the
// windows around it.
struct HeightWindow {
  std::array<double, 4> box{};  // e_min n_min e_max n_max in the grid's CRS
  double min_h = 0, max_h = 0;
  int matches = 0;  // consistent matches with support
};

struct RunPlan {
  int format_version = kPlanFormatVersion;
  RunProvenance created;               // when MakePlan ran (plan.json's "created")
  PipelineConfig config;               // the effective configuration, paths absolute
  std::array<double, 4> aoi_utm{};     // e_min n_min e_max n_max in grid.crs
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
};

// The heights a job of tile `box` (grid CRS) takes when its own SIFT matches are too few: those of
// the plan's height windows that overlap the box (the nearest one when none does), within the plan's
// heights; the plan's heights when it has no windows.
std::array<double, 2> NeighbourHeights(const RunPlan& plan, const std::array<double, 4>& box);

// Plans the configuration. Errors: kInvalidInput (configuration), kIo, kMissingRpc, kNoOverlap (no
// AOI or no pair sees it), kDegenerateGeometry (no usable pair), kCancelled.
RunPlan MakePlan(const PipelineConfig& config, const Progress& progress = {}, PlanSummary* summary = nullptr);

// plan.json inside a run folder.
std::string PlanPath(const std::string& run_dir);
void WritePlanFile(const RunPlan& plan, const std::string& path);  // atomic; Error(kIo)
RunPlan ReadPlanFile(const std::string& path);                     // Error(kIo) unreadable, kInvalidInput

}  // namespace satstereo
