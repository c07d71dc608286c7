#pragma once

// plan.json: the plan as the later stages read it.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "satstereo/pipeline/plan.h"

namespace satstereo {

nlohmann::json PlanToJson(const RunPlan& plan);
// Throws Error(kInvalidInput) naming `source` for another format version or a malformed plan.
RunPlan PlanFromJson(const nlohmann::json& json, const std::string& source);
// plan.json's "created" and report.json's "plan" ({satstereo_version, command_line, time}).
nlohmann::json RunProvenanceToJson(const RunProvenance& provenance);
RunProvenance RunProvenanceFromJson(const nlohmann::json& json);
// The pair table (pair_selection_json.h's rows), as plan.json and report.json hold it.
nlohmann::json PlannedPairsToJson(const std::vector<PlannedPair>& pairs);

}  // namespace satstereo
