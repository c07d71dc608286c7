#include "satstereo/pipeline/fusion_run.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>

#include "input_fingerprint.h"
#include "run_inputs.h"
#include "satstereo/core/error.h"
#include "satstereo/core/loop_failure.h"
#include "satstereo/io/json_file.h"
#include "satstereo/mvs/fused_tile_file.h"
#include "satstereo/mvs/point_cloud_file.h"
#include "satstereo/pipeline/job.h"
#include "satstereo/pipeline/run_lock.h"
#include "satstereo/pipeline/threads.h"
#include "stage_clock.h"
#include "work_item.h"

namespace satstereo {

namespace {

namespace fs = std::filesystem;
using Clock = internal::StageClock;
using internal::SecondsSince;

std::string IdList(const std::vector<int>& ids) {
  std::string text;
  for (const int id : ids) {
    if (!text.empty()) text += ',';
    text += std::to_string(id);
  }
  return text;
}

CloudChunk JobChunk(const std::string& run_dir, const PlannedJob& job) {
  const std::string file = (fs::path(JobFolder(run_dir, job)) / "points.bin").string();
  CloudChunk chunk;
  chunk.bounds = {job.core_map[0], job.core_map[1], job.core_map[2], job.core_map[3]};
  chunk.load = [file] { return std::make_shared<const PointCloud>(ReadPointCloudFile(file)); };
  return chunk;
}

// FusionOptions::co_register: the pairs' shifts from the central window, computed once per run
// folder (fused/shifts.json, under a lock) from every finished job.
std::vector<PairShift> Shifts(const RunPlan& plan, const std::string& run_dir) {
  const FusionOptions& options = plan.config.fusion;
  if (!options.co_register) return {};
  const fs::path fused = fs::path(run_dir) / "fused";
  const fs::path path = fused / "shifts.json";
  const std::string key = plan.FusionKey();
  const auto read = [&]() -> std::optional<std::vector<PairShift>> {
    std::ifstream in(path);
    if (!in) return std::nullopt;
    try {
      const nlohmann::json j = nlohmann::json::parse(in);
      if (j.at("key") != key) return std::nullopt;
      std::vector<PairShift> shifts;
      for (const auto& s : j.at("shifts")) {
        PairShift p;
        p.pair_id = s.at("pair").get<std::uint16_t>();
        p.dx_m = s.at("dx_m").get<double>();
        p.dy_m = s.at("dy_m").get<double>();
        p.dz_m = s.at("dz_m").get<double>();
        p.cells = s.at("cells").get<std::int64_t>();
        p.applied = s.at("applied").get<bool>();
        shifts.push_back(p);
      }
      return shifts;
    } catch (const std::exception&) {
      return std::nullopt;
    }
  };
  if (auto shifts = read()) return *shifts;
  // Every worker computes the same shifts; the lock only saves the others the work.
  internal::WorkItemLock lock((fused / ".locks" / "shifts.lock").string());
  if (auto shifts = read()) return *shifts;
  std::vector<CloudChunk> chunks;
  for (const PlannedJob& job : plan.jobs) {
    const std::optional<JobStatus> s = ReadJobStatus(plan, run_dir, job);
    if (s && s->state == JobState::kDone) chunks.push_back(JobChunk(run_dir, job));
  }
  const std::vector<PairShift> shifts = RegisterPairShifts(plan.grid, chunks, options);
  nlohmann::json list = nlohmann::json::array();
  for (const PairShift& s : shifts) {
    list.push_back({{"pair", s.pair_id},
                    {"dx_m", s.dx_m},
                    {"dy_m", s.dy_m},
                    {"dz_m", s.dz_m},
                    {"cells", s.cells},
                    {"applied", s.applied}});
  }
  WriteJsonFile(path.string(), {{"key", key}, {"shifts", list}});
  return shifts;
}

}  // namespace

std::string FusedTilePath(const std::string& run_dir, const FusionTilePlan& tile) {
  return (fs::path(run_dir) / "fused" / (tile.name + ".tile")).string();
}

std::string FusedTileKey(const RunPlan& plan, const std::vector<int>& used_jobs) {
  // The jobs' inputs too: a job run again on a changed view makes its tiles stale.
  std::string inputs;
  for (const int id : used_jobs) {
    const PlannedJob& job = plan.jobs[static_cast<std::size_t>(id)];
    inputs += internal::JobInputsKey(plan.input_fingerprints, job.first, job.second);
  }
  return plan.FusionKey() + " jobs " + std::to_string(used_jobs.size()) + ":" + IdList(used_jobs) + " inputs " +
         internal::HashHex(inputs);
}

void SplitTileJobs(const FusionTilePlan& tile, const std::vector<std::optional<JobState>>& states,
                   std::vector<int>* finished, std::vector<int>* missing) {
  finished->clear();
  missing->clear();
  for (const int id : tile.jobs) {
    const std::optional<JobState>& s = states[static_cast<std::size_t>(id)];
    if (s == JobState::kDone || s == JobState::kReused) {
      finished->push_back(id);
    } else if (!s || *s == JobState::kFailed) {
      missing->push_back(id);
    }  // outside: nothing to fuse
  }
}

bool FuseTilesOptions::Check(std::string* why) const { return CheckFieldRanges(*this, why); }

FuseTilesSummary FuseTiles(const RunPlan& plan, const std::string& run_dir, const std::vector<int>& ids,
                           const FuseTilesOptions& options) {
  const auto start = Clock::now();
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "fuse: " + why);
  for (const int id : ids) {
    if (id < 0 || id >= static_cast<int>(plan.fusion_tiles.size())) {
      throw Error(ErrorCategory::kInvalidInput, "fusion tile " + std::to_string(id) + " is not in the plan (" +
                                                    std::to_string(plan.fusion_tiles.size()) + " tiles)");
    }
  }
  UseThreads(options.threads.value_or(plan.config.threads));
  const RunFolderLock folder(run_dir, RunFolderLock::Mode::kShared, "fuse");
  // Refuse before any work when jobs are missing.
  std::vector<std::vector<int>> finished(ids.size()), missing(ids.size());
  std::vector<int> all_missing;
  // Each job's status read once, only those of the selected tiles.
  std::vector<std::optional<JobState>> states(plan.jobs.size());
  std::vector<bool> read(plan.jobs.size(), false);
  for (const int t : ids) {
    for (const int id : plan.fusion_tiles[static_cast<std::size_t>(t)].jobs) {
      if (read[static_cast<std::size_t>(id)]) continue;
      read[static_cast<std::size_t>(id)] = true;
      if (const std::optional<JobStatus> s = ReadJobStatus(plan, run_dir, plan.jobs[static_cast<std::size_t>(id)])) {
        states[static_cast<std::size_t>(id)] = s->state;
      }
    }
  }
  for (std::size_t k = 0; k < ids.size(); ++k) {
    SplitTileJobs(plan.fusion_tiles[static_cast<std::size_t>(ids[k])], states, &finished[k], &missing[k]);
    all_missing.insert(all_missing.end(), missing[k].begin(), missing[k].end());
  }
  std::sort(all_missing.begin(), all_missing.end());
  all_missing.erase(std::unique(all_missing.begin(), all_missing.end()), all_missing.end());
  if (!all_missing.empty() && !options.allow_missing) {
    std::string names;
    for (std::size_t i = 0; i < all_missing.size() && i < 20; ++i) {
      const PlannedJob& j = plan.jobs[static_cast<std::size_t>(all_missing[i])];
      if (!names.empty()) names += ", ";
      names += std::to_string(j.id) + " (" + j.name + ")";
    }
    if (all_missing.size() > 20) names += ", ... (" + std::to_string(all_missing.size()) + " in all)";
    throw Error(ErrorCategory::kInvalidInput, run_dir +
                                                  ": the fusion tiles need jobs that have not finished: " + names +
                                                  "; run them (satstereo run), or fuse what exists (--allow-missing)");
  }
  std::error_code ec;
  const fs::path fused = fs::path(run_dir) / "fused";
  fs::create_directories(fused / ".locks", ec);
  if (ec) throw Error(ErrorCategory::kIo, fused.string() + ": cannot create: " + ec.message());
  const std::vector<PairShift> shifts = Shifts(plan, run_dir);
  const FusionPairs pairs = PlannedFusionPairs(plan);

