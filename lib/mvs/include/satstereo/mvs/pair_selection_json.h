#pragma once

// The pair table as JSON: one object per pair with every figure, cost term, rank and reason.

#include <nlohmann/json.hpp>
#include <vector>

#include "satstereo/mvs/pair_selection.h"

namespace satstereo {

nlohmann::json PairFiguresToJson(const PairFigures& pair, const std::vector<ViewInfo>& views);
// {"centre": [lon, lat, h], "pairs": [...], "selected": [[i, j], ...]}
nlohmann::json PairSelectionToJson(const PairSelection& selection, const std::vector<ViewInfo>& views);

}  // namespace satstereo
