#include "satstereo/pipeline/pipeline.h"

#include <chrono>
#include <filesystem>
#include <fstream>

#include "satstereo/core/error.h"
#include "satstereo/pipeline/schedule.h"
#include "stage_clock.h"

namespace satstereo {

namespace {

namespace fs = std::filesystem;
using Clock = internal::StageClock;
using internal::SecondsSince;

}  // namespace

void CheckRunFolder(const std::string& out_dir, bool resume, bool overwrite) {
  if (out_dir.empty()) throw Error(ErrorCategory::kInvalidInput, "the output folder is empty (\"\")");
  std::error_code ec;
  const bool exists = fs::exists(out_dir, ec);
  if (exists && !fs::is_directory(out_dir, ec)) {
    throw Error(ErrorCategory::kIo, out_dir + ": exists and is not a folder");
  }
  if (!exists || fs::is_empty(out_dir, ec) || overwrite) return;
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

void PrepareRunFolder(const std::string& out_dir, const RunPlan& plan, bool resume, bool overwrite) {
  CheckRunFolder(out_dir, resume, overwrite);
  std::error_code ec;
  const bool empty = !fs::exists(out_dir, ec) || fs::is_empty(out_dir, ec);
  if (!empty && overwrite) {
    for (const std::string& name : RunOutputNames()) fs::remove(fs::path(out_dir) / name, ec);
    for (const char* name : {"jobs", "fused", ".staging"}) fs::remove_all(fs::path(out_dir) / name, ec);
    fs::remove(PlanPath(out_dir), ec);
  }
  if (!empty && resume && !overwrite && fs::exists(PlanPath(out_dir), ec)) {
    RunPlan old;
    try {
      old = ReadPlanFile(PlanPath(out_dir));
    } catch (const Error& e) {
      throw Error(ErrorCategory::kIo, std::string(e.what()) + ": use --overwrite");
    }
    if (old.JobsKey() != plan.JobsKey()) {
      throw Error(ErrorCategory::kInvalidInput,
                  out_dir + ": the folder holds a run of another plan: use --overwrite, or another folder");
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
}

PipelineSummary RunPipeline(const PipelineConfig& config, const std::string& out_dir, const PipelineRunOptions& options,
                            const PipelineHooks& hooks) {
  const auto start = Clock::now();
  std::string why;
  if (!config.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "configuration: " + why);
  CheckRunFolder(out_dir, options.resume, options.overwrite);  // before the plan's work
  nlohmann::json seconds;
  const RunPlan plan = MakePlan(config, options.progress.Sub(0.0, 0.05));
  PrepareRunFolder(out_dir, plan, options.resume, options.overwrite);
  WritePlanFile(plan, PlanPath(out_dir));
  seconds["plan"] = SecondsSince(start);

  auto t = Clock::now();
  RunJobsOptions jobs;
  jobs.reuse = options.resume;
  jobs.progress = options.progress.Sub(0.05, 0.9);
  jobs.on_job = options.on_job;
  const RunJobsSummary run = RunJobs(plan, out_dir, ParseIdList("", static_cast<int>(plan.jobs.size())), jobs, hooks);
  seconds["tiles"] = SecondsSince(t);
  if (run.done + run.reused == 0) {
    const JobStatus* first = nullptr;
    for (const JobStatus& s : run.statuses) {
      if (s.state == JobState::kFailed && !first) first = &s;
    }
    throw Error(first ? first->category : ErrorCategory::kNoOverlap,
                first ? "every tile failed; the first: " + first->reason : "no pair sees any tile of the AOI");
  }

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

}  // namespace satstereo
