#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/core/non_copyable.h"
#include "satstereo/core/progress.h"
#include "satstereo/core/schema.h"
#include "satstereo/sgm/search_ranges.h"
#include "satstereo/sgm/subpixel_refinement.h"

namespace satstereo {

enum class MatchingCost {
  kCensus5x5,           // 24-bit census, Hamming distance (0 - 24)
  kCensus9x7,           // 62-bit census, Hamming distance (0 - 62)
  kAbsoluteDifference,  // |left - right| scaled to the bit depth: min(63, AD >> (bits - 6)) (0 - 63)
  kCensus9x7PlusAd,     // 9x7 census + min(31, AD >> (bits - 5)) (0 - 93): census robustness, AD precision
};
template <>
struct EnumNames<MatchingCost> {
  static constexpr EnumEntry<MatchingCost> kValues[] = {{MatchingCost::kCensus5x5, "census5x5"},
                                                        {MatchingCost::kCensus9x7, "census9x7"},
                                                        {MatchingCost::kAbsoluteDifference, "ad"},
                                                        {MatchingCost::kCensus9x7PlusAd, "census9x7+ad"}};
};

enum class Aggregation {
  kSgm,  // semi-global matching, Hirschmüller 2008: independent 1-D paths
  kMgm,  // more global matching, Facciolo et al. 2015: each direction averages two neighbours
};
template <>
struct EnumNames<Aggregation> {
  static constexpr EnumEntry<Aggregation> kValues[] = {{Aggregation::kSgm, "sgm"}, {Aggregation::kMgm, "mgm"}};
};

enum class SubpixelMethod {
  kNone,
  kParabola,     // fit of a parabola through the best cost and its two neighbours
  kEquiangular,  // symmetric V through the same three costs (better for census-like costs)
};
template <>
struct EnumNames<SubpixelMethod> {
  static constexpr EnumEntry<SubpixelMethod> kValues[] = {{SubpixelMethod::kNone, "none"},
                                                          {SubpixelMethod::kParabola, "parabola"},
                                                          {SubpixelMethod::kEquiangular, "equiangular"}};
};

enum class SearchMode {
  kFull,          // every pixel over [min_disparity, max_disparity]
  kCoarseToFine,  // an image pyramid; each finer level over the ranges the level above found (tSGM)
  kAuto,          // coarse to fine when the range is wider than coarse_to_fine_above, else full
};
template <>
struct EnumNames<SearchMode> {
  static constexpr EnumEntry<SearchMode> kValues[] = {
      {SearchMode::kFull, "full"}, {SearchMode::kCoarseToFine, "coarse_to_fine"}, {SearchMode::kAuto, "auto"}};
};

// Semi-global matching of a rectified pair: disparity d maps left pixel (x, y) to right pixel
// (x - d, y). Each field's meaning, unit and range are in Fields(); Check() validates them and
// MatchStereo throws Error(kInvalidInput) naming the first bad one.
struct SgmOptions {
  int min_disparity = 0, max_disparity = 63;
  SearchMode search = SearchMode::kFull;
  int pyramid_levels = 0, search_radius = 2, search_margin_px = 4;
  int coarse_to_fine_above = 256;
  MatchingCost cost = MatchingCost::kCensus9x7;
  int bit_depth = 0;
  Aggregation aggregation = Aggregation::kSgm;
  int paths = 8, p1 = 8, p2 = 48;
  double p2_gamma = 0.0;
  SubpixelMethod subpixel = SubpixelMethod::kEquiangular;
  int refine_radius = 0;
  double lr_max_difference_px = 1.0;
  int uniqueness_percent = 5;
  bool reject_range_ends = true;
  int speckle_max_size = 100;
  double speckle_max_difference_px = 1.0;
  int median_radius = 0;
  bool fill = false, fill_background_is_smaller = true;
  int tile_rows = 256, tile_overlap_rows = 32;
  int memory_budget_mb = 0, strip_memory_mb = 0;
  bool use_reference_kernels = false;

