#pragma once

// How well a run's uncertainty.tif predicts its height errors, and the samples its model is fitted on
// (uncertainty_fit.h): each truth cell (or truth point) the run has a height for gives the features of
// the run's cell there (HeightUncertaintyModel's, from the run's files), its bounds and its |height
// error|. Calibration: the share of cells within their 68 % and 90 % bounds, and per decile of the
// predicted bound the observed quantile (a reliability diagram).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/core/schema.h"
#include "satstereo/eval/dsm_metrics.h"
#include "satstereo/mvs/height_uncertainty.h"

namespace satstereo {

struct UncertaintySample {
  UncertaintyFeatures features{};
  float abs_error_m = 0;
  float bound68_m = 0, bound90_m = 0;  // the run's uncertainty.tif
};

// A finished run's cells, looked up at ground points of the run's CRS (nearest cell): the heights of
// its dsm.tif, the features and bounds of its fused tiles (fused/*.tile: fusion's own rasters, before
// the finish levels flat regions or converts heights), read whole.
class RunCells {
 public:
  // Throws Error(kIo) naming a missing or unreadable file of the run, or a run without fused tiles.
  explicit RunCells(const std::string& run_dir);
  double resolution_m() const { return geotransform_[1]; }
  // The run's height at (easting, northing), NaN outside the grid or where it has none; with a
  // height, `sample` gets its features and bounds (its error left 0).
  float At(double easting_m, double northing_m, UncertaintySample* sample) const;

 private:
  std::array<double, 6> geotransform_{};
  Image<float> dsm_;    // dsm.tif
  FusedRasters fused_;  // the fused tiles, on the whole grid
};

// The samples of a run against a truth DSM by `eval dsm`'s protocol (EvaluateDsmFiles: reprojected
// onto the truth's grid, registered, crop_to_dsm as asked): one per truth cell with an error, the
// features those of the run's cell under it (the registration's shift undone). `registration`
// (optional) gets the shift. Throws as EvaluateDsmFiles, and Error(kInvalidInput) when the truth's CRS
// is not the run's.
std::vector<UncertaintySample> SamplesAgainstTruthDsm(const std::string& run_dir, const std::string& truth,
                                                      const DsmEvalOptions& options,
                                                      DsmRegistration* registration = nullptr);

// Per decile of the predicted 68 % bound (and, separately, of the 90 % one): the median prediction and
// the observed quantile of |error| of the decile's samples.
struct ReliabilityBin {
  double predicted68_m = 0, observed68_m = 0, predicted90_m = 0, observed90_m = 0;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"predicted68_m", "m", 0, 0, "median 68 % bound of the decile (of the 68 % bounds)"}, o.predicted68_m);
    visit(Field{"observed68_m", "m", 0, 0, "68th percentile of |error| in that decile"}, o.observed68_m);
    visit(Field{"predicted90_m", "m", 0, 0, "median 90 % bound of the decile (of the 90 % bounds)"}, o.predicted90_m);
    visit(Field{"observed90_m", "m", 0, 0, "90th percentile of |error| in that decile"}, o.observed90_m);
  }
};

struct UncertaintyCalibration {
  std::int64_t cells = 0;
  double within68 = 0, within90 = 0;  // shares of the cells with |error| <= their bound
  double median_abs_error_m = 0;
  std::vector<ReliabilityBin> deciles;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"cells", "", 0, 0, "truth cells (or points) with a height of the run"}, o.cells);
    visit(Field{"within68", "", 0, 0, "share with |error| within the 68 % bound (calibrated: 0.68)"}, o.within68);
    visit(Field{"within90", "", 0, 0, "share with |error| within the 90 % bound (calibrated: 0.90)"}, o.within90);
    visit(Field{"median_abs_error_m", "m", 0, 0, "median |error|"}, o.median_abs_error_m);
    visit(Field{"deciles", "", 0, 0, "the reliability diagram: per decile of each bound"}, o.deciles);
  }
};

// The calibration of the samples' bounds (as they hold them). Empty samples give zero cells.
UncertaintyCalibration CalibrateUncertainty(std::vector<UncertaintySample> samples);

// The samples' bounds recomputed with another model (a refit, a model left out of a block).
void ApplyModel(const HeightUncertaintyModel& model, std::vector<UncertaintySample>* samples);

}  // namespace satstereo
