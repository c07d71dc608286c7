#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "satstereo/rectify/rectification.h"

namespace satstereo {

// rectification.json (README, Rectification): left_map, right_map (3 x 3 rows, full-image pixel -> rectified
// pixel), disparity_range [dmin, dmax], residual_px {rms, max}, pixel_convention, plus the crop
// sizes, the tile, the height range and whatever `extra` holds (files, dates, RPC sources).
nlohmann::json RectificationToJson(const Rectification& rect);
// Throws Error(kInvalidInput) naming `source` and the key when a key is missing or malformed.
Rectification RectificationFromJson(const nlohmann::json& j, const std::string& source);

// Written atomically; Error(kIo) names the file.
void WriteRectificationJson(const std::string& path, const Rectification& rect, const nlohmann::json& extra = {});
Rectification ReadRectificationJson(const std::string& path);

}  // namespace satstereo