  bool Check(std::string* why) const;
  int disparities() const { return max_disparity - min_disparity + 1; }
  // Whether MatchStereo searches coarse to fine (search, and for auto the range's width).
  bool coarse_to_fine() const {
    return search == SearchMode::kCoarseToFine || (search == SearchMode::kAuto && disparities() > coarse_to_fine_above);
  }

  // The settings of satstereo's satellite pipeline (`satstereo dsm`): MGM on a 5 x 5 census, a 9 x 9
  // median of the disparities, 20 % uniqueness, strips of at most 256 MiB, coarse to fine above 256
  // disparities with a margin of 16 px over a radius of 4. docs/tuning.md has the measurements that
  // chose them.
  static SgmOptions Satellite();

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"min_disparity", "px", -100000, 100000, "smallest disparity searched; may be negative"},
          o.min_disparity);
    visit(Field{"max_disparity", "px", -100000, 100000, "largest disparity searched, inclusive (at most 1024 in all)"},
          o.max_disparity);
    visit(Field{"search", "", 0, 0,
                "full (every pixel over the whole range), coarse_to_fine (an image pyramid: the coarsest level "
                "over the whole range, each finer level per pixel over what the level above found around it, plus "
                "the margin; Rothermel et al. 2012) or auto (coarse_to_fine for ranges wider than "
                "coarse_to_fine_above, full below)"},
          o.search);
    visit(Field{"coarse_to_fine_above", "", 1, 1024,
                "auto: ranges of more disparities than this are searched coarse to fine"},
          o.coarse_to_fine_above);
    visit(Field{"pyramid_levels", "", 0, 6,
                "coarse_to_fine: the levels above full resolution, each half the one below; 0: halve while the "
                "coarsest range stays above 32 disparities and its smaller side at least 48 px"},
          o.pyramid_levels);
    visit(Field{"search_radius", "px", 0, 8,
                "coarse_to_fine: the neighbourhood of the level above, (2 r + 1)^2 of its pixels, whose smallest and "
                "largest disparities bound a pixel's range"},
          o.search_radius);
    visit(Field{"search_margin_px", "px", 0, 64,
                "coarse_to_fine: added on both sides of each pixel's range, in the pixels of its level"},
          o.search_margin_px);
    visit(Field{"cost", "", 0, 0,
                "matching cost: census5x5 (24 bits), census9x7 (62 bits), ad (absolute difference scaled to the "
                "bit depth, 0 - 63) or census9x7+ad (the two summed, 0 - 93)"},
          o.cost);
    visit(
        Field{"bit_depth", "bits", 0, 16, "significant bits of the pixels, for the AD scaling; 0: the highest bit set"},
        o.bit_depth);
    visit(Field{"method", "", 0, 0,
                "aggregation: sgm (Hirschmüller 2008, independent 1-D paths) or mgm (Facciolo et al. 2015, each "
                "direction averages two neighbours)"},
          o.aggregation);
    visit(Field{"paths", "", 4, 16,
                "directions: SGM 4 (horizontal and vertical), 8 (and diagonals) or 16 (and the (2, 1) / (1, 2) "
                "directions); MGM 4 or 8"},
          o.paths);
    visit(Field{"p1", "cost", 0, 255, "penalty of a one-pixel disparity change"}, o.p1);
    visit(Field{"p2", "cost", 0, 255,
                "penalty of a larger jump, at least P1; path costs are 8-bit, so the cost's maximum + P2 <= 255"},
          o.p2);
    visit(Field{"p2_gamma", "grey levels", 0, kUnbounded,
                "intensity-adaptive P2 (Hirschmüller 2008): P2 / (1 + |I(p) - I(p - r)| / gamma), at least P1, so "
                "that jumps are cheaper across intensity edges; 0: constant P2"},
          o.p2_gamma);
    visit(Field{"subpixel", "", 0, 0,
                "none, parabola (through the best cost and its two neighbours) or equiangular (a symmetric V "
                "through them, better for census costs)"},
          o.subpixel);
    visit(Field{"refine_radius", "px", 0, 15,
                "then refine on the intensities (subpixel_refinement.h) over a (2 r + 1)^2 window; 0: off", "refine"},
          o.refine_radius);
    visit(Field{"lr_max_difference_px", "px", -kUnbounded, kUnbounded,
                "left-right check: a left disparity is kept when the right image's winner at x - d agrees within "
                "this; negative: no check",
                "lr-threshold"},
          o.lr_max_difference_px);
    visit(
        Field{"uniqueness_percent", "%", 0, 100,
              "the winner must beat every disparity outside its +-1 neighbourhood by this much; 0: off", "uniqueness"},
        o.uniqueness_percent);
    visit(Field{"reject_range_ends", "", 0, 0,
                "a winner at the first or last disparity of a range of more than two is invalid (the cost was "
                "still falling: the minimum may lie outside the range)",
                "!keep-range-ends"},
          o.reject_range_ends);
    visit(Field{"speckle_max_size", "px", 0, kUnbounded,
                "speckle removal (cv::filterSpeckles): connected regions of at most this many pixels are removed; "
                "0: off",
                "speckle-size"},
          o.speckle_max_size);
    visit(Field{"speckle_max_difference_px", "px", 0, kUnbounded,
                "the disparity step between neighbours inside one speckle region", "speckle-range"},
          o.speckle_max_difference_px);
    visit(Field{"median_radius", "px", 0, 15,
                "median filter of the valid disparities over a (2 r + 1)^2 window (disparity_median.h); 0: off",
                "median"},
          o.median_radius);
    visit(Field{"fill", "", 0, 0,
                "hole filling (Hirschmüller 2008): each invalid run of a row takes the lower (background) of the "
                "valid disparities at its ends; filled pixels get confidence -1, masked ones stay invalid"},
          o.fill);
    visit(Field{"fill_background_is_smaller", "", 0, 0,
                "for fill: the background is the smaller disparity (x_right = x_left - d with the right camera to "
                "the right, as Middlebury), else the larger",
                "!fill-larger"},
          o.fill_background_is_smaller);
    visit(Field{"tile_rows", "rows", 8, kUnbounded,
                "output rows per strip; the strips do not depend on the thread count, so neither does the result"},
          o.tile_rows);
    visit(Field{"tile_overlap_rows", "rows", 0, kUnbounded,
                "extra rows above and below each strip, so that the vertical paths start away from its boundary"},
          o.tile_overlap_rows);
    visit(Field{"memory_budget_mb", "MiB", 0, kUnbounded,
                "scratch memory limit (about 3 bytes per padded disparity plus 24 per pixel of each strip running): "
                "strips get shorter, then fewer run at once; Error(kOutOfMemoryBudget) below 8 rows; 0: none",
                "memory-budget"},
          o.memory_budget_mb);
    visit(Field{"strip_memory_mb", "MiB", 0, kUnbounded,
                "the most one strip may use: a wider image or range is matched in shorter strips, the same on any "
                "thread count; 0: no limit"},
          o.strip_memory_mb);
    visit(Field{"use_reference_kernels", "", 0, 0,
                "the scalar reference kernels instead of the SIMD ones (the same bits; tests and benchmarks)"},
          o.use_reference_kernels);
  }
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
  std::int64_t searched_cells = 0;       // disparities evaluated at every level, the matcher's work
  int pyramid_levels = 0;                // coarser levels matched first (coarse_to_fine)
  double seconds = 0.0;                  // wall time of the whole match
  // Time per stage summed over the strips (thread-seconds): census and costs, forward sweep, backward
  // sweep with the winners; then the wall time after the strips (refinement, speckles, filling).
  double thread_seconds_costs = 0.0, thread_seconds_forward = 0.0, thread_seconds_backward = 0.0;
  double seconds_post = 0.0;
  std::string simd_target;  // Highway target used ("AVX3", ...; "reference")
  std::string BriefReport() const;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"width", "px", 0, 0, "the left image's"}, o.width);
    visit(Field{"height", "px", 0, 0, "the left image's"}, o.height);
    visit(Field{"disparities", "", 0, 0, "the range's size"}, o.disparities);
    visit(Field{"valid_pixels", "px", 0, 0, "finite left disparities the matcher gave"}, o.valid_pixels);
    visit(Field{"masked_pixels", "px", 0, 0, "invalid in the left mask"}, o.masked_pixels);
    visit(Field{"lr_rejected", "px", 0, 0, "failed the left-right check"}, o.lr_rejected);
    visit(Field{"uniqueness_rejected", "px", 0, 0, "failed the uniqueness test"}, o.uniqueness_rejected);
    visit(Field{"range_end_rejected", "px", 0, 0, "won at the first or last disparity"}, o.range_end_rejected);
    visit(Field{"speckle_rejected", "px", 0, 0, "removed as speckles"}, o.speckle_rejected);
    visit(Field{"filled_pixels", "px", 0, 0, "given a disparity by hole filling"}, o.filled_pixels);
    visit(Field{"refined_pixels", "px", 0, 0, "moved by the intensity refinement"}, o.refined_pixels);
    visit(Field{"median_changed", "px", 0, 0, "changed by the median filter"}, o.median_changed);
    visit(Field{"water_pixels", "px", 0, 0, "made invalid by the semantic prior"}, o.water_pixels);
    visit(Field{"searched_cells", "", 0, 0, "disparities evaluated at every level"}, o.searched_cells);
    visit(Field{"pyramid_levels", "", 0, 0, "coarser levels matched first"}, o.pyramid_levels);
    visit(Field{"seconds", "s", 0, 0, "wall time of the whole match"}, o.seconds);
    visit(Field{"thread_seconds_costs", "s", 0, 0, "census and costs, summed over the strips"}, o.thread_seconds_costs);
    visit(Field{"thread_seconds_forward", "s", 0, 0, "the forward sweep"}, o.thread_seconds_forward);
    visit(Field{"thread_seconds_backward", "s", 0, 0, "the backward sweep with the winners"},
          o.thread_seconds_backward);
    visit(Field{"seconds_post", "s", 0, 0, "after the strips: refinement, speckles, filling"}, o.seconds_post);
    visit(Field{"simd_target", "", 0, 0, "the Highway target used"}, o.simd_target);
  }
};

