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

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"min_disparity", "px", -kUnbounded, kUnbounded, "first disparity"}, o.min_disparity);
    visit(Field{"max_disparity", "px", -kUnbounded, kUnbounded,
                "last disparity, inclusive; OpenCV's range is widened to a multiple of 16"},
          o.max_disparity);
    visit(Field{"block_size", "px", 1, 255, "odd side of the matched block"}, o.block_size);
    visit(Field{"p1", "cost", 0, kUnbounded, "OpenCV's P1 (sums over the block: 8 x block^2 is its advice)"}, o.p1);
    visit(Field{"p2", "cost", 0, kUnbounded, "OpenCV's P2 (32 x block^2), more than p1"}, o.p2);
    visit(Field{"disp12_max_diff", "px", -1, kUnbounded, "left-right check; < 0: none"}, o.disp12_max_diff);
    visit(Field{"uniqueness_ratio", "%", 0, 100, "uniqueness margin"}, o.uniqueness_ratio);
    visit(Field{"speckle_window_size", "px", 0, kUnbounded, "largest speckle removed; 0: none"}, o.speckle_window_size);
    visit(Field{"speckle_range", "1/16 px", 0, kUnbounded, "disparity step inside a speckle"}, o.speckle_range);
    visit(Field{"pre_filter_cap", "", 1, 63, "OpenCV's prefilter clipping"}, o.pre_filter_cap);
    visit(Field{"mode", "", 0, 0, "sgbm (5 paths), hh (8 paths, full volume), sgbm3way, hh4"}, o.mode);
  }
};

template <>
struct EnumNames<OpenCvSgbmOptions::Mode> {
  static constexpr EnumEntry<OpenCvSgbmOptions::Mode> kValues[] = {{OpenCvSgbmOptions::Mode::kSgbm, "sgbm"},
                                                                   {OpenCvSgbmOptions::Mode::kHh, "hh"},
                                                                   {OpenCvSgbmOptions::Mode::kSgbm3Way, "sgbm3way"},
                                                                   {OpenCvSgbmOptions::Mode::kHh4, "hh4"}};
};

DisparityMaps MatchOpenCvSgbm(ImageView<const std::uint8_t> left, ImageView<const std::uint8_t> right,
                              const OpenCvSgbmOptions& options);
DisparityMaps MatchOpenCvSgbm(ImageView<const std::uint16_t> left, ImageView<const std::uint16_t> right,
                              const OpenCvSgbmOptions& options);

}  // namespace satstereo
