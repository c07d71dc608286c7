#pragma once

// `satstereo dsm` as a library call: the one-process composition of the four stages of a run
// (docs/architecture.md, "A run"), with the same files as running them one by one:
//   plan.h        plan.json: views, AOI, grid, heights, pairs, tiles, jobs, fusion tiles
//   job.h         jobs/NAME/: each job's points and status
//   fusion_run.h  fused/NAME.tile: each output tile of fusion
//   finish.h      dsm.tif, labels.tif, count.tif, spread.tif, filled.tif, cloud.ply, preview.png,
//                 report.json, config.effective.json, staged and moved into place together.

#include <functional>
#include <string>

#include "satstereo/core/progress.h"
#include "satstereo/pipeline/finish.h"
#include "satstereo/pipeline/fusion_run.h"
#include "satstereo/pipeline/job.h"
#include "satstereo/pipeline/plan.h"
#include "satstereo/pipeline/run_lock.h"

namespace satstereo {

using PipelineJob = PlannedJob;

struct PipelineRunOptions {
  bool resume = false;     // reuse the jobs finished by an earlier run of the same plan
  bool overwrite = false;  // start over in an existing output folder
  Progress progress;       // stage, job i/n, elapsed and remaining time in the message
  std::function<void(const PlannedJob&, const JobStatus&)> on_job;  // each finished job (failures included)
};

// Runs the configuration into out_dir. Errors: kInvalidInput (configuration, an existing output
// folder without resume or overwrite, a resumed folder of another plan), kIo (files), kMissingRpc,
// kNoOverlap (no AOI or no pair sees it), kDegenerateGeometry (no usable pair: e.g. the same image
// twice), kCancelled (progress). A job that fails is reported with its reason in report.json and the
// run goes on; when every job fails, the run fails with the first reason.
PipelineSummary RunPipeline(const PipelineConfig& config, const std::string& out_dir,
                            const PipelineRunOptions& options = {}, const PipelineHooks& hooks = {});

// Whether out_dir may hold a run: a new or empty folder (its lock file alone counts as empty); with
// resume, a run folder (it holds a plan.json); anything with overwrite. Errors: kInvalidInput, kIo
// (not a folder).
void CheckRunFolder(const std::string& out_dir, bool resume, bool overwrite);

// The files a run reads: images, RPC files, labels, DEM, geoid, vertical datum grid.
std::vector<std::string> RunInputFiles(const PipelineConfig& config);

// Throws Error(kInvalidInput) when a file the run would write (plan.json, its outputs) is one of its
// inputs, or an input lies in a folder the run removes (jobs/, fused/): `--overwrite` never removes
// what the run reads (dsm --out D --dem D/dsm.tif).
void CheckRunSparesInputs(const PipelineConfig& config, const std::string& out_dir);

// The output folder for a run, held exclusively (RunFolderLock, as `what`: "dsm", "plan") until the
// returned lock ends: CheckRunFolder, then (resume) refuses a folder whose plan.json is of another
// plan, empties it with overwrite, and checks that it is writable. Errors: kInvalidInput (also: the
// folder is in use), kIo.
RunFolderLock PrepareRunFolder(const std::string& out_dir, const RunPlan& plan, bool resume, bool overwrite,
                               const std::string& what);

// Stage 1 into a run folder (`satstereo plan`): CheckRunFolder before the plan's work, MakePlan, then
// plan.json written while PrepareRunFolder holds the folder as "plan". A folder holding the same plan
// keeps it (its finished jobs are reused); another needs overwrite. Returns plan.json's path.
std::string PlanRunFolder(const PipelineConfig& config, const std::string& out_dir, bool overwrite,
                          const Progress& progress = {}, PlanSummary* summary = nullptr);

}  // namespace satstereo
