#pragma once

// plan.json: the plan as the later stages read it, its keys from the field lists of plan.h.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "satstereo/pipeline/plan.h"

namespace satstereo {

nlohmann::json PlanToJson(const RunPlan& plan);
// Throws Error(kInvalidInput) naming `source` for another format version or a malformed plan: a key
// missing or unknown, a value of the wrong type, jobs or fusion tiles that do not fit the plan.
RunPlan PlanFromJson(const nlohmann::json& json, const std::string& source);
// plan.json's "created" and report.json's "plan" ({satstereo_version, command_line, time}).
nlohmann::json RunProvenanceToJson(const RunProvenance& provenance);
// The pair table (pair_selection_json.h's rows), as plan.json and report.json hold it.
nlohmann::json PlannedPairsToJson(const std::vector<PlannedPair>& pairs);

// How the members without a field list of their own are written in plan.json: a match as
// [x1, y1, x2, y2, h], a CRS as its EPSG code.
void to_json(nlohmann::json& j, const PointMatch& match);
void from_json(const nlohmann::json& j, PointMatch& match);
void to_json(nlohmann::json& j, const ProjectedCrs& crs);
void from_json(const nlohmann::json& j, ProjectedCrs& crs);

}  // namespace satstereo
