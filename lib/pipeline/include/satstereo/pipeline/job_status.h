#pragma once

// What a job of a run ended with (status.json, report.json's tiles): its state, times and, once
// finished, what it measured. The jobs themselves are job.h's; status.json's file is job_json.h's.

#include <cstdint>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "satstereo/core/error.h"
#include "satstereo/core/pixel_window.h"
#include "satstereo/core/schema.h"
#include "satstereo/mvs/label_consistency.h"
#include "satstereo/mvs/triangulation.h"
#include "satstereo/rectify/pointing_correction.h"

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

}  // namespace satstereo
