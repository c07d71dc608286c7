#include "satstereo/pipeline/pipeline_config_json.h"

#include <array>
#include <string>

#include "satstereo/core/error.h"
#include "satstereo/core/log.h"
#include "satstereo/io/options_json.h"
#include "satstereo/io/options_json_schema.h"

namespace satstereo {

namespace {

// Keys renamed since they were first read, old name first: still read, with a warning, never beside
// the new name. "utm_epsg" and "aoi_utm" date from when the grid could only be UTM.
constexpr std::array<std::array<const char*, 2>, 2> kOldKeys = {{{"utm_epsg", "epsg"}, {"aoi_utm", "aoi_map"}}};

}  // namespace

PipelineConfig PipelineConfigFromJson(const nlohmann::json& json, const std::string& source) {
  PipelineConfig c;
  nlohmann::json renamed = json;
  for (const auto& [old_key, key] : kOldKeys) {
    if (!json.is_object() || !json.contains(old_key)) continue;
    if (json.contains(key)) {
      throw Error(ErrorCategory::kInvalidInput,
                  source + ": give " + key + " or its old name " + old_key + ", not both");
    }
    LogWarning(source + ": " + old_key + " is now called " + key);
    renamed[key] = renamed[old_key];
    renamed.erase(old_key);
  }
  ReadOptionsJson(renamed, &c, "", source);
  return c;
}

nlohmann::json PipelineConfigToJson(const PipelineConfig& config) { return OptionsToJson(config); }

nlohmann::json PipelineConfigJsonSchema() {
  nlohmann::json schema =
      OptionsJsonSchema<PipelineConfig>("satstereo run configuration", PipelineConfigToJson(PipelineConfig{}));
  // The old names, still read (never with the new).
  for (const auto& [old_key, key] : kOldKeys) {
    nlohmann::json old = schema["properties"][key];
    old["description"] = std::string("the old name of ") + key + " (read, never with " + key + ")";
    old["deprecated"] = true;
    schema["properties"][old_key] = old;
    schema["allOf"].push_back({{"not", {{"required", {key, old_key}}}}});
  }
  return schema;
}

}  // namespace satstereo