  FuseTilesSummary summary;
  summary.selected = static_cast<int>(ids.size());
  summary.missing_jobs = all_missing;
  const int n = static_cast<int>(ids.size());
  std::mutex mutex;
  LoopFailure failure;
  int done = 0;
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < n; ++k) {
    failure.Run([&] {
      const FusionTilePlan& tile = plan.fusion_tiles[static_cast<std::size_t>(ids[static_cast<std::size_t>(k)])];
      const std::string path = FusedTilePath(run_dir, tile);
      const std::string key = FusedTileKey(plan, finished[static_cast<std::size_t>(k)]);
      internal::WorkItemLock lock((fused / ".locks" / (tile.name + ".lock")).string());
      bool busy = !lock.held(), reused = false;
      FusedTileCounts counts;
      if (!busy && ReadFusedTileKey(path) == key) {
        counts = ReadFusedTileCounts(path);
        reused = true;
      } else if (!busy) {
        internal::RemoveAtomicTemporaries(fused.string(), tile.name);
        std::vector<CloudChunk> chunks;
        for (const int id : finished[static_cast<std::size_t>(k)]) {
          chunks.push_back(JobChunk(run_dir, plan.jobs[static_cast<std::size_t>(id)]));
        }
        FusedTileFile file;
        file.key = key;
        file.rasters = FuseTile(plan.grid, CellWindow{tile.col0, tile.row0, tile.width, tile.height}, chunks, shifts,
                                pairs, plan.config.fusion, &file.counts);
        WriteFusedTileFile(path, file);
        counts = file.counts;
      }
      {
        std::lock_guard<std::mutex> guard(mutex);
        if (busy) {
          ++summary.busy;
        } else {
          summary.counts += counts;
          ++(reused ? summary.reused : summary.fused);
        }
        ++done;
        if (!failure.failed()) options.progress.Report(static_cast<double>(done) / n, "fusion");
      }
    });
  }
  failure.Rethrow();
  summary.seconds = SecondsSince(start);
  summary.peak_rss_mb = internal::PeakRssMb();
  return summary;
}

}  // namespace satstereo
