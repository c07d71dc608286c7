// The run's stages as the CLI's verbs have them, with files as their contract: plan (DIR/plan.json),
// run_jobs (any subset of the jobs, idempotent), fuse_tiles (any subset of the fusion tiles),
// finish (the mosaics, clouds and report), and dsm, the four in one process.

#include <pybind11/stl.h>

#include <fstream>
#include <string>
#include <vector>

#include "bindings.h"
#include "satstereo/io/options_json.h"
#include "satstereo/pipeline/finish.h"
#include "satstereo/pipeline/fusion_run.h"
#include "satstereo/pipeline/job.h"
#include "satstereo/pipeline/pipeline.h"
#include "satstereo/pipeline/pipeline_config.h"
#include "satstereo/pipeline/pipeline_config_json.h"
#include "satstereo/pipeline/plan.h"
#include "satstereo/pipeline/plan_json.h"
#include "satstereo/pipeline/threads.h"

namespace satstereo::python {

namespace {

PipelineConfig ConfigOf(const py::dict& values) {
  PipelineConfig c = PipelineConfigFromJson(JsonOf(values, "config"), "config");
  std::string why;
  if (!c.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "config: " + why);
  return c;
}

std::vector<int> IdsOf(const std::optional<std::vector<int>>& ids, int total, const char* what) {
  if (!ids) {
    std::vector<int> all(static_cast<std::size_t>(total));
    for (int i = 0; i < total; ++i) all[static_cast<std::size_t>(i)] = i;
    return all;
  }
  for (const int i : *ids) {
    if (i < 0 || i >= total) {
      throw Error(ErrorCategory::kInvalidInput,
                  std::string(what) + " " + std::to_string(i) + " is not in [0, " + std::to_string(total) + ")");
    }
  }
  return *ids;
}

py::object ReportOf(const PipelineSummary& s) {
  std::ifstream in(s.report);
  if (!in) throw Error(ErrorCategory::kIo, s.report + ": cannot read the report");
  return PyOf(nlohmann::json::parse(in));
}

}  // namespace

void BindPipeline(py::module_& m) {
  m.def(
      "set_threads", [](int threads) { UseThreads(threads); }, py::arg("threads"),
      "The threads of the kernels (OpenMP) and of OpenCV (SIFT, WLS) for the calls that follow, as the CLI's "
      "--threads: 0 is all the machine's cores.");
  m.def(
      "plan",
      [](const py::dict& config, const Path& out_path, bool overwrite, const py::object& progress) {
        const std::string out = out_path.string();
        const PipelineConfig c = ConfigOf(config);
        PyProgress p(progress);
        return WithoutGil(&p, [&] { return PlanRunFolder(c, out, overwrite, p.progress()); });
      },
      py::arg("config"), py::arg("out"), py::kw_only(), py::arg("overwrite") = false, py::arg("progress") = py::none(),
      "Stage 1: decides everything once (AOI, heights, pairs, tiles, jobs, fusion tiles) into out/plan.json and "
      "returns its path. config: a PipelineConfig's dict (satstereo.PipelineConfig(...).to_dict()). An existing "
      "plan of the same configuration is kept (its finished jobs are reused), another one needs overwrite.");
  m.def(
      "read_plan", [](const Path& run_dir) { return PyOf(PlanToJson(ReadPlanFile(PlanPath(run_dir.string())))); },
      py::arg("run_dir"), "A run folder's plan.json as a dict (jobs, fusion_tiles with the jobs each one needs, ...).");
  m.def(
      "run_jobs",
      [](const Path& run_path, const std::optional<std::vector<int>>& ids, std::optional<int> threads, int retries,
         const py::object& progress) {
        const std::string run_dir = run_path.string();
        const RunPlan plan = ReadPlanFile(PlanPath(run_dir));
        const std::vector<int> selected = IdsOf(ids, static_cast<int>(plan.jobs.size()), "job");
        PyProgress p(progress);
        RunJobsOptions o;
        o.progress = p.progress();
        o.retries = retries;
        o.threads = threads;
        const RunJobsSummary s = WithoutGil(&p, [&] { return RunJobs(plan, run_dir, selected, o); });
        return PyOf(RecordToJson(s));
      },
      py::arg("run_dir"), py::arg("ids") = py::none(), py::kw_only(), py::arg("threads") = py::none(),
      py::arg("retries") = 0, py::arg("progress") = py::none(),
      "Stage 2: runs the plan's jobs `ids` (default: all). Idempotent: a finished job is reused, one another "
      "worker runs now left to it (so workers given the same jobs share them), a failed one run again unless it "
      "failed since this call began (failed_elsewhere); a failure is recorded in its status, not raised. threads: "
      "the kernels' threads (None: the plan's; 0: all). retries: a job that fails for the machine (I/O, memory) is run "
      "again up "
      "to this many times (retried counts them). Returns the counts and the failed jobs with their reasons.");
  m.def(
      "fuse_tiles",
      [](const Path& run_path, const std::optional<std::vector<int>>& ids, bool allow_missing,
         std::optional<int> threads, const py::object& progress) {
        const std::string run_dir = run_path.string();
        const RunPlan plan = ReadPlanFile(PlanPath(run_dir));
        const std::vector<int> selected = IdsOf(ids, static_cast<int>(plan.fusion_tiles.size()), "fusion tile");
        PyProgress p(progress);
        FuseTilesOptions o;
        o.allow_missing = allow_missing;
        o.threads = threads;
        o.progress = p.progress();
        const FuseTilesSummary s = WithoutGil(&p, [&] { return FuseTiles(plan, run_dir, selected, o); });
        return PyOf(RecordToJson(s));
      },
      py::arg("run_dir"), py::arg("ids") = py::none(), py::kw_only(), py::arg("allow_missing") = false,
      py::arg("threads") = py::none(), py::arg("progress") = py::none(),
      "Stage 3: fuses the plan's fusion tiles `ids` (default: all), each from the jobs it needs (plan's "
      "fusion_tiles[i]['jobs']); idempotent. Raises InvalidInputError naming the unfinished jobs unless "
      "allow_missing. threads: None: the plan's; 0: all.");
  m.def(
      "finish",
      [](const Path& run_path, bool allow_missing, const py::object& progress) {
        const std::string run_dir = run_path.string();
        const RunPlan plan = ReadPlanFile(PlanPath(run_dir));
        PyProgress p(progress);
        FinishOptions o;
        o.allow_missing = allow_missing;
        o.progress = p.progress();
        return ReportOf(WithoutGil(&p, [&] { return FinishRun(plan, run_dir, o); }));
      },
      py::arg("run_dir"), py::kw_only(), py::arg("allow_missing") = false, py::arg("progress") = py::none(),
      "Stage 4: dsm.tif, labels.tif, count.tif, spread.tif, uncertainty.tif, ortho.tif, change.tif (with a change "
      "policy), filled.tif (with hole filling), cloud.ply, cloud.las, preview.png and "
      "report.json of a run whose tiles are fused; returns report.json as a dict.");
  m.def(
      "dsm",
      [](const py::dict& config, const Path& out_path, bool resume, bool overwrite, const py::object& progress) {
        const std::string out = out_path.string();
        const PipelineConfig c = ConfigOf(config);
        PyProgress p(progress);
        PipelineRunOptions o;
        o.resume = resume;
        o.overwrite = overwrite;
        o.progress = p.progress();
        return ReportOf(WithoutGil(&p, [&] { return RunPipeline(c, out, o); }));
      },
      py::arg("config"), py::arg("out"), py::kw_only(), py::arg("resume") = false, py::arg("overwrite") = false,
      py::arg("progress") = py::none(),
      "The four stages in one process, as `satstereo dsm` (the same bytes): returns report.json as a dict.");
}

}  // namespace satstereo::python
