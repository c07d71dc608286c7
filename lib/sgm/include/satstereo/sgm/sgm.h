#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/core/progress.h"
#include "satstereo/sgm/subpixel_refinement.h"

namespace satstereo {

enum class MatchingCost {
  kCensus5x5,           // 24-bit census, Hamming distance (0 - 24)
  kCensus9x7,           // 62-bit census, Hamming distance (0 - 62)
  kAbsoluteDifference,  // |left - right| scaled to the bit depth: min(63, AD >> (bits - 6)) (0 - 63)
  kCensus9x7PlusAd,     // 9x7 census + min(31, AD >> (bits - 5)) (0 - 93): census robustness, AD precision
};

enum class Aggregation {
  kSgm,  // semi-global matching, Hirschmüller 2008: independent 1-D paths
  kMgm,  // more global matching, Facciolo et al. 2015: each direction averages two neighbours
};

enum class SubpixelMethod {
  kNone,
  kParabola,     // fit of a parabola through the best cost and its two neighbours
  kEquiangular,  // symmetric V through the same three costs (better for census-like costs)
};

// Semi-global matching of a rectified pair: disparity d maps left pixel (x, y) to right pixel
// (x - d, y). Options are validated by Check(); MatchStereo throws Error(kInvalidInput) naming the
// first bad one.
struct SgmOptions {
  int min_disparity = 0;   // may be negative: satellite pairs are bidirectional
  int max_disparity = 63;  // inclusive
  MatchingCost cost = MatchingCost::kCensus9x7;
  // Significant bits of the pixels, for the AD scaling; 0: the highest bit set in either image.
  int bit_depth = 0;
  Aggregation aggregation = Aggregation::kSgm;
  // SGM: 4 (horizontal and vertical), 8 (and diagonals) or 16 (and the (2, 1) / (1, 2) directions)
  // paths. MGM: 4 directions (each from one side, averaging the neighbour on that side and the one a
  // quarter-turn from it) or 8 (and the diagonals, two of them swept by columns).
  int paths = 8;
  // Smoothness penalties in cost units: P1 for a one-pixel disparity change, P2 for a larger jump.
  // Path costs are 8-bit and exact while max cost + P2 <= 255 (max cost 62 for 9x7, 24 for 5x5).
  int p1 = 8;
  int p2 = 48;
  // Intensity-adaptive P2 (Hirschmüller 2008): P2 / (1 + |I(p) - I(p - r)| / gamma), at least P1, so
  // that disparity jumps are cheaper across intensity edges. gamma in grey levels of the image's
  // native range; 0 keeps P2 constant.
  double p2_gamma = 0.0;
  SubpixelMethod subpixel = SubpixelMethod::kEquiangular;
  // Then refine on the intensities (subpixel_refinement.h) over a (2 r + 1)^2 window; 0: off. Census
  // costs lock disparities onto integers; this removes most of it (Pandora2D shifts: 0.17 -> 0.03 px).
  int refine_radius = 0;
  // Left-right consistency: a left disparity is kept when the right image's winner at x - d agrees
  // within this many pixels (integer disparities). Negative: no check.
  double lr_max_difference_px = 1.0;
  // Uniqueness: the winner must beat every disparity outside its +-1 neighbourhood by this percentage.
  int uniqueness_percent = 5;
  // A winner at the first or the last disparity of the range (more than two) is invalid: the cost
  // was still falling there, so the minimum may lie outside the range (a range too narrow for the
  // scene, or a pixel whose candidates are all masked).
  bool reject_range_ends = true;
  // Speckle removal (cv::filterSpeckles): connected regions of at most speckle_max_size pixels whose
  // disparities differ by at most speckle_max_difference_px from a neighbour are removed. 0: off.
  int speckle_max_size = 100;
  double speckle_max_difference_px = 1.0;
  // Then a median filter of the valid disparities over a (2 r + 1)^2 window (disparity_median.h); 0: off.
  int median_radius = 0;
  // Hole filling (Hirschmüller 2008): each invalid run of a row takes the lower (background) of the
  // valid disparities at its two ends; filled pixels get confidence -1. Masked pixels stay invalid.
  bool fill = false;
  // Which end of a hole is the background: the smaller disparity (true: x_right = x_left - d with the
  // right camera to the right, as in Middlebury) or the larger one (mirrored geometry; for satellite
  // pairs, the sign of the height / disparity relation decides).
  bool fill_background_is_smaller = true;
  // Work is split into strips of tile_rows output rows, each computed with tile_overlap_rows extra
  // rows above and below so that the vertical paths start away from the strip boundary. The strips do
  // not depend on the number of threads: results are identical for any thread count.
  int tile_rows = 256;
  int tile_overlap_rows = 32;
  // Scratch memory limit in MiB (0: none). Memory per pixel of a strip (with its overlap rows):
  // about 3 bytes per padded disparity (cost 1, path sum 2; disparities padded to a multiple of 64)
  // plus 24, per strip running at once. The budget shortens the strips if one does not fit, then
  // runs fewer at once; Error(kOutOfMemoryBudget) when even 8 rows do not fit.
  int memory_budget_mb = 0;
  // The most one strip may use, in MiB (0: no limit): a wider image or range is matched in shorter
  // strips, so that the memory of a match does not grow with its crop. Unlike a budget split over
  // threads, it gives the same strips, and so the same result, on any thread count.
  int strip_memory_mb = 0;
  // The scalar reference kernels instead of the SIMD ones (tests and benchmarks; same bits).
  bool use_reference_kernels = false;
  bool Check(std::string* why) const;
  int disparities() const { return max_disparity - min_disparity + 1; }
};

struct MatchSummary {
  int width = 0, height = 0, disparities = 0;
  std::int64_t valid_pixels = 0;         // finite left disparities in the output
  std::int64_t masked_pixels = 0;        // invalid in the left mask
  std::int64_t lr_rejected = 0;          // failed the left-right check, or no valid right pixel there
  std::int64_t uniqueness_rejected = 0;  // failed the uniqueness test
  std::int64_t range_end_rejected = 0;   // won at the first or last disparity (reject_range_ends)
  std::int64_t speckle_rejected = 0;     // removed as speckles
  std::int64_t filled_pixels = 0;        // given a disparity by hole filling
  std::int64_t refined_pixels = 0;       // moved by the intensity refinement
  std::int64_t median_changed = 0;       // changed by the median filter
  std::int64_t water_pixels = 0;         // made invalid by the semantic prior
  double seconds = 0.0;                  // wall time of the whole match
  // Time per stage summed over the strips (thread-seconds): census and costs, forward sweep, backward
  // sweep with the winners; then the wall time after the strips (refinement, speckles, filling).
  double thread_seconds_costs = 0.0, thread_seconds_forward = 0.0, thread_seconds_backward = 0.0;
  double seconds_post = 0.0;
  std::string simd_target;  // Highway target used ("AVX3", ...; "reference")
  std::string BriefReport() const;
};

struct DisparityMaps {
  Image<float> left;   // left disparity, NaN where invalid
  Image<float> right;  // right disparity (integer), from the same aggregated costs; NaN where none
  // (second best - best) / second best of the aggregated costs in [0, 1]; 0 where invalid, -1 where
  // the disparity was filled.
  Image<float> confidence;
  MatchSummary summary;
};

// Semantic labels of the left image as a matching prior (US3D / DFC2019 codes: 2 ground, 5 trees,
// 6 building, 9 water, 17 elevated road or bridge, 65 unlabelled).
// - Water is unmeasurable (specular, moving, textureless): its pixels come out invalid, are not
//   filled, and are counted in MatchSummary::water_pixels.
// - A pixel's census cost counts only the neighbours with its own label (mask_census): near a roof
//   edge the ground pixels no longer see the roof's texture, the main cause of edge fattening.
// - Disparity jumps are expected at label boundaries and not inside one object: a path step between
//   two different labels uses boundary_p2 (default P1 + 1) instead of P2, inside one label P2 stays.
struct SemanticPrior {
  ImageView<const std::uint8_t> labels;  // same size as the left image
  bool water_invalid = true;
  std::vector<std::uint8_t> water_labels = {9};
  bool mask_census = true;
  bool relax_across_boundaries = true;
  int boundary_p2 = -1;  // < 0: P1 + 1
};

// Scratch memory of the matcher (the cost and path-sum volumes of a strip, per thread: about
// 3 * padded disparities bytes per pixel of a strip with its overlap). Keeping one across calls saves
// the allocation and the kernel's zeroing of fresh pages, a large share of a match otherwise.
// Not thread-safe: one workspace per concurrent MatchStereo call.
class MatchWorkspace {
 public:
  MatchWorkspace();
  ~MatchWorkspace();
  MatchWorkspace(const MatchWorkspace&) = delete;
  MatchWorkspace& operator=(const MatchWorkspace&) = delete;
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Census + SGM + winner-take-all, subpixel, left-right check, uniqueness and speckle removal.
// `left_valid` / `right_valid` (optional, non-zero = valid) mark pixels without data: masked left
// pixels get NaN, masked right pixels are never matched. Images of 8 or 16 bits, compared at their
// native depth. The two images must have the same size.
DisparityMaps MatchStereo(ImageView<const std::uint16_t> left, ImageView<const std::uint16_t> right,
                          const SgmOptions& options, ImageView<const std::uint8_t> left_valid = {},
                          ImageView<const std::uint8_t> right_valid = {}, const Progress& progress = {},
                          MatchWorkspace* workspace = nullptr, const SemanticPrior* prior = nullptr);
DisparityMaps MatchStereo(ImageView<const std::uint8_t> left, ImageView<const std::uint8_t> right,
                          const SgmOptions& options, ImageView<const std::uint8_t> left_valid = {},
                          ImageView<const std::uint8_t> right_valid = {}, const Progress& progress = {},
                          MatchWorkspace* workspace = nullptr, const SemanticPrior* prior = nullptr);

// The maximum matching cost of a census window (its number of bits).
int MaxMatchingCost(MatchingCost cost);

// The cost's name on the command line and in configurations: "census5x5", "census9x7", "ad",
// "census9x7+ad". MatchingCostFromName returns false for any other name.
bool MatchingCostFromName(const std::string& name, MatchingCost* cost);

}  // namespace satstereo
