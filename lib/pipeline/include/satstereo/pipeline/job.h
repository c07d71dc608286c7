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
#include "satstereo/pipeline/plan.h"
#include "satstereo/rectify/rectify_tile.h"
#include "satstereo/sgm/sgm.h"

namespace satstereo {

enum class JobState {
  kDone,     // points written
  kFailed,   // see reason and category
  kOutside,  // the pair does not see the tile
  kReused,   // finished by an earlier run (its result is reused)
  kBusy,     // another process holds the job's lock: it runs it now
};
// The names of status.json and report.json.
template <>
struct EnumNames<JobState> {
  static constexpr EnumEntry<JobState> kValues[] = {{JobState::kDone, "done"},
                                                    {JobState::kFailed, "failed"},
                                                    {JobState::kOutside, "outside"},
                                                    {JobState::kReused, "skipped"},
                                                    {JobState::kBusy, "busy"}};
};

// What a finished job measured (status.json's and report.json's "details").
struct JobDetails {
  PixelWindow window;                   // the left image's tile, full-image pixels
  int crop_width = 0, crop_height = 0;  // the rectified tile
  int min_disparity = 0, max_disparity = 0;
  double min_h_m = 0, max_h_m = 0;  // the heights the rectification covers
  std::string height_range_source;
  double residual_max_px = 0;   // the rectification's vertical parallax
  PointingCorrection pointing;  // with where its matches came from
  std::string matching;         // MatchSummary::BriefReport()
  // Disparities the matcher evaluated (at every level of coarse to fine) per pixel it matched, and its
  // coarser levels: the job's matching work, which its disparity range no longer decides alone.
  double searched_per_pixel = 0;
  int pyramid_levels = 0;
  double p2_gamma = 0;          // the matcher's, after the pipeline's choice
  int uniqueness_percent = 0;   // likewise
  bool semantic_prior = false;  // the labels steered matching
  LabelConsistencySummary label_consistency;
  TriangulationSummary triangulation;
  double plan_camera_fit_max_px = 0;  // PlannedJob::camera_fit_max_px

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    auto window = std::tie(o.window.x, o.window.y, o.window.width, o.window.height);
    visit(Field{"window", "px", 0, 0, "the left image's tile [x, y, w, h], full-image pixels"}, window);
    auto crop = std::tie(o.crop_width, o.crop_height);
    visit(Field{"crop", "px", 0, 0, "the rectified tile [w, h]"}, crop);
    auto disparities = std::tie(o.min_disparity, o.max_disparity);
    visit(Field{"disparity_range", "px", 0, 0, "[min, max] searched"}, disparities);
    auto heights = std::tie(o.min_h_m, o.max_h_m);
    visit(Field{"height_range", "m", 0, 0, "the heights the rectification covers"}, heights);
    visit(Field{"height_range_source", "", 0, 0, "given, the DEM's or SIFT's"}, o.height_range_source);
    visit(Field{"residual_max_px", "px", 0, 0, "the rectification's vertical parallax"}, o.residual_max_px);
    visit(Field{"pointing", "", 0, 0, "the relative pointing correction"}, o.pointing);
    visit(Field{"matching", "", 0, 0, "the matcher's report"}, o.matching);
    visit(Field{"searched_per_pixel", "", 0, 0, "disparities evaluated per pixel matched, every level"},
          o.searched_per_pixel);
    visit(Field{"pyramid_levels", "", 0, 0, "coarser levels of coarse to fine"}, o.pyramid_levels);
    visit(Field{"p2_gamma", "grey levels", 0, 0, "P2's intensity adaptation, as the job ran it"}, o.p2_gamma);
    visit(Field{"uniqueness_percent", "%", 0, 0, "the uniqueness test, as the job ran it"}, o.uniqueness_percent);
    visit(Field{"semantic_prior", "", 0, 0, "the labels steered matching"}, o.semantic_prior);
    visit(Field{"label_consistency", "", 0, 0, "the labels' check against the other views"}, o.label_consistency);
    visit(Field{"triangulation", "", 0, 0, "what triangulation kept and dropped"}, o.triangulation);
    visit(Field{"plan_camera_fit_max_px", "px", 0, 0, "the plan's certification of the job's fit"},
          o.plan_camera_fit_max_px);
  }
};

struct JobStatus {
  JobState state = JobState::kFailed;
  std::string reason;                     // for failed, outside and busy
  std::optional<ErrorCategory> category;  // of a failure that raised an error
  std::int64_t points = 0;
  double seconds = 0, seconds_rectify = 0, seconds_match = 0, seconds_triangulate = 0, seconds_label_check = 0;
  double peak_rss_mb = 0;                // of the process that ran it, when it finished
  double ended_unix_s = 0;               // when it ended (system clock, seconds since 1970); 0: unknown
  std::vector<std::string> retried;      // the machine's failures of the attempts run again, oldest first
  std::vector<std::string> interrupted;  // earlier attempts that died mid-job: their holders, "HOST-PID"
  double reused_after_unix_s = 0;        // when a later run first kept it instead of running it again; 0: never
  std::optional<JobDetails> details;     // of a finished job
  bool finished() const { return state == JobState::kDone || state == JobState::kReused; }

  // status.json's keys (job_json.h), and report.json's per tile.
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"status", "", 0, 0, "done, failed, outside, skipped (reused) or busy"}, o.state);
    visit(Field{"reason", "", 0, 0, "why it failed, is outside or busy"}, o.reason);
    visit(Field{"category", "", 0, 0, "the error's category of a failure; null otherwise"}, o.category);
    visit(Field{"points", "", 0, 0, "points written"}, o.points);
    visit(Field{"seconds", "s", 0, 0, "the job's time"}, o.seconds);
    visit(Field{"seconds_rectify", "s", 0, 0, "rectification's"}, o.seconds_rectify);
    visit(Field{"seconds_match", "s", 0, 0, "matching's"}, o.seconds_match);
    visit(Field{"seconds_triangulate", "s", 0, 0, "triangulation's"}, o.seconds_triangulate);
    visit(Field{"seconds_label_check", "s", 0, 0, "the label check's"}, o.seconds_label_check);
    visit(Field{"peak_rss_mb", "MiB", 0, 0, "of the process that ran it, when it finished"}, o.peak_rss_mb);
    visit(Field{"ended_unix_s", "s", 0, 0, "when it ended (seconds since 1970); 0: unknown"}, o.ended_unix_s);
    visit(Field{"retried", "", 0, 0, "the machine's failures of the attempts run again, oldest first"}, o.retried);
    visit(Field{"interrupted", "", 0, 0, "earlier attempts that died mid-job: their holders, HOST-PID"}, o.interrupted);
    visit(Field{"reused_after_unix_s", "s", 0, 0, "when a later run first kept it; 0: never"}, o.reused_after_unix_s);
    visit(Field{"details", "", 0, 0, "what a finished job measured; null otherwise"}, o.details);
  }
};

// The reason of a job that has no status in its folder yet (FinishRun's, CheckSomeJobFinished's).
inline constexpr const char* kJobNotRun = "not run";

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
