#pragma once

// s2p's configuration file (its config.json) as a satstereo run, so that an s2p user's configs run as
// they are: `satstereo dsm --s2p-config config.json`. Read: "images" (each {"img": PATH} with an
// optional "rpc": RPCFILE), "roi" ({"x", "y", "w", "h"} in pixels of the first image) or
// "full_img": true, "dsm_resolution", "out_dir", "tile_size" (as a hint for the tiles' side),
// "out_crs" ("epsg:CODE", any projected CRS PipelineConfig::epsg takes) or "utm_zone" ("31N"). Paths are relative to
// the configuration file's folder, as s2p takes them. s2p's other keys tune s2p's own steps (its matcher, its margins,
// its filtering): they are listed in `ignored`, not refused.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "satstereo/pipeline/pipeline_config.h"

namespace satstereo {

struct S2pConfig {
  PipelineConfig config;             // satstereo's defaults with what the s2p file sets
  std::string out_dir;               // absolute; "" when the file has none
  std::vector<std::string> ignored;  // the s2p keys without a satstereo meaning, sorted
};

// Throws Error(kInvalidInput) naming `path` and the key for a wrong type, a missing "images", a
// region given only as "roi_geojson" / "roi_kml" (not read) or an output CRS that is not an EPSG
// code of a projected CRS in metres (s2p also takes PROJ strings).
S2pConfig S2pConfigFromJson(const nlohmann::json& json, const std::string& path);
// Whether a JSON document is in s2p's format rather than satstereo's: its images are {"img": ...}
// objects (satstereo's are strings).
bool LooksLikeS2pConfig(const nlohmann::json& json);
// ReadJsonFile, then S2pConfigFromJson. Errors: kIo (unreadable), kInvalidInput.
S2pConfig ReadS2pConfigFile(const std::string& path);

}  // namespace satstereo
