#pragma once

// report.json of a finished run: every stage's figures, the pairs and why, each job's status.

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "satstereo/mvs/flat_regions.h"
#include "satstereo/mvs/fusion.h"
#include "satstereo/pipeline/job_status.h"
#include "satstereo/pipeline/pipeline_summary.h"
#include "satstereo/pipeline/plan.h"

namespace satstereo::internal {

// report.json's format. Version 2: "aoi_map" (was "aoi_utm"), each tile's status whole (its
// pointing correction and triangulation as their field lists give them, a category of null unless
// it failed). Version 1 had no "format_version".
inline constexpr int kReportFormatVersion = 2;

// The 68 % bounds report.json's fusion gives the completeness below (fusion.completeness_by_bound).
inline constexpr std::array<double, 6> kReportedBoundsM = {0.1, 0.25, 0.5, 1.0, 2.0, 4.0};

struct RunReport {
  const RunPlan* plan = nullptr;
  std::string run_dir;
  const std::vector<JobStatus>* statuses = nullptr;  // by job id
  FusedTileCounts counts;
  std::array<std::int64_t, kReportedBoundsM.size()> cells_below_bound{};  // cells with a height and a 68 % bound below
  const FlatRegionSummary* flat = nullptr;
  std::vector<std::string> missing_tiles;
  std::vector<int> missing_jobs;
  std::map<std::string, double> seconds;
  const PipelineSummary* summary = nullptr;  // the jobs' counts, points, completeness
};

nlohmann::json ReportToJson(const RunReport& report);

}  // namespace satstereo::internal
