#include "satstereo/pipeline/job_json.h"

#include <algorithm>
#include <limits>

namespace satstereo {

namespace {

// NaN is written as null (JSON has no NaN).
double NumberOrNan(const nlohmann::json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

}  // namespace

nlohmann::json JobDetailsToJson(const JobDetails& d) {
  const TriangulationSummary& t = d.triangulation;
  return {{"window", {d.window.x, d.window.y, d.window.width, d.window.height}},
          {"crop", {d.crop_width, d.crop_height}},
          {"disparity_range", {d.min_disparity, d.max_disparity}},
          {"height_range", {d.min_h_m, d.max_h_m}},
          {"height_range_source", d.height_range_source},
          {"residual_max_px", d.residual_max_px},
          {"pointing",
           {{"applied", d.pointing.applied},
            {"shift_px", d.pointing.shift_px},
            {"after_median_abs_px", d.pointing.after_median_abs_px},
            {"matches", d.pointing.matches},
            {"matches_from", d.pointing_matches},
            {"note", d.pointing.note}}},
          {"matching", d.matching},
          {"searched_per_pixel", d.searched_per_pixel},
          {"pyramid_levels", d.pyramid_levels},
          {"p2_gamma", d.p2_gamma},
          {"uniqueness_percent", d.uniqueness_percent},
          {"semantic_prior", d.semantic_prior},
          {"label_consistency", {{"checked", d.label_consistency.checked}, {"dropped", d.label_consistency.dropped}}},
          {"triangulation",
           {{"valid_disparities", t.valid_disparities},
            {"triangulated", t.triangulated},
            {"dropped_residual", t.dropped_residual},
            {"dropped_angle", t.dropped_angle},
            {"median_residual_m", t.median_residual_m},
            {"projection_fit_max_px", std::max(t.left_fit_max_px, t.right_fit_max_px)},
            {"plan_camera_fit_max_px", d.plan_camera_fit_max_px},
            {"on_rpc", t.refined_on_rpc}}}};
}

JobDetails JobDetailsFromJson(const nlohmann::json& j) {
  JobDetails d;
  const nlohmann::json &window = j.at("window"), &pointing = j.at("pointing"), &t = j.at("triangulation");
  d.window = PixelWindow{window.at(0), window.at(1), window.at(2), window.at(3)};
  d.crop_width = j.at("crop").at(0);
  d.crop_height = j.at("crop").at(1);
  d.min_disparity = j.at("disparity_range").at(0);
  d.max_disparity = j.at("disparity_range").at(1);
  d.min_h_m = j.at("height_range").at(0);
  d.max_h_m = j.at("height_range").at(1);
  d.height_range_source = j.at("height_range_source");
  d.residual_max_px = NumberOrNan(j.at("residual_max_px"));
  d.pointing.applied = pointing.at("applied");
  d.pointing.shift_px = NumberOrNan(pointing.at("shift_px"));
  d.pointing.after_median_abs_px = NumberOrNan(pointing.at("after_median_abs_px"));
  d.pointing.matches = pointing.at("matches");
  d.pointing_matches = pointing.at("matches_from");
  d.pointing.note = pointing.at("note");
  d.matching = j.at("matching");
  d.searched_per_pixel = j.value("searched_per_pixel", 0.0);
  d.pyramid_levels = j.value("pyramid_levels", 0);
  d.p2_gamma = j.at("p2_gamma");
  d.uniqueness_percent = j.at("uniqueness_percent");
  d.semantic_prior = j.at("semantic_prior");
  d.label_consistency.checked = j.at("label_consistency").at("checked");
  d.label_consistency.dropped = j.at("label_consistency").at("dropped");
  TriangulationSummary& s = d.triangulation;
  s.valid_disparities = t.at("valid_disparities");
  s.triangulated = t.at("triangulated");
  s.dropped_residual = t.at("dropped_residual");
  s.dropped_angle = t.at("dropped_angle");
  s.median_residual_m = NumberOrNan(t.at("median_residual_m"));
  s.left_fit_max_px = s.right_fit_max_px = NumberOrNan(t.at("projection_fit_max_px"));
  d.plan_camera_fit_max_px = NumberOrNan(t.at("plan_camera_fit_max_px"));
  s.refined_on_rpc = t.at("on_rpc");
  return d;
}

nlohmann::json JobStatusToJson(const JobStatus& s) {
  return {{"status", EnumName(s.state)},
          {"reason", s.reason},
          {"category", s.state == JobState::kFailed ? EnumName(s.category) : ""},
          {"points", s.points},
          {"seconds", s.seconds},
          {"seconds_rectify", s.seconds_rectify},
          {"seconds_match", s.seconds_match},
          {"seconds_triangulate", s.seconds_triangulate},
          {"seconds_label_check", s.seconds_label_check},
          {"peak_rss_mb", s.peak_rss_mb},
          {"ended_unix_s", s.ended_unix_s},
          {"retried", s.retried},
          {"interrupted", s.interrupted},
          {"reused_after_unix_s", s.reused_after_unix_s},
          {"details", s.details ? JobDetailsToJson(*s.details) : nlohmann::json()}};
}

}  // namespace satstereo
