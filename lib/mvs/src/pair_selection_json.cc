#include "satstereo/mvs/pair_selection_json.h"

#include "satstereo/io/options_json.h"

namespace satstereo {

std::array<std::string, 2> PairImageNames(const PairFigures& f, const std::vector<ViewInfo>& views) {
  return {views[static_cast<std::size_t>(f.first)].name, views[static_cast<std::size_t>(f.second)].name};
}

std::array<std::optional<std::string>, 2> PairImageDates(const PairFigures& f, const std::vector<ViewInfo>& views) {
  const auto date = [&](int i) -> std::optional<std::string> {
    const auto& t = views[static_cast<std::size_t>(i)].time_days;
    if (!t) return std::nullopt;
    return IsoDateTimeOfDays(*t);
  };
  return {date(f.first), date(f.second)};
}

nlohmann::json PairFiguresToJson(const PairFigures& f, const std::vector<ViewInfo>& views) {
  return RecordToJson(PairTableRow{f, PairImageNames(f, views), PairImageDates(f, views)});
}

nlohmann::json PairSelectionToJson(const PairSelection& selection, const std::vector<ViewInfo>& views) {
  nlohmann::json pairs = nlohmann::json::array(), selected = nlohmann::json::array();
  for (const PairFigures& f : selection.pairs) pairs.push_back(PairFiguresToJson(f, views));
  for (const int k : selection.selected) {
    const PairFigures& f = selection.pairs[static_cast<std::size_t>(k)];
    selected.push_back({f.first, f.second});
  }
  return {{"centre", {selection.centre.lon_deg, selection.centre.lat_deg, selection.centre.h_m}},
          {"pairs", pairs},
          {"selected", selected}};
}

}  // namespace satstereo
