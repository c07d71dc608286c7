// The stages of a run, each a verb with files as its contract (README, "City scale"):
//   satstereo plan IMAGE... --out DIR [the options of dsm] [--overwrite] [--json]
//   satstereo run DIR [--jobs LIST | --index I --count N] [--retries N] [--threads N] [--json]
//   satstereo fuse DIR [--tiles LIST | --index I --count N] [--allow-missing] [--threads N] [--json]
//   satstereo finish DIR [--allow-missing] [--json]

#include <gdal.h>
#include <omp.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "cli_support.h"
#include "command.h"
#include "option_flags.h"
#include "run_options.h"
#include "satstereo/core/error.h"
#include "satstereo/io/options_json.h"
#include "satstereo/pipeline/pipeline.h"
#include "satstereo/pipeline/run_estimate.h"
#include "satstereo/pipeline/schedule.h"
#include "satstereo/pipeline/threads.h"

namespace satstereo::cli {

namespace {

// --jobs / --tiles LIST, or --index I --count N.
struct Selection {
  std::string list;
  int index = -1, count = 0;
  void Register(CLI::App* c, const char* flag, const char* what) {
    auto* l = c->add_option(flag, list, std::string("Ids of the plan's ") + what + ": 0-5,9,12- (default: all)");
    auto* i = c->add_option("--index", index,
                            "This worker's share: ids with id % COUNT == INDEX (e.g. $SLURM_ARRAY_TASK_ID)");
    auto* n = c->add_option("--count", count, "Number of shares (workers)")
                  ->check(CLI::Range(1, std::numeric_limits<int>::max()));
    i->check(CLI::Range(0, std::numeric_limits<int>::max()));
    i->needs(n);
    n->needs(i);
    l->excludes(i);
    c->parse_complete_callback([this] {
      if (count > 0 && index >= count) {
        throw CLI::ValidationError("--index",
                                   std::to_string(index) + " must be below --count " + std::to_string(count));
      }
    });
  }
  std::vector<int> Ids(int total, const char* what) const {
    return count > 0 ? ShareOf(index, count, total) : ParseIdList(list, total, what);
  }
};

class PlanCommand : public LeafCommand {
 public:
  PlanCommand()
      : LeafCommand(
            "plan",
            "Stage 1: decide everything once (AOI, heights, pairs, tiles, jobs, fusion tiles) into DIR/plan.json") {}

