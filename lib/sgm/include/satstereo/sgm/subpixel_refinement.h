#pragma once

#include <cstdint>

#include "satstereo/core/image.h"

namespace satstereo {

// Sub-pixel refinement on the intensities: for each finite disparity d, Gauss-Newton iterations on
// the sum over a (2 radius + 1)^2 window of (left(x, y) - right(x - d, y))^2, the right image linearly
// interpolated along its row. Costs aggregated by SGM over census signatures lock onto integers
// (a 0.25 px shift comes out near 0.1 px); this step does not. A pixel keeps its input value when the
// window leaves either image, the window has no horizontal gradient, or the iterations move it by
// more than `max_move_px`. Rows run in parallel; the result does not depend on the thread count.
struct SubpixelRefinementOptions {
  int radius = 3;
  int iterations = 5;
  double max_move_px = 1.0;
  double tolerance_px = 1e-3;  // stop when a step is smaller
};
// Returns the number of refined pixels.
std::int64_t RefineSubpixel(ImageView<const std::uint16_t> left, ImageView<const std::uint16_t> right,
                            const SubpixelRefinementOptions& options, ImageView<float> disparity);

}  // namespace satstereo
