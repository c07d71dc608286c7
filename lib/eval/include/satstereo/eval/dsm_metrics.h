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
};

struct DsmClassScore {
  std::int64_t cells = 0;        // the class's truth cells with a DSM height
  std::int64_t truth_cells = 0;  // the class's truth cells
  double median_abs_dz_m = 0, rmse_m = 0, completeness = 0;
  VisibleShare seen_by_pair, seen_by_two, sunlit_by_pair;  // with DsmVisibility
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
  bool has_visibility = false, has_sunlit = false;
  VisibleShare seen_by_pair, seen_by_two, sunlit_by_pair;  // with DsmVisibility (sunlit: has_sunlit)
  double miou = 0, combined_miou = 0;
  std::map<std::uint8_t, double> iou, combined_iou;
  std::vector<std::vector<std::int64_t>> confusion;  // as StereoMetrics::confusion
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
