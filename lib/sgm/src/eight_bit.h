#pragma once

// 16-bit to 8-bit scaling for the OpenCV components that take 8-bit images only (StereoSGBM, the WLS
// guide): linear over the 0.5 % - 99.5 % range of both images together. `b` may be empty (one image).

#include <cstdint>

#include "satstereo/core/image.h"

namespace satstereo::internal {

void ScaleTo8Bits(ImageView<const std::uint16_t> a, ImageView<const std::uint16_t> b, Image<std::uint8_t>* a8,
                  Image<std::uint8_t>* b8);

}  // namespace satstereo::internal
