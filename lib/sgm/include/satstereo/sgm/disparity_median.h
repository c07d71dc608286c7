#pragma once

#include <cstdint>

#include "satstereo/core/image.h"

namespace satstereo {

// Median filter of a disparity map over a (2 radius + 1)^2 window: each valid (finite) pixel takes the
// median of the valid pixels of its window (the upper middle one of an even count), invalid pixels stay
// invalid and never contribute. It removes isolated wrong matches and keeps straight edges (a window on
// either side of a step has a majority on its own side); docs/tuning.md has its effect. Rows run in parallel; the
// result does not depend on the thread count. Returns the number of pixels whose value changed.
std::int64_t MedianFilterDisparity(ImageView<float> disparity, int radius);

}  // namespace satstereo
