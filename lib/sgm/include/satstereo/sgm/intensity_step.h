#pragma once

#include <cstdint>

#include "satstereo/core/image.h"

namespace satstereo {

// The median absolute difference between horizontally adjacent valid pixels: a robust measure of an
// image's local contrast (its texture and noise) in native units, so independent of bit depth and
// gain. It scales the intensity-adaptive P2 (SgmOptions::p2_gamma) to the images: the median step is
// 7 on the 8-bit ZY-3 blocks, 12 on the 12-bit Pléiades pair and 11 - 15 on the 11-bit synthetic
// views. `valid` (optional, non-zero = valid) excludes pixels without data. 0 when no two adjacent
// pixels are valid.
double MedianHorizontalStep(ImageView<const std::uint16_t> image, ImageView<const std::uint8_t> valid = {});

}  // namespace satstereo
