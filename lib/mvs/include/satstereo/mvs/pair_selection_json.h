#pragma once

// The pair table as JSON: one object per pair with every figure, cost term, rank and reason.

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "satstereo/mvs/pair_selection.h"

namespace satstereo {

// A row of the pair table (PairTableRow's record): the pair's figures, its views' names and dates.
nlohmann::json PairFiguresToJson(const PairFigures& pair, const std::vector<ViewInfo>& views);
// The names and ISO 8601 dates (unset: unknown) of a pair's views, as the rows give them.
std::array<std::string, 2> PairImageNames(const PairFigures& pair, const std::vector<ViewInfo>& views);
std::array<std::optional<std::string>, 2> PairImageDates(const PairFigures& pair, const std::vector<ViewInfo>& views);
// {"centre": [lon, lat, h], "pairs": [...], "selected": [[i, j], ...]}
nlohmann::json PairSelectionToJson(const PairSelection& selection, const std::vector<ViewInfo>& views);

}  // namespace satstereo
