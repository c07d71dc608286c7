#include "satstereo/mvs/pair_selection_json.h"

namespace satstereo {

namespace {

// Unknown figures (-1) become null, and null -1 again.
nlohmann::json Known(double value) { return value < 0 ? nlohmann::json(nullptr) : nlohmann::json(value); }
double KnownOrMinusOne(const nlohmann::json& j) { return j.is_null() ? -1.0 : j.get<double>(); }
nlohmann::json DateOrNull(const std::string& date) {
  return date.empty() ? nlohmann::json(nullptr) : nlohmann::json(date);
}

}  // namespace

std::array<std::string, 2> PairImageNames(const PairFigures& f, const std::vector<ViewInfo>& views) {
  return {views[static_cast<std::size_t>(f.first)].name, views[static_cast<std::size_t>(f.second)].name};
}

std::array<std::string, 2> PairImageDates(const PairFigures& f, const std::vector<ViewInfo>& views) {
  const auto date = [&](int i) {
    const auto& t = views[static_cast<std::size_t>(i)].time_days;
    return t ? IsoDateTimeOfDays(*t) : std::string();
  };
  return {date(f.first), date(f.second)};
}

nlohmann::json PairFiguresToJson(const PairFigures& f, const std::vector<ViewInfo>& views) {
  return PairFiguresToJson(f, PairImageNames(f, views), PairImageDates(f, views));
}

nlohmann::json PairFiguresToJson(const PairFigures& f, const std::array<std::string, 2>& images,
                                 const std::array<std::string, 2>& dates) {
  return {{"images", images},
          {"indices", {f.first, f.second}},
          {"dates", {DateOrNull(dates[0]), DateOrNull(dates[1])}},
          {"intersection_deg", f.intersection_deg},
          {"incidence_deg", {f.incidence_first_deg, f.incidence_second_deg}},
          {"baseline_to_along_track_deg", f.baseline_to_along_track_deg},
          {"overlap", f.overlap},
          {"gap_days", Known(f.gap_days)},
          {"month_difference", f.month_difference < 0 ? nlohmann::json(nullptr) : nlohmann::json(f.month_difference)},
          {"leaf_change", f.leaf_change < 0 ? nlohmann::json(nullptr) : nlohmann::json(f.leaf_change == 1)},
          {"sun_angle_deg", Known(f.sun_angle_deg)},
          {"sun_azimuth_difference_deg", Known(f.sun_azimuth_difference_deg)},
          {"sun_elevation_difference_deg", Known(f.sun_elevation_difference_deg)},
          {"cost", f.cost},
          {"cost_terms",
           {{"angle", f.cost_angle},
            {"gap", f.cost_gap},
            {"season", f.cost_season},
            {"sun", f.cost_sun},
            {"incidence", f.cost_incidence},
            {"leaf", f.cost_leaf}}},
          {"accepted", f.accepted},
          {"selected", f.selected},
          {"rank", f.rank},
          {"reason", f.reason}};
}

PairFigures PairFiguresFromJson(const nlohmann::json& j, std::array<std::string, 2>* images,
                                std::array<std::string, 2>* dates) {
  PairFigures f;
  *images = j.at("images").get<std::array<std::string, 2>>();
  for (int k = 0; k < 2; ++k) {
    const nlohmann::json& d = j.at("dates").at(k);
    (*dates)[k] = d.is_null() ? std::string() : d.get<std::string>();
  }
  f.first = j.at("indices").at(0);
  f.second = j.at("indices").at(1);
  f.intersection_deg = j.at("intersection_deg");
  f.incidence_first_deg = j.at("incidence_deg").at(0);
  f.incidence_second_deg = j.at("incidence_deg").at(1);
  f.baseline_to_along_track_deg = j.at("baseline_to_along_track_deg");
  f.overlap = j.at("overlap");
  f.gap_days = KnownOrMinusOne(j.at("gap_days"));
  f.month_difference = j.at("month_difference").is_null() ? -1 : j.at("month_difference").get<int>();
  // Plans from before the leaf term have neither key.
  const nlohmann::json leaf = j.value("leaf_change", nlohmann::json());
  f.leaf_change = leaf.is_null() ? -1 : (leaf.get<bool>() ? 1 : 0);
  f.sun_angle_deg = KnownOrMinusOne(j.at("sun_angle_deg"));
  f.sun_azimuth_difference_deg = KnownOrMinusOne(j.at("sun_azimuth_difference_deg"));
  f.sun_elevation_difference_deg = KnownOrMinusOne(j.at("sun_elevation_difference_deg"));
  f.cost = j.at("cost");
  const nlohmann::json& terms = j.at("cost_terms");
  f.cost_angle = terms.at("angle");
  f.cost_gap = terms.at("gap");
  f.cost_season = terms.at("season");
  f.cost_sun = terms.at("sun");
  f.cost_incidence = terms.at("incidence");
  f.cost_leaf = terms.value("leaf", 0.0);
  f.accepted = j.at("accepted");
  f.selected = j.at("selected");
  f.rank = j.at("rank");
  f.reason = j.at("reason");
  return f;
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
