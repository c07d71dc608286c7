#pragma once

// Bounds of a fused cell's height error: the 68 % and 90 % quantiles of |height error| predicted from
// what the run knows of the cell (how far its points agree, how many pairs and points it has, whether
// its height was filled or taken from its neighbours, its label, how far its height stands from its
// neighbours': an edge, the base-to-height ratio of its pairs) and the grid's resolution. Each
// bound is a linear quantile regression in log space, log(bound + kUncertaintyOffsetM) = features .
// coefficients, fitted once on scenes with truth (docs/uncertainty.md says which, and how to refit);
// the coefficients are data, docs/uncertainty_model.json, compiled in. The features come from the
// fused rasters alone, so that a finished run's fused tiles give the same features as fusion did.

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "satstereo/mvs/fusion.h"

namespace satstereo {

inline constexpr int kUncertaintyFeatures = 12;
using UncertaintyFeatures = std::array<double, kUncertaintyFeatures>;
// The features' names, as docs/uncertainty_model.json lists the coefficients.
extern const std::array<const char*, kUncertaintyFeatures> kUncertaintyFeatureNames;
// Added to |error| before the log, so that a cell measured exactly does not weigh as minus infinity.
inline constexpr double kUncertaintyOffsetM = 0.05;

// What the fused rasters hold of one cell with a height.
struct FusedCell {
  int points = 0;          // count.tif band 1 (0: its height came from its neighbours, or was filled)
  int pairs = 0;           // count.tif band 2
  float spread_m = 0;      // spread.tif, NaN when filled
  std::uint8_t label = 0;  // labels.tif, kNoLabel without labels
  bool filled = false;     // filled.tif
  float relief_m = 0;      // the largest |height - a neighbour's height| of its 8 neighbours with one (0: none)
  float base_to_height = std::numeric_limits<float>::quiet_NaN();  // FusedRasters::base_to_height
};

// FusedCell::relief_m of cell (x, y) of a DSM window (NaN: no height).
float CellRelief(ImageView<const float> dsm, int x, int y);

// The features of a cell on a grid of `resolution_m`: 1, log(spread + offset), 1 / pairs,
// log(points), filled, from its neighbours, vegetation, building, water, log(resolution / 0.5 m),
// log(relief + offset), log(0.5 / base-to-height ratio) (0 when unknown): a pair's height error is its
// disparity error over its base-to-height ratio.
UncertaintyFeatures CellUncertaintyFeatures(const FusedCell& cell, double resolution_m);

struct HeightUncertaintyModel {
  UncertaintyFeatures bound68{}, bound90{};  // the coefficients of each bound
  // Provenance: the scenes it was fitted on, the code's commit and the fit's command.
  std::vector<std::string> fitted_on;
  std::string commit, command;

  // The bound (metres, >= 0) of the coefficients `b` for features `x`.
  static float Bound(const UncertaintyFeatures& b, const UncertaintyFeatures& x);
  // docs/uncertainty_model.json as this build compiled it in.
  static const HeightUncertaintyModel& Fitted();
  // The model of a docs/uncertainty_model.json text; throws Error(kInvalidInput) naming what is wrong.
  static HeightUncertaintyModel FromJsonText(const std::string& text);
};

// Sets bound68 and bound90 of every cell of `rasters` with a height inside `cells` (a window of the
// rasters' own pixels; width 0: all), NaN elsewhere; bound90 is at least bound68 (two quantiles fitted
// apart may cross where the data are thin). The relief of a cell on the rasters' edge sees only the
// neighbours inside them: fusion bounds a tile's cells in a window with a halo.
void AddHeightBounds(const HeightUncertaintyModel& model, double resolution_m, FusedRasters* rasters,
                     CellWindow cells = {});

}  // namespace satstereo
