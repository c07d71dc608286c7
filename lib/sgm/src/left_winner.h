#pragma once

// The checks a left pixel's winner passes before it becomes a disparity, shared by both matchers:
// the right pixel it lands on, the ends of the range, uniqueness, the left-right check, then the
// subpixel offset and the confidence.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "satstereo/core/pixel_fate.h"
#include "satstereo/sgm/sgm.h"
#include "satstereo/sgm/sgm_kernels.h"

namespace satstereo::internal {

// Subpixel offset in [-0.5, 0.5] from the costs at best - 1, best, best + 1.
inline double SubpixelOffset(SubpixelMethod method, double before, double at, double after) {
  if (method == SubpixelMethod::kParabola) {
    const double curvature = before - 2.0 * at + after;
    return curvature > 0.0 ? std::clamp((before - after) / (2.0 * curvature), -0.5, 0.5) : 0.0;
  }
  const double slope = std::max(before, after) - at;
  return slope > 0.0 ? std::clamp((before - after) / (2.0 * slope), -0.5, 0.5) : 0.0;
}

enum class WinnerCheck { kAccepted, kNoRightPixel, kRangeEnd, kNotUnique, kLeftRight };

// The pixel's fate for a check's outcome.
inline std::uint8_t FateOf(WinnerCheck check) {
  switch (check) {
    case WinnerCheck::kAccepted: return static_cast<std::uint8_t>(PixelFate::kMatched);
    case WinnerCheck::kRangeEnd: return static_cast<std::uint8_t>(PixelFate::kRangeEnd);
    case WinnerCheck::kNotUnique: return static_cast<std::uint8_t>(PixelFate::kNotUnique);
    case WinnerCheck::kNoRightPixel:
    case WinnerCheck::kLeftRight: break;
  }
  return static_cast<std::uint8_t>(PixelFate::kLeftRight);
}

// The winner `w` of left pixel x over the `count` lanes of its range starting at disparity `lo`
// (`totals`: its aggregated costs). `right_disparity` is the right image's winner at x - d (NaN for
// none), `right_pixel_valid` whether that right pixel exists and has data. On kAccepted sets
// *disparity and *confidence.
inline WinnerCheck CheckLeftWinner(const SgmOptions& o, const sgm_kernels::WinnerResult& w, int lo, int count,
                                   const std::uint16_t* totals, bool right_pixel_valid, float right_disparity,
                                   float* disparity, float* confidence) {
  if (!right_pixel_valid) return WinnerCheck::kNoRightPixel;
  // A winner at either end of the range is where the cost was still falling: the minimum may lie
  // outside it.
  if (o.reject_range_ends && count > 2 && (w.best == 0 || w.best == count - 1)) return WinnerCheck::kRangeEnd;
  // Uniqueness: the second best (outside +-1) must exceed the best by uniqueness_percent.
  if (o.uniqueness_percent > 0 && w.second_cost != 0xFFFF &&
      static_cast<std::int64_t>(w.second_cost) * 100 <
          static_cast<std::int64_t>(w.best_cost) * (100 + o.uniqueness_percent)) {
    return WinnerCheck::kNotUnique;
  }
  const int d = lo + w.best;
  if (o.lr_max_difference_px >= 0.0 && !(std::abs(right_disparity - static_cast<float>(d)) <= o.lr_max_difference_px)) {
    return WinnerCheck::kLeftRight;
  }
  double value = d;
  if (o.subpixel != SubpixelMethod::kNone && w.best > 0 && w.best < count - 1) {
    value += SubpixelOffset(o.subpixel, totals[w.best - 1], totals[w.best], totals[w.best + 1]);
  }
  *disparity = static_cast<float>(value);
  *confidence = w.second_cost == 0xFFFF ? 1.0f
                                        : static_cast<float>(w.second_cost - w.best_cost) /
                                              static_cast<float>(std::max<int>(w.second_cost, 1));
  return WinnerCheck::kAccepted;
}

}  // namespace satstereo::internal
