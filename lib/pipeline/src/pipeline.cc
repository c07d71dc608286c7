#include "satstereo/pipeline/pipeline.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <utility>
#include <vector>

#include "input_fingerprint.h"
#include "satstereo/core/error.h"
#include "satstereo/core/log.h"
#include "satstereo/core/outputs_and_inputs.h"
#include "satstereo/mvs/view_files.h"
#include "satstereo/pipeline/schedule.h"
#include "stage_clock.h"

namespace satstereo {

namespace {

namespace fs = std::filesystem;
using Clock = internal::StageClock;
using internal::SecondsSince;

// Nothing, or only the folder's lock file (a run that failed before its first job leaves it).
bool HoldsNothing(const std::string& dir) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().filename() != fs::path(RunFolderLock::LockPath(dir)).filename()) return false;
  }
  return !ec;
}

// What a run wrote into a folder that held nothing, so that the same command may run again as if it
// never had; the lock file stays (others may have it open).
void RemoveRunFiles(const std::string& dir) {
  std::error_code ec;
  for (const std::string& name : RunOutputNames()) fs::remove(fs::path(dir) / name, ec);
  for (const char* name : {"jobs", "fused", ".staging"}) fs::remove_all(fs::path(dir) / name, ec);
  fs::remove(PlanPath(dir), ec);
}

}  // namespace

std::vector<std::string> RunInputFiles(const PipelineConfig& config) {
  std::vector<std::string> files;
  for (const std::string& image : config.images) {
    const ImageSpec spec = ParseImageSpec(image);
    files.push_back(spec.image);
    files.push_back(spec.rpc_file);
  }
  files.insert(files.end(), config.labels.begin(), config.labels.end());
  for (const std::string* f : {&config.dem, &config.geoid, &config.vertical_datum}) files.push_back(*f);
  std::erase(files, std::string());
  return files;
}

void CheckRunSparesInputs(const PipelineConfig& config, const std::string& out_dir) {
  const std::vector<std::string> inputs = RunInputFiles(config);
  std::vector<std::string> outputs = {PlanPath(out_dir)};
  for (const std::string& name : RunOutputNames()) outputs.push_back((fs::path(out_dir) / name).string());
  CheckOutputsSpareInputs(outputs, inputs);
  // The folders a run removes whole (--overwrite) and rewrites.
  std::error_code ec;
  for (const char* name : {"jobs", "fused", ".staging"}) {
    const fs::path folder = fs::weakly_canonical(fs::absolute(fs::path(out_dir) / name, ec), ec);
    for (const std::string& in : inputs) {
      const fs::path file = fs::weakly_canonical(fs::absolute(in, ec), ec);
      const auto [f, i] = std::mismatch(folder.begin(), folder.end(), file.begin(), file.end());
      if (f == folder.end()) {
        throw Error(ErrorCategory::kInvalidInput,
                    in + ": an input inside the run's " + name + " folder, which the run rewrites: move it");
      }
    }
  }
}

