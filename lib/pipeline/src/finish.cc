#include "satstereo/pipeline/finish.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <type_traits>

#include "report.h"
#include "run_inputs.h"
#include "satstereo/core/calendar.h"
#include "satstereo/core/concurrent_tasks.h"
#include "satstereo/core/error.h"
#include "satstereo/core/thread_count.h"
#include "satstereo/io/json_file.h"
#include "satstereo/mvs/flat_regions.h"
#include "satstereo/mvs/fused_tile_file.h"
#include "satstereo/mvs/fusion_files.h"
#include "satstereo/mvs/point_cloud_file.h"
#include "satstereo/mvs/vertical_datum.h"
#include "satstereo/pipeline/fusion_run.h"
#include "satstereo/pipeline/pipeline_config_json.h"
#include "satstereo/pipeline/preview.h"
#include "satstereo/pipeline/run_lock.h"
#include "stage_clock.h"

namespace satstereo {

namespace {

namespace fs = std::filesystem;
using Clock = internal::StageClock;
using internal::SecondsSince;

// Writes the jobs' points into one cloud file (CloudPlyFile or CloudLasFile), one job at a time
// through one buffer; with `geoid`, the points' heights orthometric.
template <typename CloudFile>
void WriteCloud(const fs::path& path, const RunPlan& plan, const std::string& run_dir,
                const std::vector<JobStatus>& statuses, const VerticalDatum& vertical, const GeoidOnGrid* geoid) {
  bool points = false;
  for (const JobStatus& s : statuses) points = points || (s.finished() && s.points > 0);
  const std::optional<ProjectedCrs> crs = points ? std::optional<ProjectedCrs>(plan.grid.crs) : std::nullopt;
  std::optional<CloudFile> opened;
  if constexpr (std::is_same_v<CloudFile, CloudLasFile>) {
    // The points' GPS times: when the pair's left view was taken (NaN when its metadata has no date).
    std::vector<double> times;
    for (const PlannedPair& pair : plan.pairs) {
      times.push_back((pair.dates[0] ? DaysOfIsoDateTime(*pair.dates[0]) : std::nullopt)
                          .value_or(std::numeric_limits<double>::quiet_NaN()));
    }
    opened.emplace(path.string(), crs, vertical, std::move(times));
  } else {
    opened.emplace(path.string(), crs, vertical);
  }
  CloudFile& file = *opened;
  PointCloud cloud;
  for (std::size_t k = 0; k < plan.jobs.size(); ++k) {
    if (!statuses[k].finished()) continue;
    ReadPointCloudFile((fs::path(JobFolder(run_dir, plan.jobs[k])) / "points.bin").string(), &cloud);
    if (geoid != nullptr) {
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        cloud.height_m[i] -= geoid->UndulationM(cloud.easting_m[i], cloud.northing_m[i]);
      }
    }
    file.Add(cloud);
  }
  file.Commit();
}

}  // namespace

const std::vector<std::string>& RunOutputNames() {
  static const std::vector<std::string> names = {
      "dsm.tif",    "labels.tif.aux.xml", "labels.qml",  "labels.tif",  "count.tif",
      "spread.tif", "uncertainty.tif",    "change.tif",  "ortho.tif",   "filled.tif",
      "cloud.ply",  "cloud.las",          "preview.png", "report.json", "config.effective.json"};
  return names;
}

