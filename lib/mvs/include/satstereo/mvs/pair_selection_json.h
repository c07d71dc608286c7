#pragma once

// The pair table as JSON: one object per pair with every figure, cost term, rank and reason.

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "satstereo/mvs/pair_selection.h"

namespace satstereo {

nlohmann::json PairFiguresToJson(const PairFigures& pair, const std::vector<ViewInfo>& views);
// The same row from the two views' names and ISO 8601 dates ("": unknown, written as null).
nlohmann::json PairFiguresToJson(const PairFigures& pair, const std::array<std::string, 2>& images,
                                 const std::array<std::string, 2>& dates);
// A row read back, its views' names and dates into `images` and `dates`. Throws
// nlohmann::json::exception for a missing or mistyped key.
PairFigures PairFiguresFromJson(const nlohmann::json& row, std::array<std::string, 2>* images,
                                std::array<std::string, 2>* dates);
// The names and dates of a pair's views, as the rows give them.
std::array<std::string, 2> PairImageNames(const PairFigures& pair, const std::vector<ViewInfo>& views);
std::array<std::string, 2> PairImageDates(const PairFigures& pair, const std::vector<ViewInfo>& views);
// {"centre": [lon, lat, h], "pairs": [...], "selected": [[i, j], ...]}
nlohmann::json PairSelectionToJson(const PairSelection& selection, const std::vector<ViewInfo>& views);

}  // namespace satstereo
