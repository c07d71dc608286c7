#include "satstereo/sgm/sgm.h"

#include <hwy/targets.h>
#include <omp.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "disparity_cleanup.h"
#include "match_engines.h"
#include "padded_image.h"
#include "satstereo/core/check.h"
#include "satstereo/core/error.h"
#include "satstereo/core/pixel_fate.h"
#include "satstereo/sgm/disparity_median.h"
#include "satstereo/sgm/sgm_kernels.h"
#include "strip_costs.h"

namespace satstereo {

namespace k = sgm_kernels;

struct MatchWorkspace::Impl {
  internal::WorkspaceThreads threads;
};
MatchWorkspace::MatchWorkspace() : impl_(std::make_unique<Impl>()) {}
MatchWorkspace::~MatchWorkspace() = default;

int MaxMatchingCost(MatchingCost cost) {
  switch (cost) {
    case MatchingCost::kCensus5x5: return 24;
    case MatchingCost::kCensus9x7: return 62;
    case MatchingCost::kAbsoluteDifference: return 63;
    case MatchingCost::kCensus9x7PlusAd: return 62 + 31;
  }
  return 62;
}

SgmOptions SgmOptions::Satellite() {
  SgmOptions o;
  o.aggregation = Aggregation::kMgm;
  o.cost = MatchingCost::kCensus5x5;
  o.median_radius = 4;
  o.uniqueness_percent = 20;
  o.strip_memory_mb = 256;
  o.search = SearchMode::kAuto;
  o.search_margin_px = 16;
  o.search_radius = 4;
  return o;
}

bool SgmOptions::Check(std::string* why) const {
  if (max_disparity < min_disparity) {
    return CheckFailed(
        why, "empty disparity range [" + std::to_string(min_disparity) + ", " + std::to_string(max_disparity) + "]");
  }
  if (std::abs(min_disparity) > 100000 || std::abs(max_disparity) > 100000) {
    return CheckFailed(why, "absurd disparity bound");
  }
  if (disparities() > 1024)
    return CheckFailed(why, "more than 1024 disparities (" + std::to_string(disparities()) + ")");
  if (paths != 4 && paths != 8 && paths != 16) {
    return CheckFailed(why, "paths must be 4, 8 or 16, not " + std::to_string(paths));
  }
  if (aggregation == Aggregation::kMgm && paths != 4 && paths != 8)
    return CheckFailed(why, "MGM runs 4 or 8 directions");
  if (p1 < 0 || p2 < p1) return CheckFailed(why, "penalties must satisfy 0 <= P1 <= P2");
  if (MaxMatchingCost(cost) + p2 > 255) {
    return CheckFailed(why, "P2 = " + std::to_string(p2) + " too large for 8-bit path costs (max cost " +
                                std::to_string(MaxMatchingCost(cost)) + " + P2 must be <= 255)");
  }
  return CheckFieldRanges(*this, why);
}

std::string MatchSummary::BriefReport() const {
  char text[320];
  const double total = static_cast<double>(width) * height;
  char search[96] = "";
  if (pyramid_levels > 0 || searched_cells < static_cast<std::int64_t>(total) * disparities) {
    std::snprintf(search, sizeof(search), " (%.1f searched a pixel, %d coarser levels)",
                  static_cast<double>(searched_cells) / std::max(total, 1.0), pyramid_levels);
  }
  std::snprintf(
      text, sizeof(text),
      "%dx%d, %d disparities%s: %.1f%% valid (LR rejected %.1f%%, not unique %.1f%%, at the range's ends %.1f%%, "
      "speckles %.1f%%), "
      "%.3f s, %s",
      width, height, disparities, search, 100.0 * valid_pixels / std::max(total, 1.0),
      100.0 * lr_rejected / std::max(total, 1.0), 100.0 * uniqueness_rejected / std::max(total, 1.0),
      100.0 * range_end_rejected / std::max(total, 1.0), 100.0 * speckle_rejected / std::max(total, 1.0), seconds,
      simd_target.c_str());
  return text;
}

namespace {

void CheckMatchInputs(ImageView<const std::uint16_t> left, ImageView<const std::uint16_t> right,
                      const SgmOptions& options, ImageView<const std::uint8_t> left_valid,
                      ImageView<const std::uint8_t> right_valid, const SemanticPrior* prior) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "stereo matching: " + why);
  if (left.empty() || right.empty()) throw Error(ErrorCategory::kInvalidInput, "stereo matching: empty image");
  if (left.width != right.width || left.height != right.height) {
    throw Error(ErrorCategory::kInvalidInput, "stereo matching: left " + std::to_string(left.width) + "x" +
                                                  std::to_string(left.height) + " and right " +
                                                  std::to_string(right.width) + "x" + std::to_string(right.height) +
                                                  " differ in size (rectified pairs have one size)");
  }
  auto check_mask = [&](ImageView<const std::uint8_t> mask, const char* name) {
    if (!mask.empty() && (mask.width != left.width || mask.height != left.height)) {
      throw Error(ErrorCategory::kInvalidInput, std::string("stereo matching: ") + name + " mask size differs");
    }
  };
  check_mask(left_valid, "left");
  check_mask(right_valid, "right");
  if (prior != nullptr) {
    if (prior->labels.width != left.width || prior->labels.height != left.height) {
      throw Error(ErrorCategory::kInvalidInput, "stereo matching: the label image is not the left image's size");
    }
    if (prior->boundary_p2 > options.p2) {
      throw Error(ErrorCategory::kInvalidInput, "stereo matching: boundary_p2 above P2 would stiffen boundaries");
    }
  }
}

