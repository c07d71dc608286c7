#include "satstereo/mvs/pair_selection.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "satstereo/core/check.h"
#include "satstereo/core/error.h"

namespace satstereo {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Vector3d SunDirection(double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * kDeg, el = elevation_deg * kDeg;
  return {std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el)};
}

double CyclicDifference(double a, double b, double period) {
  const double d = std::fmod(std::abs(a - b), period);
  return std::min(d, period - d);
}

std::string Degrees(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f", value);
  return text;
}

}  // namespace

bool PairSelectionOptions::Check(std::string* why) const {
  if (!(min_intersection_deg < max_intersection_deg)) {
    return CheckFailed(why, "intersection angle limits must satisfy 0 <= min < max <= 180");
  }
  if (!(max_incidence_deg < 90)) return CheckFailed(why, "max_incidence_deg must be below 90");
  if (!(ideal_min_intersection_deg <= ideal_max_intersection_deg)) {
    return CheckFailed(why, "ideal intersection range is empty");
  }
  return CheckFieldRanges(*this, why);
}

PairSelection SelectPairs(const std::vector<ViewInfo>& views, const GroundVolume& aoi,
                          const PairSelectionOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "pair selection options: " + why);
  if (!aoi.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "pair selection AOI: " + why);
  if (views.size() < 2) {
    throw Error(ErrorCategory::kInvalidInput,
                "pair selection needs at least two images, got " + std::to_string(views.size()));
  }
  PairSelection result;
  result.centre = {0.5 * (aoi.min_lon_deg + aoi.max_lon_deg), 0.5 * (aoi.min_lat_deg + aoi.max_lat_deg),
                   0.5 * (aoi.min_h_m + aoi.max_h_m)};

  std::vector<ViewingGeometry> geometry;
  std::vector<std::vector<bool>> footprint;
  for (const ViewInfo& v : views) {
    geometry.push_back(ViewingGeometryAt(v.rpc, result.centre));
    footprint.push_back(FootprintMask(v.rpc, v.width, v.height, aoi));
  }

  for (int i = 0; i < static_cast<int>(views.size()); ++i) {
    for (int j = i + 1; j < static_cast<int>(views.size()); ++j) {
      const ViewInfo& a = views[i];
      const ViewInfo& b = views[j];
      const ViewingGeometry& ga = geometry[i];
      const ViewingGeometry& gb = geometry[j];
      PairFigures f;
      f.first = i;
      f.second = j;
      f.intersection_deg = std::acos(std::clamp(ga.to_satellite.dot(gb.to_satellite), -1.0, 1.0)) / kDeg;
      f.incidence_first_deg = ga.incidence_deg;
      f.incidence_second_deg = gb.incidence_deg;
      // A height difference dh moves a point by dh * tan(incidence) away from the satellite on the
      // ground; the difference of that motion between the views is the parallax direction.
      const Eigen::Vector2d parallax =
          ga.to_satellite.head<2>() / ga.to_satellite.z() - gb.to_satellite.head<2>() / gb.to_satellite.z();
      if (parallax.norm() > 1e-9) {
        const double c = std::abs(parallax.normalized().dot(ga.along_track));
        f.baseline_to_along_track_deg = std::acos(std::min(1.0, c)) / kDeg;
      }
      int both = 0;
      for (std::size_t k = 0; k < footprint[i].size(); ++k) both += footprint[i][k] && footprint[j][k];
      f.overlap = static_cast<double>(both) / static_cast<double>(footprint[i].size());
      if (a.time_days && b.time_days) {
        f.gap_days = std::abs(*a.time_days - *b.time_days);
        f.month_difference =
            static_cast<int>(CyclicDifference(MonthOfDays(*a.time_days), MonthOfDays(*b.time_days), 12));
        // Deciduous crowns are in leaf May - October in the north, November - April in the south.
        const auto leaf_on = [north = result.centre.lat_deg >= 0](double days) {
          const int month = MonthOfDays(days);
          const bool summer = month >= 5 && month <= 10;
          return north ? summer : !summer;
        };
        f.leaf_change = leaf_on(*a.time_days) != leaf_on(*b.time_days);
      }
      if (std::isfinite(a.sun_azimuth_deg) && std::isfinite(a.sun_elevation_deg) && std::isfinite(b.sun_azimuth_deg) &&
          std::isfinite(b.sun_elevation_deg)) {
        const double c = SunDirection(a.sun_azimuth_deg, a.sun_elevation_deg)
                             .dot(SunDirection(b.sun_azimuth_deg, b.sun_elevation_deg));
        f.sun_angle_deg = std::acos(std::clamp(c, -1.0, 1.0)) / kDeg;
        f.sun_azimuth_difference_deg = CyclicDifference(a.sun_azimuth_deg, b.sun_azimuth_deg, 360);
        f.sun_elevation_difference_deg = std::abs(a.sun_elevation_deg - b.sun_elevation_deg);
      }

      // The cost, term by term (see PairSelectionOptions). Unknown dates cost the gap cap and three
      // months of season: never better than a known short gap.
      const double below = std::max(0.0, options.ideal_min_intersection_deg - f.intersection_deg);
      const double above = std::max(0.0, f.intersection_deg - options.ideal_max_intersection_deg);
      PairCostTerms& t = f.cost_terms;
      t.angle = options.weight_angle * (below + above) / 5.0;
      const double gap = f.gap_days ? std::min(*f.gap_days, options.max_gap_days) : options.max_gap_days;
      t.gap = options.weight_gap * gap / 30.0;
      t.season = options.weight_season * f.month_difference.value_or(3);
      t.sun = f.sun_angle_deg ? options.weight_sun * *f.sun_angle_deg / 10.0 : 0.0;
      t.incidence = options.weight_incidence * std::max(f.incidence_first_deg, f.incidence_second_deg) / 10.0;
      t.leaf = f.leaf_change.value_or(false) ? options.weight_leaf : 0.0;
      f.cost = t.angle + t.gap + t.season + t.sun + t.incidence + t.leaf;

      const double max_incidence = std::max(f.incidence_first_deg, f.incidence_second_deg);
      if (f.overlap < options.min_overlap) {
        f.reason =
            "overlap " + Degrees(100 * f.overlap) + " % of the AOI < " + Degrees(100 * options.min_overlap) + " %";
      } else if (max_incidence > options.max_incidence_deg) {
        f.reason = "incidence " + Degrees(max_incidence) + " deg > " + Degrees(options.max_incidence_deg);
      } else if (f.intersection_deg < options.min_intersection_deg) {
        f.reason = "intersection angle " + Degrees(f.intersection_deg) + " deg < " +
                   Degrees(options.min_intersection_deg) + " (too little parallax)";
      } else if (f.intersection_deg > options.max_intersection_deg) {
        f.reason = "intersection angle " + Degrees(f.intersection_deg) + " deg > " +
                   Degrees(options.max_intersection_deg) + " (views too different)";
      } else {
        f.accepted = true;
      }
      result.pairs.push_back(f);
    }
  }

  // Accepted pairs first by cost, then the rejected ones by cost; ties by view indices.
  std::stable_sort(result.pairs.begin(), result.pairs.end(), [](const PairFigures& x, const PairFigures& y) {
    if (x.accepted != y.accepted) return x.accepted;
    if (x.cost != y.cost) return x.cost < y.cost;
    return std::pair(x.first, x.second) < std::pair(y.first, y.second);
  });
  int rank = 0;
  for (std::size_t k = 0; k < result.pairs.size(); ++k) {
    PairFigures& f = result.pairs[k];
    if (!f.accepted) continue;
    f.rank = ++rank;
    if (options.max_pairs == 0 || rank <= options.max_pairs) {
      f.selected = true;
      f.reason = "kept";
      result.selected.push_back(static_cast<int>(k));
    } else {
      f.reason = "beyond max_pairs (" + std::to_string(options.max_pairs) + ")";
    }
  }
  return result;
}

}  // namespace satstereo
