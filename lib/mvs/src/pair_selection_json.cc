#include "satstereo/mvs/pair_selection_json.h"

namespace satstereo {

namespace {
// Unknown figures (-1) become null.
nlohmann::json Known(double value) { return value < 0 ? nlohmann::json(nullptr) : nlohmann::json(value); }
}  // namespace

nlohmann::json PairFiguresToJson(const PairFigures& f, const std::vector<ViewInfo>& views) {
  const auto date = [&](int i) {
    const auto& t = views[static_cast<std::size_t>(i)].time_days;
    return t ? nlohmann::json(IsoDateTimeOfDays(*t)) : nlohmann::json(nullptr);
  };
  return {{"images", {views[static_cast<std::size_t>(f.first)].name, views[static_cast<std::size_t>(f.second)].name}},
          {"indices", {f.first, f.second}},
          {"dates", {date(f.first), date(f.second)}},
          {"intersection_deg", f.intersection_deg},
          {"incidence_deg", {f.incidence_first_deg, f.incidence_second_deg}},
          {"baseline_to_along_track_deg", f.baseline_to_along_track_deg},
          {"overlap", f.overlap},
          {"gap_days", Known(f.gap_days)},
          {"month_difference", f.month_difference < 0 ? nlohmann::json(nullptr) : nlohmann::json(f.month_difference)},
          {"sun_angle_deg", Known(f.sun_angle_deg)},
          {"sun_azimuth_difference_deg", Known(f.sun_azimuth_difference_deg)},
          {"sun_elevation_difference_deg", Known(f.sun_elevation_difference_deg)},
          {"cost", f.cost},
          {"cost_terms",
           {{"angle", f.cost_angle},
            {"gap", f.cost_gap},
            {"season", f.cost_season},
            {"sun", f.cost_sun},
            {"incidence", f.cost_incidence}}},
          {"accepted", f.accepted},
          {"selected", f.selected},
          {"rank", f.rank},
          {"reason", f.reason}};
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
