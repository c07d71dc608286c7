#include "report.h"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "run_inputs.h"
#include "satstereo/core/invocation.h"
#include "satstereo/core/version.h"
#include "satstereo/mvs/vertical_datum.h"
#include "satstereo/pipeline/job_json.h"
#include "satstereo/pipeline/plan_json.h"

namespace satstereo::internal {

namespace {

// fused/shifts.json (FusionOptions::co_register), as the report lists it.
nlohmann::json Shifts(const std::string& run_dir) {
  std::ifstream in(std::filesystem::path(run_dir) / "fused" / "shifts.json");
  nlohmann::json shifts = nlohmann::json::array();
  if (!in) return shifts;
  try {
    for (const auto& s : nlohmann::json::parse(in).at("shifts")) {
      shifts.push_back({{"pair", s.at("pair")},
                        {"dx_m", s.at("dx_m")},
                        {"dy_m", s.at("dy_m")},
                        {"dz_m", s.at("dz_m")},
                        {"applied", s.at("applied")}});
    }
  } catch (const std::exception&) {
  }
  return shifts;
}

// What the failed jobs cost: the tiles (and their share of the AOI) that lost a pair, and those
// that lost every pair that sees them (no points from this run there).
nlohmann::json FailureCost(const RunPlan& plan, const std::vector<JobStatus>& statuses) {
  std::vector<int> failed(plan.tiles.size(), 0), done(plan.tiles.size(), 0);
  for (std::size_t k = 0; k < plan.jobs.size(); ++k) {
    const auto tile = static_cast<std::size_t>(plan.jobs[k].tile);
    failed[tile] += statuses[k].state == JobState::kFailed;
    done[tile] += statuses[k].state == JobState::kDone || statuses[k].state == JobState::kReused;
  }
  double area = 0, area_with_failure = 0, area_lost = 0;
  int tiles_with_failure = 0, tiles_lost = 0;
  for (std::size_t t = 0; t < plan.tiles.size(); ++t) {
    const std::array<double, 4>& b = plan.tiles[t];
    const double a = std::max(0.0, b[2] - b[0]) * std::max(0.0, b[3] - b[1]);
    area += a;
    if (failed[t] == 0) continue;
    ++tiles_with_failure;
    area_with_failure += a;
    if (done[t] == 0) {
      ++tiles_lost;
      area_lost += a;
    }
  }
  return {{"tiles_with_a_failed_job", tiles_with_failure},
          {"tiles_lost", tiles_lost},
          {"aoi_fraction_with_a_failed_job", area > 0 ? area_with_failure / area : 0.0},
          {"aoi_fraction_lost", area > 0 ? area_lost / area : 0.0}};
}

}  // namespace

nlohmann::json ReportToJson(const RunReport& r) {
  const RunPlan& plan = *r.plan;
  nlohmann::json seconds = plan.seconds;
  double rectify = 0, match = 0, triangulate = 0, label_check = 0, jobs_peak = 0;
  std::int64_t labels_checked = 0, labels_dropped = 0, labels_kept_for_change = 0;  // PipelineConfig::label_consistency
  std::int64_t retried = 0;      // attempts run again (run --retries)
  std::int64_t interrupted = 0;  // attempts that died mid-job (their temporaries found)
  nlohmann::json tiles = nlohmann::json::array();
  for (std::size_t k = 0; k < plan.jobs.size(); ++k) {
    const JobStatus& s = (*r.statuses)[k];
    rectify += s.seconds_rectify;
    match += s.seconds_match;
    triangulate += s.seconds_triangulate;
    label_check += s.seconds_label_check;
    jobs_peak = std::max(jobs_peak, s.peak_rss_mb);
    retried += static_cast<std::int64_t>(s.retried.size());
    interrupted += static_cast<std::int64_t>(s.interrupted.size());
    if (s.details) {
      labels_checked += s.details->label_consistency.checked;
      labels_dropped += s.details->label_consistency.dropped;
      labels_kept_for_change += s.details->label_consistency.kept_for_change;
    }
    nlohmann::json j = JobStatusToJson(s);
    j["id"] = plan.jobs[k].id;
    j["name"] = plan.jobs[k].name;
    j["tile"] = plan.jobs[k].tile;
    j["pair"] = plan.jobs[k].pair;
    j["map"] = plan.jobs[k].core_map;
    j["camera_fit_max_px"] = plan.jobs[k].camera_fit_max_px;
    j["triangulate_on_rpc"] = plan.jobs[k].triangulate_on_rpc;
    tiles.push_back(j);
  }
  for (const auto& [key, value] : r.seconds) seconds[key] = value;
  seconds["rectify_job_seconds"] = rectify;
  seconds["match_job_seconds"] = match;
  seconds["triangulate_job_seconds"] = triangulate;
  seconds["label_check_job_seconds"] = label_check;
  if (!seconds.contains("tiles")) seconds["tiles"] = rectify + match + triangulate + label_check;
  const double finish_peak = PeakRssMb();
  const FusionGrid& grid = plan.grid;
  const FlatRegionSummary& flat = *r.flat;
  const VerticalDatum vertical{plan.config.vertical_datum};
  // The trade-off of FusionOptions::max_uncertainty_m: the share of the grid a threshold would keep.
  nlohmann::json by_bound = nlohmann::json::array();
  for (std::size_t b = 0; b < kReportedBoundsM.size(); ++b) {
    by_bound.push_back({{"bound68_below_m", kReportedBoundsM[b]},
                        {"completeness", static_cast<double>(r.cells_below_bound[b]) /
                                             std::max<std::int64_t>(1, std::int64_t{grid.width} * grid.height)}});
  }
  return {{"format_version", kReportFormatVersion},
          {"satstereo_version", LibraryVersion()},
          {"command_line", Invocation()},
          {"started", plan.created.time},
          {"finished", UtcTimeNow()},
          {"plan", RunProvenanceToJson(plan.created)},
          {"seconds", seconds},
          {"peak_rss_mb", std::max({plan.peak_rss_mb, jobs_peak, finish_peak})},
          {"peak_rss_mb_by_stage", {{"plan", plan.peak_rss_mb}, {"jobs", jobs_peak}, {"finish", finish_peak}}},
          {"crs", vertical.Crs(grid.crs)},
          {"vertical_datum", {{"name", vertical.name}, {"heights", vertical.HeightDescription()}}},
          {"resolution_m", grid.resolution_m},
          {"grid", {{"geotransform", grid.Geotransform()}, {"width", grid.width}, {"height", grid.height}}},
          {"aoi_lonlat", plan.aoi_lonlat},
          {"height_range", {plan.min_h, plan.max_h}},
          {"height_range_source", plan.height_source},
          {"aoi_map", plan.aoi_map},
          {"images", plan.config.images},
          {"pairs", PlannedPairsToJson(plan.pairs)},
          {"pairs_considered", PlannedPairsToJson(plan.pairs_considered)},
          {"tile_m", plan.tile_m},
          {"tiles", tiles},
          {"jobs",
           {{"total", plan.jobs.size()},
            {"done", r.summary->done},
            {"reused", r.summary->reused},
            {"failed", r.summary->failed},
            {"outside", r.summary->outside},
            {"retried", retried},
            {"interrupted", interrupted},
            {"missing_from_fusion", r.missing_jobs},
            {"failures", FailureCost(plan, *r.statuses)}}},
          {"fusion_tiles", {{"total", plan.fusion_tiles.size()}, {"missing", r.missing_tiles}}},
          {"label_consistency",
           {{"checked", labels_checked}, {"dropped", labels_dropped}, {"kept_for_change", labels_kept_for_change}}},
          {"fusion",
           {{"cells", std::int64_t{grid.width} * grid.height},
            {"cells_valid", r.counts.cells_valid},
            {"cells_filled", r.counts.cells_filled},
            {"cells_from_neighbours", r.counts.cells_from_neighbours},
            {"ground_points_dropped", r.counts.ground_points_dropped},
            {"cells_changed", r.counts.cells_changed},
            {"cells_over_uncertainty", r.counts.cells_over_uncertainty},
            {"completeness", r.summary->completeness},
            {"completeness_by_bound", by_bound},
            {"points", r.summary->points},
            {"shifts", Shifts(r.run_dir)},
            {"flat_regions", {{"regions", flat.regions}, {"cells", flat.cells}, {"heights", flat.heights}}}}}};
}

}  // namespace satstereo::internal