namespace {

// Job folders and fused tiles of names the plan does not hold (an earlier plan's): removed, so that
// the folder holds this plan's work only.
void RemoveWorkNotInPlan(const std::string& out_dir, const RunPlan& plan) {
  std::set<std::string> jobs, tiles;
  for (const PlannedJob& j : plan.jobs) jobs.insert(j.name);
  for (const FusionTilePlan& f : plan.fusion_tiles) tiles.insert(f.name + ".tile");
  std::error_code ec;
  for (const auto& [folder, names] : {std::pair{"jobs", &jobs}, std::pair{"fused", &tiles}}) {
    std::vector<fs::path> stale;
    for (fs::directory_iterator it(fs::path(out_dir) / folder, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (!name.starts_with('.') && !names->count(name)) stale.push_back(it->path());
    }
    for (const fs::path& p : stale) fs::remove_all(p, ec);
  }
}

}  // namespace

void CheckRunFolder(const std::string& out_dir, bool resume, bool overwrite) {
  if (out_dir.empty()) throw Error(ErrorCategory::kInvalidInput, "the output folder is empty (\"\")");
  std::error_code ec;
  const bool exists = fs::exists(out_dir, ec);
  if (exists && !fs::is_directory(out_dir, ec)) {
    throw Error(ErrorCategory::kIo, out_dir + ": exists and is not a folder");
  }
  if (!exists || HoldsNothing(out_dir) || overwrite) return;
  if (!resume) {
    throw Error(
        ErrorCategory::kInvalidInput,
        out_dir + ": the output folder exists: use --resume to reuse its finished jobs or --overwrite to start over");
  }
  if (!fs::exists(PlanPath(out_dir), ec)) {
    throw Error(ErrorCategory::kInvalidInput,
                out_dir + ": not a run folder (it holds no plan.json): use --overwrite, or another folder");
  }
}

RunFolderLock PrepareRunFolder(const std::string& out_dir, const RunPlan& plan, bool resume, bool overwrite,
                               const std::string& what) {
  CheckRunFolder(out_dir, resume, overwrite);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw Error(ErrorCategory::kIo, out_dir + ": cannot create the output folder: " + ec.message());
  RunFolderLock lock(out_dir, RunFolderLock::Mode::kExclusive, what);
  CheckRunFolder(out_dir, resume, overwrite);  // again, now that no other run can change it
  const bool empty = HoldsNothing(out_dir);
  if (!empty && overwrite) RemoveRunFiles(out_dir);
  if (!empty && resume && !overwrite && fs::exists(PlanPath(out_dir), ec)) {
    RunPlan old;
    try {
      old = ReadPlanFile(PlanPath(out_dir));
    } catch (const Error& e) {
      throw Error(e.category(), std::string(e.what()) + ": use --overwrite");
    }
    if (old.OptionsKey() != plan.OptionsKey()) {
      throw Error(ErrorCategory::kInvalidInput, out_dir +
                                                    ": the folder holds a run of another plan (other options): use "
                                                    "--overwrite, or another folder");
    }
    if (old.JobsKey() != plan.JobsKey()) {
      // The same options on changed inputs (an RPC moves the AOI, the heights, the geometry): the new
      // plan replaces the old, and the jobs it leaves as they were are reused (their keys say which).
      const std::string changed =
          internal::ChangedViews(plan.config.images, old.input_fingerprints, plan.input_fingerprints);
      LogInfo(out_dir + ": planned again" + (changed.empty() ? std::string() : " (changed since: " + changed + ")") +
              "; the jobs whose inputs and plan entries are unchanged are reused");
      RemoveWorkNotInPlan(out_dir, plan);
    }
  }
  fs::create_directories(fs::path(out_dir) / "jobs", ec);
  if (ec) throw Error(ErrorCategory::kIo, out_dir + ": cannot create the output folder: " + ec.message());
  // Writable? (a read-only folder must fail here, before any work)
  const fs::path probe = fs::path(out_dir) / ".write_test";
  {
    std::ofstream test(probe);
    if (!test) throw Error(ErrorCategory::kIo, out_dir + ": the output folder is not writable");
  }
  fs::remove(probe, ec);
  return lock;
}

std::string PlanRunFolder(const PipelineConfig& config, const std::string& out_dir, bool overwrite,
                          const Progress& progress, PlanSummary* summary) {
  CheckRunFolder(out_dir, /*resume=*/true, overwrite);  // before the plan's work
  CheckRunSparesInputs(config, out_dir);
  const RunPlan plan = MakePlan(config, progress, summary);
  const RunFolderLock lock = PrepareRunFolder(out_dir, plan, /*resume=*/true, overwrite, "plan");
  WritePlanFile(plan, PlanPath(out_dir));
  return PlanPath(out_dir);
}

namespace {

// The run after its plan, in the folder it holds.
PipelineSummary RunPlanned(const RunPlan& plan, const std::string& out_dir, const PipelineRunOptions& options,
                           const PipelineHooks& hooks, Clock::time_point start) {
  std::map<std::string, double> seconds;
  WritePlanFile(plan, PlanPath(out_dir));
  seconds["plan"] = SecondsSince(start);

  auto t = Clock::now();
  RunJobsOptions jobs;
  jobs.reuse = options.resume;
  jobs.progress = options.progress.Sub(0.05, 0.9);
  jobs.on_job = options.on_job;
  const RunJobsSummary run = RunJobs(plan, out_dir, ParseIdList("", static_cast<int>(plan.jobs.size())), jobs, hooks);
  seconds["tiles"] = SecondsSince(t);
  CheckSomeJobFinished(run.statuses);

  t = Clock::now();
  FuseTilesOptions fuse;
  fuse.allow_missing = true;  // the failed jobs are in the report
  fuse.progress = options.progress.Sub(0.9, 0.97);
  FuseTiles(plan, out_dir, ParseIdList("", static_cast<int>(plan.fusion_tiles.size())), fuse);
  seconds["fusion"] = SecondsSince(t);

  FinishOptions finish;
  finish.job_statuses = run.statuses;
  finish.progress = options.progress.Sub(0.97, 1.0);
  finish.seconds = seconds;
  finish.seconds_before = SecondsSince(start);
  PipelineSummary summary = FinishRun(plan, out_dir, finish);
  summary.seconds = SecondsSince(start);
  return summary;
}

}  // namespace

PipelineSummary RunPipeline(const PipelineConfig& config, const std::string& out_dir, const PipelineRunOptions& options,
                            const PipelineHooks& hooks) {
  const auto start = Clock::now();
  std::string why;
  if (!config.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "configuration: " + why);
  CheckRunFolder(out_dir, options.resume, options.overwrite);  // before the plan's work
  CheckRunSparesInputs(config, out_dir);
  const RunPlan plan = MakePlan(config, options.progress.Sub(0.0, 0.05));
  std::error_code ec;
  const bool fresh = !fs::exists(out_dir, ec) || HoldsNothing(out_dir);
  const RunFolderLock lock = PrepareRunFolder(out_dir, plan, options.resume, options.overwrite, "dsm");
  try {
    return RunPlanned(plan, out_dir, options, hooks, start);
  } catch (const Error& e) {
    // A run that failed in a folder that held nothing leaves nothing, unless it was stopped (its
    // finished jobs are there for --resume).
    if (fresh && e.category() != ErrorCategory::kCancelled) RemoveRunFiles(out_dir);
    throw;
  }
}

}  // namespace satstereo