// Water is unmeasurable: it joins the left mask (into *with_water), so it is neither matched nor
// filled. Returns its pixels.
std::int64_t MaskWater(const SemanticPrior& prior, ImageView<const std::uint8_t> left_valid, int width, int height,
                       Image<std::uint8_t>* with_water) {
  *with_water = Image<std::uint8_t>(width, height, 1);
  std::int64_t water_pixels = 0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const std::uint8_t label = prior.labels(x, y);
      const bool water =
          std::find(prior.water_labels.begin(), prior.water_labels.end(), label) != prior.water_labels.end();
      water_pixels += water;
      with_water->view()(x, y) = (left_valid.empty() || left_valid(x, y) != 0) && !water;
    }
  }
  return water_pixels;
}

// The highest bit set in either image.
int BitDepthOf(ImageView<const std::uint16_t> left, ImageView<const std::uint16_t> right) {
  std::uint16_t all = 0;
  for (auto view : {left, right}) {
    for (int y = 0; y < view.height; ++y) {
      for (int x = 0; x < view.width; ++x) all |= view(x, y);
    }
  }
  return std::max(1, static_cast<int>(std::bit_width(all)));
}

// After the matcher: the intensity refinement, speckles, the median, hole filling, each pixel's
// fate and the counts.
void PostProcess(ImageView<const std::uint16_t> left, ImageView<const std::uint16_t> right,
                 ImageView<const std::uint8_t> left_valid, const SgmOptions& options, DisparityMaps* out) {
  DisparityMaps& maps = *out;
  MatchSummary& summary = maps.summary;
  if (options.refine_radius > 0) {
    SubpixelRefinementOptions refine;
    refine.radius = options.refine_radius;
    summary.refined_pixels = RefineSubpixel(left, right, refine, maps.left.view());
  }
  // The disparities a step removed: their fate is that step's.
  const auto mark_removed = [&maps](PixelFate step) {
    for (int y = 0; y < maps.left.height(); ++y) {
      const float* d = maps.left.view().row(y);
      std::uint8_t* f = maps.fate.view().row(y);
      for (int x = 0; x < maps.left.width(); ++x) {
        if (f[x] == static_cast<std::uint8_t>(PixelFate::kMatched) && !std::isfinite(d[x])) {
          f[x] = static_cast<std::uint8_t>(step);
        }
      }
    }
  };
  if (options.speckle_max_size > 0) {
    summary.speckle_rejected = internal::RemoveSpeckles(options.speckle_max_size, options.speckle_max_difference_px,
                                                        &maps.left, &maps.confidence);
    mark_removed(PixelFate::kSpeckle);
  }
  if (options.median_radius > 0) {
    summary.median_changed = MedianFilterDisparity(maps.left.view(), options.median_radius);
    mark_removed(PixelFate::kMedian);
  }
  if (options.fill)
    summary.filled_pixels =
        internal::FillHoles(left_valid, options.fill_background_is_smaller, &maps.left, &maps.confidence);
  for (int y = 0; y < maps.left.height(); ++y) {
    const float* d = maps.left.view().row(y);
    std::uint8_t* f = maps.fate.view().row(y);
    for (int x = 0; x < maps.left.width(); ++x) {
      if (std::isfinite(d[x])) f[x] = static_cast<std::uint8_t>(PixelFate::kMatched);  // filled ones too
      summary.valid_pixels += std::isfinite(d[x]) ? 1 : 0;
      if (!left_valid.empty() && left_valid(x, y) == 0) ++summary.masked_pixels;
    }
  }
}

