#pragma once

// Pair selection for multi-date stereo, after Facciolo, de Franchis and Meinhardt-Llopis 2017
// ("Automatic 3D reconstruction from multi-date satellite images", the winning method of the IARPA
// MVS3DM challenge): pairs are kept when their intersection angle lies in roughly 5-45 degrees (60 here) and both
// views are close to nadir, then ranked so that the shortest date gap and the same season come first,
// with a penalty for different sun angles (shadows and radiometry that do not match).
//
// The ranking is a cost, lower is better, documented term by term in PairSelectionOptions; every
// figure and every term is reported so that a user can see why a pair came where it did.

#include <array>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "satstereo/core/schema.h"
#include "satstereo/mvs/view_geometry.h"
#include "satstereo/rpc/rpc_from_camera.h"

namespace satstereo {

// Hard limits reject a pair, with the reason; the cost terms rank the accepted ones (lower is better).
// Each cost term is a weight times a figure in the unit its field names; a weight of 0 switches it off.
struct PairSelectionOptions {
  double min_intersection_deg = 5, max_intersection_deg = 60;
  double max_incidence_deg = 40;
  double min_overlap = 0.25;
  int max_pairs = 0;
  double ideal_min_intersection_deg = 10, ideal_max_intersection_deg = 30;
  double weight_angle = 1;
  double max_gap_days = 180;
  double weight_gap = 1, weight_season = 1, weight_sun = 1, weight_incidence = 0.5;
  double weight_leaf = 0;  // off: docs/tuning.md

  bool Check(std::string* why) const;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"min_intersection_deg", "deg", 0, 180, "pairs whose rays meet at a smaller angle are rejected",
                "min-angle"},
          o.min_intersection_deg);
    visit(Field{"max_intersection_deg", "deg", 0, 180,
                "pairs at a wider angle are rejected (along-track triplets have a fore-aft pair near 50 degrees, "
                "taken seconds apart: the most precise of the three)",
                "max-angle"},
          o.max_intersection_deg);
    visit(Field{"max_incidence_deg", "deg", kAboveZero, 90,
                "pairs with a view farther from nadir are rejected (below 90)", "max-incidence"},
          o.max_incidence_deg);
    visit(Field{"min_overlap", "", 0, 1,
                "share of the AOI both images must see (a pair is used only on the tiles it sees)"},
          o.min_overlap);
    visit(Field{"max_pairs", "", 0, kUnbounded, "keep the best N accepted pairs; 0: all", "--max-pairs"}, o.max_pairs);
    visit(Field{"ideal_min_intersection_deg", "deg", -kUnbounded, kUnbounded,
                "the angle term is the distance, in units of 5 degrees, outside [ideal_min, ideal_max]: wide enough "
                "for height precision, narrow enough for images that look alike"},
          o.ideal_min_intersection_deg);
    visit(Field{"ideal_max_intersection_deg", "deg", -kUnbounded, kUnbounded, "see ideal_min_intersection_deg"},
          o.ideal_max_intersection_deg);
    visit(Field{"weight_angle", "", 0, kUnbounded, "weight of the angle term"}, o.weight_angle);
    visit(Field{"max_gap_days", "days", kAboveZero, kUnbounded,
                "the gap term is the date gap in months of 30 days, capped here (beyond it the season decides)"},
          o.max_gap_days);
    visit(Field{"weight_gap", "", 0, kUnbounded, "weight of the date gap term"}, o.weight_gap);
    visit(Field{"weight_season", "", 0, kUnbounded,
                "weight of the cyclic month difference (0 - 6): vegetation, snow and sun height follow the season"},
          o.weight_season);
    visit(Field{"weight_sun", "", 0, kUnbounded,
                "weight of the angle between the two sun directions, in units of 10 degrees (0 when unknown)"},
          o.weight_sun);
    visit(Field{"weight_incidence", "", 0, kUnbounded,
                "weight of the larger incidence of the two views, in units of 10 degrees (occlusions, resolution)"},
          o.weight_incidence);
    visit(Field{"weight_leaf", "", 0, kUnbounded,
                "cost of a pair whose dates differ in leaf state: one in the deciduous growing season (May - October "
                "north of the equator, November - April south of it) and one outside it; the crowns' texture changes "
                "and they no longer match (0 when a date is unknown)"},
          o.weight_leaf);
  }
};

// The terms of a pair's cost (see PairSelectionOptions).
struct PairCostTerms {
  double angle = 0, gap = 0, season = 0, sun = 0, incidence = 0, leaf = 0;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"angle", "", 0, 0, "the intersection angle outside the ideal range"}, o.angle);
    visit(Field{"gap", "", 0, 0, "the date gap"}, o.gap);
    visit(Field{"season", "", 0, 0, "the cyclic month difference"}, o.season);
    visit(Field{"sun", "", 0, 0, "the angle between the sun directions"}, o.sun);
    visit(Field{"incidence", "", 0, 0, "the larger incidence"}, o.incidence);
    visit(Field{"leaf", "", 0, 0, "a change of leaf state"}, o.leaf);
  }
};

