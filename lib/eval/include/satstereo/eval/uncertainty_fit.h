#pragma once

// The fit of HeightUncertaintyModel: per bound, a linear quantile regression of log(|error| +
// kUncertaintyOffsetM) on the features (Koenker's check loss, minimized by iteratively reweighted
// least squares), each scene weighing the same whatever its number of samples. Deterministic.

#include <string>
#include <vector>

#include "satstereo/eval/uncertainty_calibration.h"
#include "satstereo/mvs/height_uncertainty.h"

namespace satstereo {

struct UncertaintyScene {
  std::string name;  // for the provenance: "synth small seed 1", "ZY-3 base0126block0066"
  std::vector<UncertaintySample> samples;
};

// The coefficients of the quantile `tau` (0 < tau < 1). Throws Error(kInvalidInput) without samples.
UncertaintyFeatures FitQuantileRegression(const std::vector<UncertaintyScene>& scenes, double tau);

// Both bounds; the provenance's scenes are the scenes' names, its commit and command the caller's.
HeightUncertaintyModel FitHeightUncertainty(const std::vector<UncertaintyScene>& scenes);

// docs/uncertainty_model.json's text of a model (what HeightUncertaintyModel::FromJsonText reads), with
// each scene's sample count and calibration in sample.
std::string HeightUncertaintyModelJson(const HeightUncertaintyModel& model,
                                       const std::vector<UncertaintyScene>& scenes);

}  // namespace satstereo
