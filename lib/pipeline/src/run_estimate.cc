#include "satstereo/pipeline/run_estimate.h"

#include <algorithm>
#include <cmath>

namespace satstereo {

namespace {

// Measured on the city preset (2 x 2 km, 12 views, 10 pairs, tiles of 768 px), 2026-12-24.
constexpr double kCoreSecondsPerJob = 1.86;
constexpr double kMeasuredTilePx = 768;
constexpr double kLibrariesMb = 60;         // the process before any job (finish alone, README)
constexpr double kSiftBytesPerPixel = 235;  // pointing_correction.h, per pixel of its block
constexpr int kSiftBlockPx = 768;
// Per crop pixel: two 16-bit images and their masks, the labels, the disparity, confidence and
// fate, the intensities and the points (6 doubles and floats) that triangulation keeps.
constexpr double kCropBytesPerPixel = 2 * 3 + 1 + 12 + 4 + 40;

}  // namespace

RunEstimate EstimateRun(const RunPlan& plan) {
  RunEstimate e;
  e.fusion_tiles = static_cast<int>(plan.fusion_tiles.size());
  for (const PlannedJob& job : plan.jobs) {
    ++e.jobs;
    e.jobs_outside += std::isnan(job.camera_fit_max_px);  // the left view does not see the tile
  }
  const double tile = std::max(1, plan.tile_px);
  const double crop = tile + 2.0 * plan.config.tile_overlap_px;
  const double strip_mb =
      plan.config.matching.sgm.strip_memory_mb > 0 ? plan.config.matching.sgm.strip_memory_mb : 256.0;
  const double sift_px = std::pow(std::min<double>(kSiftBlockPx, crop), 2);
  e.worker_mb = kLibrariesMb + strip_mb + (kSiftBytesPerPixel * sift_px + kCropBytesPerPixel * crop * crop) / 1e6;
  e.core_seconds = (e.jobs - e.jobs_outside) * kCoreSecondsPerJob * (tile / kMeasuredTilePx) * (tile / kMeasuredTilePx);
  return e;
}

}  // namespace satstereo