// Every figure of one pair (i < j) at the AOI centre. A figure of the dates or the sun is unset when a
// view has none.
struct PairFigures {
  int first = 0, second = 0;  // indices into the views
  double intersection_deg = 0;
  double incidence_first_deg = 0, incidence_second_deg = 0;
  // Angle (0..90) between the parallax direction on the ground (how a height difference moves a point
  // from one view to the other) and the first view's along-track direction. Reported only: the
  // rectification handles any direction.
  double baseline_to_along_track_deg = 0;
  double overlap = 0;  // share of the AOI both images see
  std::optional<double> gap_days;
  std::optional<int> month_difference;  // cyclic, 0..6
  std::optional<bool> leaf_change;      // one date in the growing season and the other not
  std::optional<double> sun_angle_deg;  // between the sun directions
  std::optional<double> sun_azimuth_difference_deg, sun_elevation_difference_deg;

  // The ranking.
  bool accepted = false;
  std::string reason;  // why it was rejected, or "kept" / "beyond max_pairs"
  double cost = 0;     // the sum of the terms
  PairCostTerms cost_terms;
  int rank = 0;  // 1-based among the accepted pairs; 0 when rejected
  bool selected = false;

  // A row of the pair table (`satstereo pairs --json`, plan.json's pairs), its keys beside the views'
  // (PairTableRow); unknown figures null.
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    auto indices = std::tie(o.first, o.second);
    visit(Field{"indices", "", 0, 0, "the two views' indices"}, indices);
    visit(Field{"intersection_deg", "deg", 0, 0, "the angle between the two lines of sight"}, o.intersection_deg);
    auto incidences = std::tie(o.incidence_first_deg, o.incidence_second_deg);
    visit(Field{"incidence_deg", "deg", 0, 0, "each view's incidence"}, incidences);
    visit(Field{"baseline_to_along_track_deg", "deg", 0, 0,
                "between the parallax direction on the ground and the first view's along-track direction"},
          o.baseline_to_along_track_deg);
    visit(Field{"overlap", "", 0, 0, "share of the AOI both images see"}, o.overlap);
    visit(Field{"gap_days", "days", 0, 0, "between the two dates"}, o.gap_days);
    visit(Field{"month_difference", "", 0, 0, "cyclic, 0 - 6"}, o.month_difference);
    visit(Field{"leaf_change", "", 0, 0, "one date in the growing season and the other not"}, o.leaf_change);
    visit(Field{"sun_angle_deg", "deg", 0, 0, "between the sun directions"}, o.sun_angle_deg);
    visit(Field{"sun_azimuth_difference_deg", "deg", 0, 0, "cyclic"}, o.sun_azimuth_difference_deg);
    visit(Field{"sun_elevation_difference_deg", "deg", 0, 0, ""}, o.sun_elevation_difference_deg);
    visit(Field{"cost", "", 0, 0, "the sum of the terms"}, o.cost);
    visit(Field{"cost_terms", "", 0, 0, "the cost term by term"}, o.cost_terms);
    visit(Field{"accepted", "", 0, 0, "passed every test"}, o.accepted);
    visit(Field{"selected", "", 0, 0, "among the pairs matched"}, o.selected);
    visit(Field{"rank", "", 0, 0, "1-based among the accepted pairs; 0 when rejected"}, o.rank);
    visit(Field{"reason", "", 0, 0, "why it was rejected, or kept / beyond max_pairs"}, o.reason);
  }
};

// A row of the pair table: a pair's figures and its views' names (or image paths) and ISO 8601 dates.
struct PairTableRow {
  PairFigures figures;
  std::array<std::string, 2> images;
  std::array<std::optional<std::string>, 2> dates;  // unset when unknown

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"images", "", 0, 0, "the two views"}, o.images);
    visit(Field{"dates", "", 0, 0, "their dates, ISO 8601 (null: unknown)"}, o.dates);
    PairFigures::Fields(o.figures, visit);  // the figures' keys in the row itself
  }
};

struct PairSelection {
  std::vector<PairFigures> pairs;  // every pair: selected ones first by rank, then the others by cost
  std::vector<int> selected;       // indices into `pairs` of the selected ones, best first
  GeodeticPoint centre;            // where the angles were measured
};

// Measures and ranks every pair of views over the AOI. Deterministic: ties of cost are broken by the
// view indices. Throws Error(kInvalidInput) for fewer than two views or bad options or AOI.
PairSelection SelectPairs(const std::vector<ViewInfo>& views, const GroundVolume& aoi,
                          const PairSelectionOptions& options = {});

}  // namespace satstereo
