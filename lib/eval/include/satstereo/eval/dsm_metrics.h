#pragma once

// DSM evaluation as the IARPA MVS3DM / DFC2019 Track 3 protocols define it: the DSM is reprojected
// onto the ground truth's grid, registered to it (a horizontal shift searched over +-max_shift_m at
// the grid's resolution with a quadratic refinement of the best cell, then the vertical offset as
// the median height difference), and scored: median |dZ|, RMSE, NMAD, Z68 / Z90, completeness (the
// share of ground-truth cells within 1 m), correctness (the share of DSM cells within 1 m), per
// class, and the combined mIoU whose true positives also need |dZ| < 1 m.

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/core/schema.h"
#include "satstereo/mvs/dsm_registration.h"

namespace satstereo {

struct DsmEvalOptions {
  bool register_dsm = true;
  double max_shift_m = 10.0, threshold_m = 1.0;
  std::vector<std::uint8_t> classes = {2, 5, 6, 9, 17};
  bool strict = false;
  double outlier_sigma = 0;
  bool crop_to_dsm = false;
  bool Check(std::string* why) const;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"register_dsm", "", 0, 0, "register the DSM to the truth (a 3-D translation) before scoring",
                "!no-register"},
          o.register_dsm);
    visit(Field{"max_shift_m", "m", 0, 1e5, "the registration's horizontal search radius", "max-shift"}, o.max_shift_m);
    visit(Field{"threshold_m", "m", kAboveZero, kUnbounded, "completeness, correctness and the combined IoU's test",
                "threshold"},
          o.threshold_m);
    visit(Field{"classes", "", 0, 255, "the label codes scored in the IoUs"}, o.classes);
    visit(Field{"strict", "", 0, 0, "combined IoU: a correct label with a wrong height is a miss (StereoEvalOptions)"},
          o.strict);
    visit(Field{"outlier_sigma", "", 0, kUnbounded,
                "the error statistics (not completeness) leave out cells with |dz - mean dz| above this many standard "
                "deviations, as demcompare's do with 3; 0: keep all"},
          o.outlier_sigma);
    visit(Field{"crop_to_dsm", "", 0, 0,
                "score only the truth cells inside the DSM raster's extent (a DSM of an AOI smaller than the truth)"},
          o.crop_to_dsm);
  }
};

// The truth cells a run could have measured (synth's view_NN_visible.tif): the share of the truth
// cells in a set, and the completeness within it.
struct VisibleShare {
  std::int64_t cells = 0;   // truth cells in the set
  double share = 0;         // of all truth cells (of the class)
  double completeness = 0;  // of the set's cells within the threshold

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"cells", "", 0, 0, "truth cells in the set"}, o.cells);
    visit(Field{"share", "", 0, 0, "of all truth cells (of the class)"}, o.share);
    visit(Field{"completeness", "", 0, 0, "of the set's cells, the share within the threshold"}, o.completeness);
  }
};

// The visibility bound's sets (with DsmVisibility; unset without it, sunlit_by_pair without the sunlit
// maps): the truth cells both views of one of the run's pairs see, those two views see, and those both
// views of a pair see in sunlight.
// The fields of a score's three sets (its members seen_by_pair, seen_by_two, sunlit_by_pair), keys at
// the score's level.
template <typename Self, typename Visit>
void VisibleShareFields(Self& o, Visit&& visit) {
  visit(WhenSet(Field{"seen_by_pair", "", 0, 0, "cells both views of one of the run's pairs see"}), o.seen_by_pair);
  visit(WhenSet(Field{"seen_by_two_views", "", 0, 0, "cells two views see"}), o.seen_by_two);
  visit(WhenSet(Field{"sunlit_by_pair", "", 0, 0, "cells both views of a pair see in sunlight"}), o.sunlit_by_pair);
}

struct DsmClassScore {
  std::int64_t cells = 0;        // the class's truth cells with a DSM height
  std::int64_t truth_cells = 0;  // the class's truth cells
  double median_abs_dz_m = 0, rmse_m = 0, completeness = 0;
  std::optional<VisibleShare> seen_by_pair, seen_by_two, sunlit_by_pair;  // with DsmVisibility

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"cells", "", 0, 0, "the class's truth cells with a DSM height"}, o.cells);
    visit(Field{"truth_cells", "", 0, 0, "the class's truth cells"}, o.truth_cells);
    visit(Field{"median_abs_dz_m", "m", 0, 0, "median |dZ| of its cells"}, o.median_abs_dz_m);
    visit(Field{"rmse_m", "m", 0, 0, "root mean square dZ of its cells"}, o.rmse_m);
    visit(Field{"completeness", "", 0, 0, "share of its truth cells within the threshold"}, o.completeness);
    VisibleShareFields(o, visit);
  }
};

// Which truth cells the views see, on the truth's grid (non-zero: seen): by both views of at least
// one of the run's pairs, by at least two views, and by both views of a pair with the sun on the cell
// in both (ReadVisibilityMaps; optional: empty, not scored).
struct DsmVisibility {
  ImageView<const std::uint8_t> seen_by_pair, seen_by_two, sunlit_by_pair;
};