// MatchStereo, over `ranges` when given.
DisparityMaps Match(ImageView<const std::uint16_t> left, ImageView<const std::uint16_t> right,
                    const SgmOptions& options, ImageView<const std::uint8_t> left_valid,
                    ImageView<const std::uint8_t> right_valid, const Progress& progress, MatchWorkspace* workspace,
                    const SemanticPrior* prior, const DisparitySearchRanges* ranges) {
  const auto start = std::chrono::steady_clock::now();
  MatchWorkspace local;
  MatchWorkspace::Impl& ws = (workspace != nullptr ? workspace : &local)->impl();
  while (static_cast<int>(ws.threads.size()) < omp_get_max_threads()) {
    ws.threads.push_back(std::make_unique<internal::ThreadBuffers>());
  }
  CheckMatchInputs(left, right, options, left_valid, right_valid, prior);
  Image<std::uint8_t> valid_with_water;
  std::int64_t water_pixels = 0;
  if (prior != nullptr && prior->water_invalid && !prior->water_labels.empty()) {
    water_pixels = MaskWater(*prior, left_valid, left.width, left.height, &valid_with_water);
    left_valid = valid_with_water.view();
  }

  const int width = left.width, height = left.height;
  const k::CensusShape shape = internal::ShapeOf(options.cost);
  const int bit_depth = options.bit_depth != 0 ? options.bit_depth : BitDepthOf(left, right);
  const internal::PaddedImage left_padded = internal::Pad(left, shape.width / 2 + 1, shape.height / 2);
  const internal::PaddedImage right_padded = internal::Pad(right, shape.width / 2 + 1, shape.height / 2);
  const k::KernelSet kernels = options.use_reference_kernels ? k::ReferenceKernels() : k::SimdKernels();

  DisparityMaps maps;
  maps.left.Reset(width, height);
  maps.right.Reset(width, height);
  maps.confidence.Reset(width, height);
  maps.fate.Reset(width, height);
  internal::MatchInputs in;
  in.left = left;
  in.right = right;
  in.left_padded = &left_padded;
  in.right_padded = &right_padded;
  in.left_valid = left_valid;
  in.right_valid = right_valid;
  in.prior = prior;
  in.bit_depth = bit_depth;
  in.kernels = &kernels;
  if (ranges != nullptr) {
    internal::MatchOverRanges(in, *ranges, options, progress, ws.threads, &maps);
  } else if (options.coarse_to_fine()) {
    internal::MatchCoarseToFine(in, options, progress, ws.threads, &maps);
  } else {
    internal::MatchFullVolume(in, options, progress, ws.threads, &maps);
  }

  MatchSummary& summary = maps.summary;
  summary.width = width;
  summary.height = height;
  summary.disparities = options.disparities();
  summary.water_pixels = water_pixels;
  const auto post_start = std::chrono::steady_clock::now();
  PostProcess(left, right, left_valid, options, &maps);
  summary.seconds_post = std::chrono::duration<double>(std::chrono::steady_clock::now() - post_start).count();
  summary.simd_target =
      options.use_reference_kernels ? "reference" : hwy::TargetName(hwy::SupportedAndGeneratedTargets().front());
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  progress.Report(1.0, "matching");
  return maps;
}

}  // namespace

DisparityMaps MatchStereo(ImageView<const std::uint16_t> left, ImageView<const std::uint16_t> right,
                          const SgmOptions& options, ImageView<const std::uint8_t> left_valid,
                          ImageView<const std::uint8_t> right_valid, const Progress& progress,
                          MatchWorkspace* workspace, const SemanticPrior* prior) {
  return Match(left, right, options, left_valid, right_valid, progress, workspace, prior, nullptr);
}

DisparityMaps MatchStereoOverRanges(ImageView<const std::uint16_t> left, ImageView<const std::uint16_t> right,
                                    const DisparitySearchRanges& ranges, const SgmOptions& options,
                                    ImageView<const std::uint8_t> left_valid, ImageView<const std::uint8_t> right_valid,
                                    const Progress& progress, MatchWorkspace* workspace, const SemanticPrior* prior) {
  if (ranges.width != left.width || ranges.height != left.height ||
      ranges.lo.size() != static_cast<std::size_t>(ranges.width) * ranges.height ||
      ranges.count.size() != ranges.lo.size()) {
    throw Error(ErrorCategory::kInvalidInput, "stereo matching: the search ranges are not the left image's size");
  }
  SgmOptions o = options;
  o.min_disparity = ranges.min_disparity;
  o.max_disparity = ranges.max_disparity;
  for (std::size_t i = 0; i < ranges.lo.size(); ++i) {
    if (ranges.count[i] > 0 &&
        (ranges.lo[i] < ranges.min_disparity || ranges.lo[i] + ranges.count[i] - 1 > ranges.max_disparity)) {
      throw Error(ErrorCategory::kInvalidInput, "stereo matching: the search range of pixel (" +
                                                    std::to_string(i % ranges.width) + ", " +
                                                    std::to_string(i / ranges.width) + ") leaves [min, max]");
    }
  }
  return Match(left, right, o, left_valid, right_valid, progress, workspace, prior, &ranges);
}

DisparityMaps MatchStereo(ImageView<const std::uint8_t> left, ImageView<const std::uint8_t> right,
                          const SgmOptions& options, ImageView<const std::uint8_t> left_valid,
                          ImageView<const std::uint8_t> right_valid, const Progress& progress,
                          MatchWorkspace* workspace, const SemanticPrior* prior) {
  // Widening to 16 bits is exact: the census compares the same values.
  auto widen = [](ImageView<const std::uint8_t> image) {
    Image<std::uint16_t> wide(std::max(image.width, 0), std::max(image.height, 0));
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) wide.view()(x, y) = image(x, y);
    }
    return wide;
  };
  if (left.empty() || right.empty()) throw Error(ErrorCategory::kInvalidInput, "stereo matching: empty image");
  const Image<std::uint16_t> l = widen(left), r = widen(right);
  return MatchStereo(l.view(), r.view(), options, left_valid, right_valid, progress, workspace, prior);
}

}  // namespace satstereo
