#include "satstereo/mvs/pair_selection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "satstereo/core/error.h"
#include "satstereo/geo/local_enu_frame.h"
#include "satstereo/mvs/pair_selection_json.h"
#include "satstereo/rpc/rpc_from_camera.h"

namespace satstereo {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
const GeodeticPoint kCentre{2.35, 48.85, 100.0};

// An RPC of a parallel projection looking at the centre from `incidence` degrees off nadir with the
// satellite at `azimuth` (clockwise from north), 0.5 m pixels, rows to the south; `offset_px` moves
// the image's footprint.
RpcModel ObliqueView(double incidence, double azimuth, double offset_px = 0) {
  const LocalEnuFrame frame(kCentre);
  const double t = std::tan(incidence * kDeg);
  const auto camera = [&](const GeodeticPoint& g) {
    const EnuPoint p = frame.FromGeodetic(g);
    const double e = p.east_m - p.up_m * t * std::sin(azimuth * kDeg);
    const double n = p.north_m - p.up_m * t * std::cos(azimuth * kDeg);
    return ImagePoint{500 + offset_px + e / 0.5, 500 - n / 0.5};
  };
  GroundVolume volume{
      kCentre.lon_deg - 0.01, kCentre.lon_deg + 0.01, kCentre.lat_deg - 0.01, kCentre.lat_deg + 0.01, 0, 200};
  RpcModel rpc = FitRpcToCamera(camera, volume);
  rpc.source = "view";
  return rpc;
}

ViewInfo View(const std::string& name, double incidence, double azimuth, int year, int month, int day,
              double sun_azimuth, double sun_elevation, double offset_px = 0) {
  ViewInfo v;
  v.name = name;
  v.rpc = ObliqueView(incidence, azimuth, offset_px);
  v.width = 1000;
  v.height = 1000;
  v.time_days = DaysSinceEpoch(year, month, day, 10, 30);
  v.sun_azimuth_deg = sun_azimuth;
  v.sun_elevation_deg = sun_elevation;
  return v;
}

// The AOI: 200 m around the centre, heights 50-150 m.
GroundVolume Aoi() {
  const double dlat = 100.0 / 111320.0, dlon = dlat / std::cos(kCentre.lat_deg * kDeg);
  return {kCentre.lon_deg - dlon, kCentre.lon_deg + dlon, kCentre.lat_deg - dlat, kCentre.lat_deg + dlat, 50, 150};
}

Eigen::Vector3d ToSatellite(double incidence, double azimuth) {
  return {std::sin(incidence * kDeg) * std::sin(azimuth * kDeg), std::sin(incidence * kDeg) * std::cos(azimuth * kDeg),
          std::cos(incidence * kDeg)};
}

TEST(ViewGeometry, CalendarDays) {
  EXPECT_EQ(DaysSinceEpoch(1970, 1, 1), 0.0);
  EXPECT_EQ(DaysSinceEpoch(2000, 3, 1), 11017.0);
  EXPECT_DOUBLE_EQ(DaysSinceEpoch(2000, 3, 1, 12), 11017.5);
  EXPECT_EQ(MonthOfDays(DaysSinceEpoch(2019, 12, 31, 23, 59)), 12);
  EXPECT_EQ(MonthOfDays(DaysSinceEpoch(2020, 1, 1)), 1);
  EXPECT_THROW(DaysSinceEpoch(2021, 2, 29), Error);
  EXPECT_EQ(IsoDateTimeOfDays(DaysSinceEpoch(2013, 6, 29, 6, 37, 14.4)), "2013-06-29T06:37:14Z");
}

TEST(ViewGeometry, RecoversTheAnglesOfAnObliqueView) {
  for (const auto& [incidence, azimuth] : {std::pair{0.5, 10.0}, {15.0, 90.0}, {30.0, 225.0}, {38.0, 300.0}}) {
    const ViewingGeometry g = ViewingGeometryAt(ObliqueView(incidence, azimuth), kCentre);
    EXPECT_NEAR(g.incidence_deg, incidence, 0.01);
    if (incidence > 1) {
      EXPECT_NEAR(g.satellite_azimuth_deg, azimuth, 0.01);
    }
    EXPECT_NEAR(g.along_track.y(), -1.0, 1e-6);  // rows run south
    EXPECT_NEAR(g.pixel.col, 500, 1e-3);
    EXPECT_NEAR(g.pixel.row, 500, 1e-3);
  }
}

TEST(PairSelection, MeasuresThePairFigures) {
  const std::vector<ViewInfo> views = {View("a", 10, 90, 2020, 6, 1, 120, 60),
                                       View("b", 20, 270, 2021, 1, 15, 160, 25)};
  const PairSelection s = SelectPairs(views, Aoi());
  ASSERT_EQ(s.pairs.size(), 1u);
  const PairFigures& f = s.pairs[0];
  const double expected = std::acos(ToSatellite(10, 90).dot(ToSatellite(20, 270))) / kDeg;
  EXPECT_NEAR(f.intersection_deg, expected, 0.01);
  EXPECT_NEAR(f.incidence_first_deg, 10, 0.01);
  EXPECT_NEAR(f.incidence_second_deg, 20, 0.01);
  EXPECT_NEAR(f.baseline_to_along_track_deg, 90, 0.01);  // east-west parallax, north-south track
  EXPECT_DOUBLE_EQ(f.overlap, 1.0);
  EXPECT_DOUBLE_EQ(f.gap_days.value(), DaysSinceEpoch(2021, 1, 15) - DaysSinceEpoch(2020, 6, 1));
  EXPECT_EQ(f.month_difference, 5);  // June and January
  EXPECT_NEAR(f.sun_azimuth_difference_deg.value(), 40, 1e-9);
  EXPECT_NEAR(f.sun_elevation_difference_deg.value(), 35, 1e-9);
  const auto sun = [](double az, double el) {
    return Eigen::Vector3d(std::sin(az * kDeg) * std::cos(el * kDeg), std::cos(az * kDeg) * std::cos(el * kDeg),
                           std::sin(el * kDeg));
  };
  EXPECT_NEAR(f.sun_angle_deg.value(), std::acos(sun(120, 60).dot(sun(160, 25))) / kDeg, 1e-9);
  // The cost, term by term with the default weights.
  EXPECT_NEAR(f.cost_terms.angle, 0.0, 1e-9);  // 30 degrees: inside the ideal range
  EXPECT_NEAR(f.cost_terms.gap, 180.0 / 30.0, 1e-12);
  EXPECT_NEAR(f.cost_terms.season, 5.0, 1e-12);
  EXPECT_NEAR(f.cost_terms.sun, *f.sun_angle_deg / 10.0, 1e-12);
  EXPECT_NEAR(f.cost_terms.incidence, 0.5 * 20.0 / 10.0, 1e-6);
  EXPECT_EQ(f.leaf_change, true);     // June in leaf, January not
  EXPECT_EQ(f.cost_terms.leaf, 0.0);  // off by default
  EXPECT_NEAR(f.cost,
              f.cost_terms.angle + f.cost_terms.gap + f.cost_terms.season + f.cost_terms.sun + f.cost_terms.incidence +
                  f.cost_terms.leaf,
              1e-12);
  EXPECT_TRUE(f.selected);
  EXPECT_EQ(f.reason, "kept");
}

// The leaf term: April and May are a month apart but on either side of leaf-out; August and
// September are alike. With the term (weight 10) the alike pair ranks first though its dates are
// further apart; with its weight at 0, the default, the closer dates win.
TEST(PairSelection, ADateOnEachSideOfLeafOutCostsTheLeafWeight) {
  const std::vector<ViewInfo> views = {
      View("april", 10, 90, 2020, 4, 20, 130, 55), View("may", 20, 270, 2020, 5, 20, 130, 60),
      View("august", 10, 80, 2021, 8, 1, 130, 62), View("september", 20, 260, 2021, 9, 15, 130, 52)};
  const auto find = [](const PairSelection& s, int a, int b) {
    for (const PairFigures& f : s.pairs) {
      if (f.first == a && f.second == b) return f;
    }
    ADD_FAILURE() << a << " " << b;
    return PairFigures{};
  };
  PairSelectionOptions leaf;
  leaf.weight_leaf = 10;
  const PairSelection s = SelectPairs(views, Aoi(), leaf);
  const PairFigures spring = find(s, 0, 1), summer = find(s, 2, 3);
  EXPECT_EQ(spring.leaf_change, true);
  EXPECT_NEAR(spring.cost_terms.leaf, 10.0, 1e-12);
  EXPECT_EQ(summer.leaf_change, false);
  EXPECT_EQ(summer.cost_terms.leaf, 0.0);
  EXPECT_LT(summer.rank, spring.rank);
  const PairSelection without = SelectPairs(views, Aoi());
  EXPECT_EQ(find(without, 0, 1).cost_terms.leaf, 0.0);
  EXPECT_LT(find(without, 0, 1).rank, find(without, 2, 3).rank);
}

// Known good and bad pairs: the good ones rank first, the bad ones are rejected or ranked last, each
// with its reason.
TEST(PairSelection, RanksGoodPairsFirst) {
  const std::vector<ViewInfo> views = {
      View("summer_east", 10, 90, 2020, 6, 1, 130, 62),       // 0
      View("summer_west", 15, 270, 2020, 6, 9, 128, 63),      // 1: with 0 and 2, 25-27 deg, days apart: best
      View("summer_near_0", 12, 100, 2020, 6, 5, 129, 62),    // 2: with 0, about 3 deg: too little
      View("summer_oblique", 38, 265, 2020, 6, 3, 130, 62),   // 3: with 0, 48 deg: too much
      View("winter_west", 14, 262, 2020, 12, 20, 160, 22),    // 4: opposite season, low sun
      View("grazing", 45, 180, 2020, 6, 2, 130, 62),          // 5: incidence 45 deg
      View("elsewhere", 10, 270, 2020, 6, 4, 130, 62, 3000),  // 6: does not see the AOI
  };
  PairSelectionOptions options;
  options.max_pairs = 3;
  options.max_intersection_deg = 45;  // Facciolo et al.'s limit for multi-date pairs (the default is 60)
  const PairSelection s = SelectPairs(views, Aoi(), options);
  ASSERT_EQ(s.pairs.size(), 21u);
  const auto find = [&](int i, int j) -> const PairFigures& {
    for (const PairFigures& f : s.pairs) {
      if (f.first == i && f.second == j) return f;
    }
    ADD_FAILURE() << "no pair " << i << "-" << j;
    return s.pairs.front();
  };
  for (const PairFigures& f : s.pairs) {
    std::printf("%-15s %-15s angle %5.1f inc %4.1f %4.1f overlap %.2f gap %5.0f d cost %6.2f rank %2d %s\n",
                views[f.first].name.c_str(), views[f.second].name.c_str(), f.intersection_deg, f.incidence_first_deg,
                f.incidence_second_deg, f.overlap, f.gap_days.value_or(-1), f.cost, f.rank, f.reason.c_str());
  }
  // The two short-gap, same-season pairs with a good angle and low incidences come first.
  ASSERT_EQ(s.selected.size(), 3u);
  const PairFigures& first = s.pairs[static_cast<std::size_t>(s.selected[0])];
  const PairFigures& second = s.pairs[static_cast<std::size_t>(s.selected[1])];
  EXPECT_EQ(std::pair(first.first, first.second), std::pair(1, 2));
  EXPECT_EQ(std::pair(second.first, second.second), std::pair(0, 1));
  EXPECT_EQ(first.rank, 1);
  // The rejections and their reasons.
  EXPECT_NE(find(0, 2).reason.find("too little parallax"), std::string::npos);
  EXPECT_NE(find(0, 3).reason.find("views too different"), std::string::npos);
  for (int i = 0; i < 5; ++i) EXPECT_NE(find(i, 5).reason.find("incidence"), std::string::npos) << i;
  for (int i = 0; i < 6; ++i) EXPECT_NE(find(i, 6).reason.find("overlap"), std::string::npos) << i;
  // The winter view comes after every accepted summer pair.
  int last_summer = 0, first_winter = 1000;
  for (const PairFigures& f : s.pairs) {
    if (!f.accepted) continue;
    if (f.first == 4 || f.second == 4) {
      first_winter = std::min(first_winter, f.rank);
    } else {
      last_summer = std::max(last_summer, f.rank);
    }
  }
  EXPECT_LT(last_summer, first_winter);
  // Accepted pairs beyond max_pairs say so; the order is accepted by cost, then rejected.
  int beyond = 0;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const PairFigures& f = s.pairs[k];
    beyond += f.accepted && !f.selected;
    if (f.accepted && !f.selected) {
      EXPECT_NE(f.reason.find("beyond max_pairs"), std::string::npos);
    }
    if (k > 0 && f.accepted) {
      EXPECT_TRUE(s.pairs[k - 1].accepted);
    }
    if (k > 0 && f.accepted == s.pairs[k - 1].accepted) {
      EXPECT_GE(f.cost, s.pairs[k - 1].cost);
    }
  }
  EXPECT_GT(beyond, 0);
}