struct DsmMetrics {
  DsmRegistration registration;
  std::int64_t truth_cells = 0, dsm_cells = 0, both_cells = 0;
  std::int64_t outlier_cells = 0;  // left out of the error statistics by outlier_sigma
  double mean_dz_m = 0, median_abs_dz_m = 0, rmse_m = 0, nmad_m = 0, z68_m = 0, z90_m = 0;
  double completeness = 0, correctness = 0;
  std::map<std::uint8_t, DsmClassScore> per_class;  // by ground-truth label, when labels are given
  bool has_labels = false;
  std::optional<VisibleShare> seen_by_pair, seen_by_two, sunlit_by_pair;  // with DsmVisibility
  double miou = 0, combined_miou = 0;                                     // NaN without labels
  std::map<std::uint8_t, double> iou, combined_iou;
  std::vector<std::vector<std::int64_t>> confusion;  // as StereoMetrics::confusion

  // `satstereo eval dsm --json` (README). Without labels the per-class keys are left out and the mIoUs
  // are null; has_labels and the confusion matrix (confusion.png) are not keys.
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"registration", "", 0, 0, "the 3D shift the DSM was registered by"}, o.registration);
    visit(Field{"truth_cells", "", 0, 0, "truth cells with a height"}, o.truth_cells);
    visit(Field{"dsm_cells", "", 0, 0, "DSM cells with a height, on the truth's grid"}, o.dsm_cells);
    visit(Field{"both_cells", "", 0, 0, "cells with both"}, o.both_cells);
    visit(Field{"outlier_cells", "", 0, 0, "left out of the error statistics by outlier_sigma"}, o.outlier_cells);
    visit(Field{"mean_dz_m", "m", 0, 0, "mean DSM - truth"}, o.mean_dz_m);
    visit(Field{"median_abs_dz_m", "m", 0, 0, "median |dZ|"}, o.median_abs_dz_m);
    visit(Field{"rmse_m", "m", 0, 0, "root mean square dZ"}, o.rmse_m);
    visit(Field{"nmad_m", "m", 0, 0, "1.4826 x the median absolute deviation of dZ"}, o.nmad_m);
    visit(Field{"z68_m", "m", 0, 0, "68th percentile of |dZ|"}, o.z68_m);
    visit(Field{"z90_m", "m", 0, 0, "90th percentile of |dZ|"}, o.z90_m);
    visit(Field{"completeness", "", 0, 0, "share of the truth cells within the threshold"}, o.completeness);
    visit(Field{"correctness", "", 0, 0, "share of the DSM's cells within the threshold"}, o.correctness);
    visit(Field{"miou", "", 0, 0, "mean IoU over the classes present (null without labels)"}, o.miou);
    visit(Field{"combined_miou", "", 0, 0, "the same with |dZ| below the threshold (null without labels)"},
          o.combined_miou);
    VisibleShareFields(o, visit);
    visit(WhenSet(Field{"per_class", "", 0, 0, "by ground-truth label code"}), o.per_class);
    visit(WhenSet(Field{"iou", "", 0, 0, "IoU by label code"}), o.iou);
    visit(WhenSet(Field{"combined_iou", "", 0, 0, "combined IoU by label code"}), o.combined_iou);
  }
};

// Scores a DSM on the truth's grid (after RegisterDsm when asked). Label images on the same grid are
// optional (both or neither), and so is the visibility (the bound's figures, overall and per class).
// Throws Error(kInvalidInput) for size mismatches or bad options; no overlap gives zero counts and NaN
// figures.
DsmMetrics EvaluateDsmOnGrid(ImageView<const float> dsm, ImageView<const float> truth, std::array<double, 2> cell_m,
                             const DsmEvalOptions& options = {}, ImageView<const std::uint8_t> labels = {},
                             ImageView<const std::uint8_t> truth_labels = {}, Image<float>* abs_error = nullptr,
                             const DsmVisibility* visibility = nullptr);

// The rasters EvaluateDsmFiles scores, on the truth's grid: the DSM reprojected (bilinear), the truth
// (NaN where it has no value, and with crop_to_dsm outside the DSM's extent), the label maps (nearest,
// 65 where none; the truth's 65 outside the crop too; both empty unless given), the grid's
// geotransform and CRS, and its cell size in metres (on the ground for a geographic grid).
struct DsmOnTruthGrid {
  Image<float> dsm, truth;
  Image<std::uint8_t> labels, truth_labels;
  std::array<double, 6> geotransform{};
  std::string crs;
  std::array<double, 2> cell_m{};
};
// Throws as EvaluateDsmFiles.
DsmOnTruthGrid ReadDsmOnTruthGrid(const std::string& dsm, const std::string& truth, const DsmEvalOptions& options,
                                  const std::string& labels = "", const std::string& truth_labels = "");

// The same from files in any CRS and resolution: the DSM (and its labels, nearest) reprojected onto
// the truth's grid with GDAL; a geographic truth grid is handled in metres on the ground.
// `abs_error` (optional): |dZ| after registration on the truth's grid; `geotransform` and `crs`
// (optional): that grid's, for writing it.
DsmMetrics EvaluateDsmFiles(const std::string& dsm, const std::string& truth, const DsmEvalOptions& options = {},
                            const std::string& labels = "", const std::string& truth_labels = "",
                            Image<float>* abs_error = nullptr, std::array<double, 6>* geotransform = nullptr,
                            std::string* crs = nullptr, const DsmVisibility* visibility = nullptr);

}  // namespace satstereo
