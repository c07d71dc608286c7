#pragma once

// The second stage of a run: the plan's jobs (a pair over a processing tile: rectify, match,
// triangulate), any subset of them, in any number of processes at once. Each job is idempotent: it
// runs under a lock (jobs/.locks/NAME.lock, released by the kernel when its process dies), writes
// into a temporary folder, and renames it to jobs/NAME when complete; a job whose folder holds a
// result of the same plan is not run again, so an engine may retry a job, run it twice, or kill it
// at any moment.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "satstereo/core/error.h"
#include "satstereo/core/progress.h"
#include "satstereo/mvs/label_consistency.h"
#include "satstereo/mvs/triangulation.h"
#include "satstereo/pipeline/job_status.h"
#include "satstereo/pipeline/plan.h"
#include "satstereo/rectify/rectify_tile.h"
#include "satstereo/sgm/sgm.h"

namespace satstereo {

// Throws when no job of `statuses` finished: a run with no point can only make an empty DSM. The
// error is the first failed job's (its category and reason), kNoOverlap when every job is outside
// its images, kInvalidInput when none has run.
void CheckSomeJobFinished(const std::vector<JobStatus>& statuses);

// Replaceable stages. An empty function uses satstereo's own.
struct PipelineHooks {
  // The disparity of a rectified tile (x_right = x_left - d, NaN invalid) and a confidence in [0, 1].
  std::function<DisparityMaps(const RectifiedTile& tile, const SgmOptions& options, const SemanticPrior* prior)> match;
  // The rectified tile of a job (e.g. precomputed); `request` is what satstereo would do.
  std::function<RectifiedTile(const PlannedJob& job, const TileRectifyRequest& request)> rectify;
};

// Workers given the same jobs share them: each takes the next one nobody holds (its lock file) and
// leaves those finished, so that a fast worker does more of them. A job that failed before the
// worker started is run again; one that failed since is another worker's failure in this pass and
// stays failed, or every worker would retry it in turn.
struct RunJobsOptions {
  bool reuse = true;  // false: run every selected job again (dsm --overwrite starts from an empty folder anyway)
  Progress progress;  // jobs i/n, elapsed and remaining time in the message
  std::function<void(const PlannedJob&, const JobStatus&)> on_job;  // each job as it ends (failures included)
  double started_unix_s = 0;  // when this worker started (system clock); 0: when RunJobs is called
  // A job that fails for the machine (I/O, memory) is run again up to this many times, 1, 2, ... 5 s
  // later; the data's failures are not (they would fail again). An I/O error of a corrupt input file
  // counts as the machine's: it costs the retries, then fails as before.
  int retries = 0;
  std::optional<int> threads;  // the kernels' threads; unset: the plan's (config.threads); 0: all

  bool Check(std::string* why) const;

  // The keys a user sets (`satstereo run`'s flags); the callbacks and the worker's clock are not keys.
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"retries", "", 0, 100,
                "run a job that fails for the machine (I/O, memory) again up to N times, 1, 2, ... 5 s later; the "
                "data's failures are not retried"},
          o.retries);
    visit(
        Field{"threads", "", 0, kUnbounded, "threads of the kernels (OpenMP and OpenCV); default: the plan's; 0: all"},
        o.threads);
  }
};

// A job that failed, as RunJobs' summary names it.
struct JobFailure {
  int id = 0;
  std::string name, reason;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"id", "", 0, 0, "the job's"}, o.id);
    visit(Field{"name", "", 0, 0, "its folder under jobs/"}, o.name);
    visit(Field{"reason", "", 0, 0, "why it failed"}, o.reason);
  }
};

struct RunJobsSummary {
  int selected = 0, done = 0, failed = 0, outside = 0, busy = 0;
  int reused = 0;              // finished by an earlier run (before this worker started), kept
  int failed_elsewhere = 0;    // of `failed`, failed by another worker since this one started (not run here)
  int retried = 0;             // attempts run again (RunJobsOptions::retries)
  int interrupted = 0;         // earlier attempts found dead (their temporaries), of the jobs run here
  int finished_elsewhere = 0;  // finished by another worker since this one started (of neither done nor reused)
  std::int64_t points = 0;
  std::vector<JobStatus> statuses;   // one per selected job, in the order given (not in the record)
  std::vector<JobFailure> failures;  // the failed ones, in that order
  double seconds = 0;

  // The record (--json, Python): the counts, "failed" listing the failures.
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"selected", "", 0, 0, "jobs asked for"}, o.selected);
    visit(Field{"done", "", 0, 0, "run here, with points"}, o.done);
    visit(Field{"reused", "", 0, 0, "finished by an earlier run, kept"}, o.reused);
    visit(Field{"failed", "", 0, 0, "the jobs that failed, with their reasons"}, o.failures);
    visit(Field{"failed_elsewhere", "", 0, 0, "of those, failed by another worker since this one started"},
          o.failed_elsewhere);
    visit(Field{"retried", "", 0, 0, "attempts run again (retries)"}, o.retried);
    visit(Field{"interrupted", "", 0, 0, "earlier attempts found dead"}, o.interrupted);
    visit(Field{"finished_elsewhere", "", 0, 0, "finished by another worker since this one started"},
          o.finished_elsewhere);
    visit(Field{"outside", "", 0, 0, "the pair does not see the tile"}, o.outside);
    visit(Field{"busy", "", 0, 0, "another worker runs it now"}, o.busy);
    visit(Field{"points", "", 0, 0, "points written"}, o.points);
    visit(Field{"seconds", "s", 0, 0, "the stage's time"}, o.seconds);
  }
};

// Runs the jobs `ids` of the plan in `run_dir` (which holds the plan). A job that fails is recorded
// with its reason and the others go on; a failed job is run again by the next call that selects it.
// Errors: kInvalidInput (an id not in the plan), kIo (the run folder), kCancelled (progress).
RunJobsSummary RunJobs(const RunPlan& plan, const std::string& run_dir, const std::vector<int>& ids,
                       const RunJobsOptions& options = {}, const PipelineHooks& hooks = {});

// A job's folder, and what it holds: nullopt when it holds no result of this plan.
std::string JobFolder(const std::string& run_dir, const PlannedJob& job);
std::optional<JobStatus> ReadJobStatus(const RunPlan& plan, const std::string& run_dir, const PlannedJob& job);

}  // namespace satstereo
