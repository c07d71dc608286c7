#pragma once

// The pipeline's configuration as JSON: --config files, config.effective.json, plan.json's copy.

#include <nlohmann/json.hpp>
#include <string>

#include "satstereo/pipeline/pipeline_config.h"

namespace satstereo {

// Throws Error(kInvalidInput) naming `source` and the key for unknown keys and wrong types. Values are
// checked by Check() once the command line has been merged in (RunPipeline checks again).
PipelineConfig PipelineConfigFromJson(const nlohmann::json& json, const std::string& source);
// Every key, defaults filled in.
nlohmann::json PipelineConfigToJson(const PipelineConfig& config);

// The JSON Schema (draft 2020-12) of the configuration files dsm, plan and Python read: every key of
// the field lists with its type, range, default and meaning; no other key (utm_epsg, epsg's old name,
// aside). `satstereo config --schema` prints it.
nlohmann::json PipelineConfigJsonSchema();

}  // namespace satstereo
