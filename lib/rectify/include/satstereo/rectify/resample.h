#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "satstereo/core/image.h"
#include "satstereo/io/raster_dataset.h"

namespace satstereo {

// A rectified crop: pixel (u, v) takes the full image at map^-1 (u, v), bicubic (Keys, a = -0.5) at
// the image's native depth (8- or 16-bit samples, in 16 bits). `mask` is 255 where the 4 x 4
// neighbourhood lies inside the image, else 0 (and the pixel 0). Reads only the window it needs.
// Throws Error(kInvalidInput) for other sample types.
Image<std::uint16_t> ResampleBicubic(const RasterDataset& image, const Eigen::Matrix3d& map, int width, int height,
                                     Image<std::uint8_t>* mask);

// The same with the nearest pixel, for label images (UInt8); outside the image: 65 (unlabeled).
Image<std::uint8_t> ResampleNearest(const RasterDataset& labels, const Eigen::Matrix3d& map, int width, int height);

}  // namespace satstereo
