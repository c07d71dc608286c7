#pragma once

#include <cstdint>
#include <string>

#include "satstereo/core/image.h"
#include "satstereo/sgm/sgm.h"

namespace satstereo {

// OpenCV's StereoSGBM as the baseline matcher, with satstereo's conventions: disparity d maps left
// (x, y) to right (x - d, y), NaN = invalid, the same DisparityMaps. OpenCV matches 8-bit images only:
// 16-bit inputs are scaled to 8 bits over their 0.5% - 99.5% range first (documented loss).
struct OpenCvSgbmOptions {
  int min_disparity = 0;
  int max_disparity = 63;  // inclusive; OpenCV needs a multiple of 16 disparities: the range is widened
  int block_size = 5;
  int p1 = 8 * 5 * 5;  // OpenCV's units: per-pixel cost sums over the block
  int p2 = 32 * 5 * 5;
  int disp12_max_diff = 1;
  int uniqueness_ratio = 10;
  int speckle_window_size = 100;
  int speckle_range = 16;  // in OpenCV's 1/16 px
  int pre_filter_cap = 63;
  enum class Mode { kSgbm, kHh, kSgbm3Way, kHh4 } mode = Mode::kHh;
  bool Check(std::string* why) const;
};

DisparityMaps MatchOpenCvSgbm(ImageView<const std::uint8_t> left, ImageView<const std::uint8_t> right,
                              const OpenCvSgbmOptions& options);
DisparityMaps MatchOpenCvSgbm(ImageView<const std::uint16_t> left, ImageView<const std::uint16_t> right,
                              const OpenCvSgbmOptions& options);

}  // namespace satstereo