namespace {

// The jobs as this process ran them, else as their folders hold them.
std::vector<JobStatus> JobStatuses(const RunPlan& plan, const std::string& run_dir, const FinishOptions& options) {
  std::vector<JobStatus> statuses = options.job_statuses;
  if (statuses.size() == plan.jobs.size()) return statuses;
  statuses.assign(plan.jobs.size(), JobStatus{});
  for (std::size_t k = 0; k < plan.jobs.size(); ++k) {
    if (std::optional<JobStatus> s = ReadJobStatus(plan, run_dir, plan.jobs[k])) {
      statuses[k] = *s;
    } else {
      statuses[k].state = JobState::kFailed;
      statuses[k].reason = kJobNotRun;
    }
  }
  return statuses;
}

// Which fused tiles are there, each fused from the jobs finished now; the others' names, and the jobs
// the tiles lack.
struct FusedTiles {
  std::vector<bool> present;
  std::vector<std::string> missing;
  std::vector<int> missing_jobs;  // sorted, once each
};

FusedTiles FindFusedTiles(const RunPlan& plan, const std::string& run_dir, const std::vector<JobStatus>& statuses) {
  std::vector<std::optional<JobState>> states(plan.jobs.size());
  for (std::size_t k = 0; k < plan.jobs.size(); ++k) {
    if (statuses[k].state != JobState::kBusy) states[k] = statuses[k].state;  // busy: no result yet
  }
  FusedTiles out;
  out.present.assign(plan.fusion_tiles.size(), false);
  for (std::size_t t = 0; t < plan.fusion_tiles.size(); ++t) {
    const FusionTilePlan& tile = plan.fusion_tiles[t];
    std::vector<int> finished, lacking;
    SplitTileJobs(tile, states, &finished, &lacking);
    out.missing_jobs.insert(out.missing_jobs.end(), lacking.begin(), lacking.end());
    out.present[t] = ReadFusedTileKey(FusedTilePath(run_dir, tile)) == FusedTileKey(plan, finished);
    if (!out.present[t]) out.missing.push_back(tile.name);
  }
  std::sort(out.missing_jobs.begin(), out.missing_jobs.end());
  out.missing_jobs.erase(std::unique(out.missing_jobs.begin(), out.missing_jobs.end()), out.missing_jobs.end());
  return out;
}

// Error(kInvalidInput) naming the missing tiles and why: the jobs they lack, by name and reason (a
// failed batch task's log may be gone).
[[noreturn]] void RefuseMissingTiles(const RunPlan& plan, const std::string& run_dir,
                                     const std::vector<JobStatus>& statuses, const FusedTiles& tiles) {
  std::string names;
  for (std::size_t i = 0; i < tiles.missing.size() && i < 20; ++i) {
    if (i > 0) names += ", ";
    names += tiles.missing[i];
  }
  if (tiles.missing.size() > 20) names += ", ... (" + std::to_string(tiles.missing.size()) + " in all)";
  std::string jobs;
  for (std::size_t i = 0; i < tiles.missing_jobs.size() && i < 10; ++i) {
    const std::size_t k = static_cast<std::size_t>(tiles.missing_jobs[i]);
    jobs += (i > 0 ? "; " : "") + std::to_string(plan.jobs[k].id) + " (" + plan.jobs[k].name +
            "): " + (statuses[k].state == JobState::kBusy ? "running" : statuses[k].reason);
  }
  if (tiles.missing_jobs.size() > 10) jobs += "; ... (" + std::to_string(tiles.missing_jobs.size()) + " in all)";
  if (!jobs.empty()) jobs = "; they need jobs that have not finished: " + jobs;
  throw Error(ErrorCategory::kInvalidInput, run_dir + ": fusion tiles missing or older than their jobs: " + names +
                                                jobs +
                                                "; run satstereo run and fuse, or finish without them "
                                                "(--allow-missing)");
}

// The run's counts of jobs and points.
PipelineSummary CountJobs(const std::vector<JobStatus>& statuses) {
  PipelineSummary summary;
  summary.jobs = static_cast<int>(statuses.size());
  for (const JobStatus& s : statuses) {
    summary.done += s.finished();
    summary.reused += s.state == JobState::kReused || (s.state == JobState::kDone && s.reused_after_unix_s > 0);
    summary.failed += s.state == JobState::kFailed;
    summary.outside += s.state == JobState::kOutside;
    if (s.finished()) summary.points += s.points;
  }
  return summary;
}

// Writes every output of the run into `staging`, report.json last, and returns the summary.
PipelineSummary WriteOutputs(const RunPlan& plan, const std::string& run_dir, const FinishOptions& options,
                             const std::vector<JobStatus>& statuses, const FusedTiles& tiles, const fs::path& staging,
                             Clock::time_point start) {
  const PipelineConfig& config = plan.config;
  const bool labels = !config.labels.empty();
  FusedTileFile tile;  // one buffer for every read
  const auto read = [&](std::size_t t) -> FusedTileFile& {
    ReadFusedTileFile(FusedTilePath(run_dir, plan.fusion_tiles[t]), &tile);
    return tile;
  };
  // Flat regions across tiles (labels only): a first pass finds them, a second (over the tiles
  // they touch) their median heights.
  TiledFlatRegions flat(labels ? config.flat_regions : FlatRegionOptions{}, plan.grid.width);
  FlatRegionSummary flat_summary;
  if (labels && !config.flat_regions.labels.empty()) {
    for (std::size_t t = 0; t < plan.fusion_tiles.size(); ++t) {
      if (tiles.present[t]) flat.Scan(read(t).rasters);
    }
    flat.Join();
    for (std::size_t t = 0; t < plan.fusion_tiles.size(); ++t) {
      const FusionTilePlan& f = plan.fusion_tiles[t];
      if (tiles.present[t] && flat.NeedsRefine(f.col0, f.row0)) flat.Refine(read(t).rasters);
    }
    flat_summary = flat.Resolve();
  }
  options.progress.Report(0.2, "finish: flat regions");
  FusionFileOptions files;
  files.labels = labels;
  files.filled = config.fusion.fill_holes;
  files.change = config.fusion.change_policy != ChangePolicy::kMedian;
  files.vertical.name = config.vertical_datum;
  std::optional<GeoidOnGrid> geoid;
  if (!files.vertical.ellipsoidal()) geoid.emplace(files.vertical, plan.grid);
  FusedRasterFiles mosaic(staging.string(), plan.grid, files);
  PreviewSamples preview(plan.grid);
  FusedTileCounts counts;
  std::array<std::int64_t, internal::kReportedBoundsM.size()> below_bound{};
  for (std::size_t t = 0; t < plan.fusion_tiles.size(); ++t) {
    if (!tiles.present[t]) continue;
    read(t);
    const FusedRasters& r = tile.rasters;
    for (int y = 0; y < r.dsm.height(); ++y) {
      for (int x = 0; x < r.dsm.width(); ++x) {
        if (std::isnan(r.dsm(x, y))) continue;
        for (std::size_t b = 0; b < below_bound.size(); ++b)
          below_bound[b] += r.bound68(x, y) < internal::kReportedBoundsM[b];
      }
    }
    if (labels) flat.Apply(&tile.rasters);
    if (geoid) geoid->ToOrthometric(&tile.rasters);
    mosaic.Write(tile.rasters);
    preview.Take(tile.rasters);
    counts += tile.counts;
    options.progress.Report(0.2 + 0.5 * (t + 1) / plan.fusion_tiles.size(), "finish: mosaics");
  }
  // The files are independent: the two clouds (the longest), the preview and each raster's COG copy
  // run side by side on the run's threads.
  std::vector<std::function<void()>> writes;
  const GeoidOnGrid* undulations = geoid ? &*geoid : nullptr;
  if (config.write_cloud) {
    writes.push_back(
        [&] { WriteCloud<CloudPlyFile>(staging / "cloud.ply", plan, run_dir, statuses, files.vertical, undulations); });
    writes.push_back(
        [&] { WriteCloud<CloudLasFile>(staging / "cloud.las", plan, run_dir, statuses, files.vertical, undulations); });
  }
  writes.push_back([&] { WritePreview((staging / "preview.png").string(), plan.grid, preview, labels); });
  for (std::function<void()>& commit : mosaic.CommitTasks()) writes.push_back(std::move(commit));
  RunConcurrently(writes, UsableThreadCount(config.threads));
  WriteJsonFile((staging / "config.effective.json").string(), PipelineConfigToJson(config));

  PipelineSummary summary = CountJobs(statuses);
  const std::int64_t cells = std::int64_t{plan.grid.width} * plan.grid.height;
  summary.completeness = static_cast<double>(counts.cells_valid) / std::max<std::int64_t>(1, cells);
  internal::RunReport report;
  report.plan = &plan;
  report.run_dir = run_dir;
  report.statuses = &statuses;
  report.counts = counts;
  report.cells_below_bound = below_bound;
  report.flat = &flat_summary;
  report.missing_tiles = tiles.missing;
  report.missing_jobs = tiles.missing_jobs;
  report.seconds = options.seconds;
  report.seconds["write"] = SecondsSince(start);
  report.seconds["total"] = options.seconds_before + SecondsSince(start);
  report.summary = &summary;
  WriteJsonFile((staging / "report.json").string(), internal::ReportToJson(report));
  return summary;
}

}  // namespace

