#pragma once

// Where a box of the AOI (in the run's projected CRS) falls in an image, shared by the plan (certification) and the
// jobs.

#include <array>

#include "satstereo/geo/projected_crs.h"
#include "satstereo/rectify/rectification.h"
#include "satstereo/rpc/rpc_model.h"

namespace satstereo::internal {

// The image window of a box of `crs` at the heights, clipped; empty when the image sees less than
// min_size_px x min_size_px of it.
PixelWindow WindowOf(const RpcModel& rpc, int width, int height, const std::array<double, 4>& box,
                     const ProjectedCrs& crs, double min_h, double max_h, int min_size_px = 32);

// `window` widened by `margin_px` on each side, clipped to the image.
PixelWindow Widened(const PixelWindow& window, int margin_px, int width, int height);

}  // namespace satstereo::internal