TEST(PairSelection, RejectsBadInput) {
  const std::vector<ViewInfo> one = {View("a", 10, 90, 2020, 6, 1, 130, 62)};
  EXPECT_THROW(SelectPairs(one, Aoi()), Error);
  std::vector<ViewInfo> two = {one[0], View("b", 15, 270, 2020, 6, 9, 128, 63)};
  PairSelectionOptions bad;
  bad.min_intersection_deg = 70;  // above the maximum (60)
  EXPECT_THROW(SelectPairs(two, Aoi(), bad), Error);
  GroundVolume empty = Aoi();
  empty.max_lon_deg = empty.min_lon_deg;
  EXPECT_THROW(SelectPairs(two, empty), Error);
  // Unknown dates and sun: the pair is still measured, at the documented costs.
  two[1].time_days.reset();
  two[1].sun_azimuth_deg = NAN;
  const PairFigures f = SelectPairs(two, Aoi()).pairs[0];
  EXPECT_FALSE(f.gap_days);
  EXPECT_FALSE(f.month_difference);
  EXPECT_FALSE(f.sun_angle_deg);
  EXPECT_NEAR(f.cost_terms.gap, 6.0, 1e-12);
  EXPECT_NEAR(f.cost_terms.season, 3.0, 1e-12);
  EXPECT_EQ(f.cost_terms.sun, 0.0);
  EXPECT_FALSE(f.leaf_change);
  EXPECT_EQ(f.cost_terms.leaf, 0.0);
  // Its row of the pair table says so with nulls, and keeps what is known.
  const nlohmann::json row = PairFiguresToJson(f, two);
  for (const char* key : {"gap_days", "month_difference", "leaf_change", "sun_angle_deg", "sun_azimuth_difference_deg",
                          "sun_elevation_difference_deg"}) {
    EXPECT_TRUE(row.at(key).is_null()) << key;
  }
  EXPECT_EQ(row.at("images"), nlohmann::json::parse(R"(["a", "b"])"));
  EXPECT_EQ(row.at("dates")[0], "2020-06-01T10:30:00Z");  // the view's acquisition time
  EXPECT_TRUE(row.at("dates")[1].is_null());
  EXPECT_EQ(row.at("indices"), nlohmann::json::parse("[0, 1]"));
  EXPECT_DOUBLE_EQ(row.at("cost_terms").at("gap").get<double>(), 6.0);
  EXPECT_DOUBLE_EQ(row.at("cost").get<double>(), f.cost);
}

}  // namespace
}  // namespace satstereo