PipelineSummary FinishRun(const RunPlan& plan, const std::string& run_dir, const FinishOptions& options) {
  const auto start = Clock::now();
  const RunFolderLock folder(run_dir, RunFolderLock::Mode::kExclusive, "finish");
  const std::vector<JobStatus> statuses = JobStatuses(plan, run_dir, options);
  CheckSomeJobFinished(statuses);  // as dsm refuses a run without a point
  const FusedTiles tiles = FindFusedTiles(plan, run_dir, statuses);
  if (!tiles.missing.empty() && !options.allow_missing) RefuseMissingTiles(plan, run_dir, statuses, tiles);
  const fs::path staging = fs::path(run_dir) / ".staging";
  std::error_code ec;
  fs::remove_all(staging, ec);
  fs::create_directories(staging, ec);
  if (ec) throw Error(ErrorCategory::kIo, staging.string() + ": cannot create: " + ec.message());
  PipelineSummary summary;
  try {
    summary = WriteOutputs(plan, run_dir, options, statuses, tiles, staging, start);
    for (const std::string& name : RunOutputNames()) {
      const fs::path from = staging / name;
      if (!fs::exists(from, ec)) continue;
      fs::rename(from, fs::path(run_dir) / name, ec);
      if (ec) {
        throw Error(ErrorCategory::kIo,
                    (fs::path(run_dir) / name).string() + ": cannot move into place: " + ec.message());
      }
    }
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
  fs::remove_all(staging, ec);
  options.progress.Done("done");  // every output is in place
  summary.report = (fs::path(run_dir) / "report.json").string();
  summary.seconds = SecondsSince(start);
  return summary;
}

}  // namespace satstereo