struct DisparityMaps {
  Image<float> left;   // left disparity, NaN where invalid
  Image<float> right;  // right disparity (integer), from the same aggregated costs; NaN where none
  // (second best - best) / second best of the aggregated costs in [0, 1]; 0 where invalid, -1 where
  // the disparity was filled.
  Image<float> confidence;
  // PixelFate of each left pixel: kMatched where `left` holds a disparity, else which step left it
  // without one (the matcher's fates, kNotMatched to kMedian).
  Image<std::uint8_t> fate;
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
class MatchWorkspace : NonCopyable {
 public:
  MatchWorkspace();
  ~MatchWorkspace();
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

// As MatchStereo, each pixel over its own range (a DEM's or an earlier match's; search_ranges.h):
// `ranges` replaces options.search and the options' disparity bounds, and is the left image's size.
DisparityMaps MatchStereoOverRanges(ImageView<const std::uint16_t> left, ImageView<const std::uint16_t> right,
                                    const DisparitySearchRanges& ranges, const SgmOptions& options,
                                    ImageView<const std::uint8_t> left_valid = {},
                                    ImageView<const std::uint8_t> right_valid = {}, const Progress& progress = {},
                                    MatchWorkspace* workspace = nullptr, const SemanticPrior* prior = nullptr);

// The maximum matching cost of a census window (its number of bits).
int MaxMatchingCost(MatchingCost cost);

}  // namespace satstereo
