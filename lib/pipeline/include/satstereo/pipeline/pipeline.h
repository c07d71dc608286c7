#pragma once

// `satstereo dsm` as a library call: images -> views -> AOI -> pairs -> tiles x pairs (rectify, match,
// triangulate; one job each) -> fusion -> files (DESIGN.md, "Data flow" and "Scale").
//
// The output folder holds the plan (tiles.json) written before any work, one folder per job under
// tiles/ (its points and status.json, each written under a temporary name), and at the end dsm.tif,
// labels.tif (with labels), count.tif, spread.tif, cloud.ply, preview.png, report.json and
// config.effective.json, staged and moved into place only when all are complete.

#include <atomic>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "satstereo/core/error.h"
#include "satstereo/core/progress.h"
#include "satstereo/mvs/view_geometry.h"
#include "satstereo/pipeline/pipeline_config.h"
#include "satstereo/rectify/rectify_tile.h"
#include "satstereo/sgm/sgm.h"

namespace satstereo {

// One job: a pair over one tile of the AOI.
struct PipelineJob {
  int id = 0;
  std::string name;                  // "t003_p01": its folder under tiles/
  int tile = 0, pair = 0;            // indices into the plan's tiles and pairs
  int first = 0, second = 0;         // image indices (left, right)
  std::array<double, 4> core_utm{};  // e_min n_min e_max n_max: the points kept
};

struct JobStatus {
  std::string status;  // "done", "failed", "outside" (the pair does not see the tile), "skipped" (resumed)
  std::string reason;  // for failed and outside
  ErrorCategory category = ErrorCategory::kNumericalFailure;  // of a failure
  std::int64_t points = 0;
  double seconds = 0, seconds_rectify = 0, seconds_match = 0, seconds_triangulate = 0, seconds_label_check = 0;
  nlohmann::json details;  // rectification, matching and triangulation figures
};

// Replaceable stages. An empty function uses satstereo's own.
struct PipelineHooks {
  // The disparity of a rectified tile (x_right = x_left - d, NaN invalid) and a confidence in [0, 1].
  std::function<DisparityMaps(const RectifiedTile& tile, const SgmOptions& options, const SemanticPrior* prior)> match;
  // The rectified tile of a job (e.g. precomputed); `request` is what satstereo would do.
  std::function<RectifiedTile(const PipelineJob& job, const TileRectifyRequest& request)> rectify;
};

struct PipelineRunOptions {
  bool resume = false;     // reuse the jobs finished by an earlier run of the same configuration
  bool overwrite = false;  // start over in an existing output folder
  Progress progress;       // stage, tile i/n, elapsed and remaining time in the message
  std::function<void(const PipelineJob&, const JobStatus&)> on_job;  // each finished job (failures included)
};

struct PipelineSummary {
  int jobs = 0, done = 0, failed = 0, outside = 0, reused = 0;
  std::int64_t points = 0;
  double completeness = 0;  // share of the grid's cells with a height
  std::string report;       // path of report.json
  double seconds = 0;
};

// Runs the configuration into out_dir. Errors: kInvalidInput (configuration, an existing output
// folder without resume or overwrite, a resumed folder of another configuration), kIo (files),
// kMissingRpc, kNoOverlap (no AOI or no pair sees it), kDegenerateGeometry (no usable pair: e.g. the
// same image twice), kCancelled (progress). A job that fails is reported with its reason in
// report.json and the run goes on; when every job fails, the run fails with the first reason.
PipelineSummary RunPipeline(const PipelineConfig& config, const std::string& out_dir,
                            const PipelineRunOptions& options = {}, const PipelineHooks& hooks = {});

}  // namespace satstereo