  void AddOptions(CLI::App* c) override {
    run_.Register(c);
    c->add_flag("--overwrite", overwrite_, "Start over in an existing --out");
    c->add_flag("--dry-run", dry_run_,
                "Plan, print the counts and the estimates of memory per worker and of time, and write nothing");
    c->footer("Then: satstereo run DIR, satstereo fuse DIR, satstereo finish DIR (any engine, any number of workers).");
  }
  void Execute() override {
    const PipelineConfig config = run_.Config();
    InterruptibleProgress interrupt(common_.quiet);
    if (dry_run_) {
      DryRun(config, interrupt.progress());
      return;
    }
    PlanSummary s;
    PlanRunFolder(config, run_.out(), overwrite_, interrupt.progress(), &s);
    if (common_.json) {
      nlohmann::json j = RecordToJson(s);
      j["plan"] = PlanPath(run_.out());
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::printf("%s\n", PlanPath(run_.out()).c_str());
    std::printf("  jobs         %d (%d tiles x %d pairs), %d fusion tiles\n", s.jobs, s.tiles, s.pairs, s.fusion_tiles);
    std::printf("  cameras      3x4 fits within %.3f px; %d jobs triangulate on the RPCs\n", s.camera_fit_max_px,
                s.jobs_on_rpc);
    std::printf("  time         %.1f s\n", s.seconds);
  }

 private:
  // The plan in memory only: its counts and what it will cost (run_estimate.h).
  void DryRun(const PipelineConfig& config, const Progress& progress) const {
    PlanSummary s;
    const RunPlan plan = MakePlan(config, progress, &s);
    const RunEstimate e = EstimateRun(plan);
    const int cores = std::max(1, omp_get_num_procs());
    if (common_.json) {
      nlohmann::json j = RecordToJson(s);
      j.update(RecordToJson(e));
      j["dry_run"] = true;
      j["wall_seconds_here"] = e.WallSeconds(cores);
      j["cores_here"] = cores;
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::printf("%s: a dry run, nothing written\n", PlanPath(run_.out()).c_str());
    std::printf("  jobs         %d (%d tiles x %d pairs), %d fusion tiles; %d outside their left view\n", s.jobs,
                s.tiles, s.pairs, s.fusion_tiles, e.jobs_outside);
    std::printf("  memory       about %.0f MB per worker with one job in flight\n", e.worker_mb);
    std::printf("  time         about %.0f core-seconds, %.0f s on this machine's %d cores\n", e.core_seconds,
                e.WallSeconds(cores), cores);
  }

  RunConfigOptions run_;
  bool overwrite_ = false, dry_run_ = false;
};

class RunJobsCommand : public LeafCommand {
 public:
  RunJobsCommand() : LeafCommand("run", "Stage 2: run any subset of a plan's jobs (idempotent)") {}

  void AddOptions(CLI::App* c) override {
    c->add_option("dir", dir_, "Run folder (holds plan.json)")->required();
    selection_.Register(c, "--jobs", "jobs");
    AddOptionFlags(c, &options_, "");
    c->footer(
        "Workers given the same jobs share them: each takes the next job nobody holds (its lock file)\n"
        "until none is left, so start any number on one folder. A finished job is skipped; a failed one\n"
        "is run again, unless it failed since this worker started (another worker's failure in this\n"
        "pass). Exit 0 when every selected job ended (failures are in jobs/NAME/status.json); a worker\n"
        "killed at any moment leaves nothing a rerun cannot mend.");
  }
  void Execute() override {
    const RunPlan plan = ReadPlanFile(PlanPath(dir_));
    const std::vector<int> ids = selection_.Ids(static_cast<int>(plan.jobs.size()), "job");
    InterruptibleProgress interrupt(common_.quiet);
    options_.progress = interrupt.progress();
    const RunJobsSummary s = RunJobs(plan, dir_, ids, options_);
    if (common_.json) {
      std::cout << RecordToJson(s).dump(2) << "\n";
      return;
    }
    std::printf(
        "%s: %d jobs: %d done, %d reused, %d failed, %d outside, %d done by other workers, %d running there (%.1f s)\n",
        dir_.c_str(), s.selected, s.done, s.reused, s.failed, s.outside, s.finished_elsewhere, s.busy, s.seconds);
    if (s.retried > 0) std::printf("  %d attempts run again (--retries)\n", s.retried);
    if (s.interrupted > 0)
      std::printf("  %d earlier attempts had died mid-job (their temporaries removed)\n", s.interrupted);
    if (s.failed_elsewhere > 0) {
      std::printf("  %d of the failures by another worker since this one started: not run again here\n",
                  s.failed_elsewhere);
    }
    for (const JobFailure& f : s.failures)
      std::printf("  job %d (%s) failed: %s\n", f.id, f.name.c_str(), f.reason.c_str());
  }

 private:
  std::string dir_;
  Selection selection_;
  RunJobsOptions options_;
};

class FuseCommand : public LeafCommand {
 public:
  FuseCommand() : LeafCommand("fuse", "Stage 3: fuse any subset of a plan's output tiles (idempotent)") {}

  void AddOptions(CLI::App* c) override {
    c->add_option("dir", dir_, "Run folder (holds plan.json)")->required();
    selection_.Register(c, "--tiles", "fusion tiles");
    AddOptionFlags(c, &options_, "");
  }
  void Execute() override {
    const RunPlan plan = ReadPlanFile(PlanPath(dir_));
    const std::vector<int> ids = selection_.Ids(static_cast<int>(plan.fusion_tiles.size()), "fusion tile");
    InterruptibleProgress interrupt(common_.quiet);
    options_.progress = interrupt.progress();
    const FuseTilesSummary s = FuseTiles(plan, dir_, ids, options_);
    if (common_.json) {
      std::cout << RecordToJson(s).dump(2) << "\n";
      return;
    }
    std::printf("%s: %d fusion tiles: %d fused, %d reused, %d fused by another worker (%.1f s)\n", dir_.c_str(),
                s.selected, s.fused, s.reused, s.busy, s.seconds);
    if (!s.missing_jobs.empty()) std::printf("  without %zu unfinished jobs\n", s.missing_jobs.size());
  }

 private:
  std::string dir_;
  Selection selection_;
  FuseTilesOptions options_;
};

class FinishCommand : public LeafCommand {
 public:
  FinishCommand() : LeafCommand("finish", "Stage 4: mosaics (COG), cloud.ply, preview.png and report.json of a run") {}

  void AddOptions(CLI::App* c) override {
    c->add_option("dir", dir_, "Run folder (holds plan.json and fused/)")->required();
    AddOptionFlags(c, &options_, "");
    c->footer(kRunOutputsHelp);
  }
  void Execute() override {
    // finish reads GDAL blocks once each (the mosaics window by window, then their COG copies in
    // order): 4 MB of block cache run as fast as 32 and keep the stage's peak that of its buffers
    // (benchmarks/README.md, "City scale"), unless the user chose (GDAL_CACHEMAX).
    if (std::getenv("GDAL_CACHEMAX") == nullptr) GDALSetCacheMax64(std::int64_t{4} << 20);
    const RunPlan plan = ReadPlanFile(PlanPath(dir_));
    InterruptibleProgress interrupt(common_.quiet);
    options_.progress = interrupt.progress();
    const PipelineSummary s = FinishRun(plan, dir_, options_);
    if (common_.json) {
      std::ifstream in(s.report);
      std::cout << nlohmann::json::parse(in).dump(2) << "\n";
      return;
    }
    std::printf("%s\n", dir_.c_str());
    std::printf("  jobs         %d: %d done, %d failed, %d outside\n", s.jobs, s.done, s.failed, s.outside);
    std::printf("  points       %lld, grid completeness %.1f %%\n", static_cast<long long>(s.points),
                100 * s.completeness);
    std::printf("  time         %.1f s; report %s\n", s.seconds, s.report.c_str());
  }

 private:
  std::string dir_;
  FinishOptions options_;
};

}  // namespace

std::unique_ptr<Command> MakePlanCommand() { return std::make_unique<PlanCommand>(); }
std::unique_ptr<Command> MakeRunJobsCommand() { return std::make_unique<RunJobsCommand>(); }
std::unique_ptr<Command> MakeFuseCommand() { return std::make_unique<FuseCommand>(); }
std::unique_ptr<Command> MakeFinishCommand() { return std::make_unique<FinishCommand>(); }

}  // namespace satstereo::cli
