#pragma once

#include <cstdint>
#include <string>

#include "satstereo/core/image.h"
#include "satstereo/sgm/sgm.h"

namespace satstereo {

// Edge-aware smoothing of a disparity map with OpenCV ximgproc's DisparityWLSFilter (fast global
// smoother weighted by a left-right confidence), fed with our own left and right disparities.
// - Negative disparities work: the range is offset internally so that OpenCV sees disparities >= 2
//   (its confidence code assumes a non-negative range), and the right map is shifted to match.
// - Pixels invalid on input take no part (their confidence is zero). By default the filtered value is
//   kept only where the input disparity was valid: the filter never invents disparities over water,
//   occlusions or no-data. With `fill`, every pixel with data gets the filtered value (confidence -1).
// - OpenCV works in 1/16 px: the filtered disparity has that resolution.
struct WlsOptions {
  double lambda = 300.0, sigma_color = 1.5, lr_threshold_px = 1.5;
  int discontinuity_radius = 3;
  bool fill = false, keep_input = false;
  bool Check(std::string* why) const;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"lambda", "", kAboveZero, kUnbounded,
                "the filter's regularization (docs/tuning.md: why not OpenCV's 8000)"},
          o.lambda);
    visit(Field{"sigma_color", "grey levels", kAboveZero, kUnbounded,
                "edge sensitivity to the guide's grey levels (of the 8-bit guide)", "sigma"},
          o.sigma_color);
    visit(Field{"lr_threshold_px", "px", kAboveZero, kUnbounded, "OpenCV's left-right consistency threshold"},
          o.lr_threshold_px);
    visit(Field{"discontinuity_radius", "px", 1, 50, "window of OpenCV's depth-discontinuity confidence"},
          o.discontinuity_radius);
    visit(Field{"fill", "", 0, 0, "let the filter fill invalid pixels (never no-data ones)"}, o.fill);
    visit(Field{"keep_input", "", 0, 0,
                "keep the matched values where they were valid and use the filter only to fill (with fill): the "
                "matcher's values are sharper at depth edges than the smoothed ones",
                "keep"},
          o.keep_input);
  }
};

struct WlsSummary {
  std::int64_t filtered_pixels = 0;  // valid on input, replaced by their filtered value
  std::int64_t filled_pixels = 0;    // invalid on input, given a value (fill only)
  double seconds = 0.0;
  std::string plugin;  // the path of the OpenCV ximgproc plug-in that filtered (libsatstereo_wls.so)

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"filtered_pixels", "px", 0, 0, "valid on input, replaced by their filtered value"}, o.filtered_pixels);
    visit(Field{"filled_pixels", "px", 0, 0, "invalid on input, given a value"}, o.filled_pixels);
    visit(Field{"seconds", "s", 0, 0, "the filter's time"}, o.seconds);
    visit(Field{"plugin", "", 0, 0, "the OpenCV ximgproc plug-in that filtered"}, o.plugin);
  }
};

// Filters maps->left in place, guided by the left image (8 or 16 bits; 16-bit guides are scaled to
// 8 bits over their 0.5-99.5 % range). `left_valid` (optional) marks no-data pixels, never filled.
WlsSummary ApplyWls(ImageView<const std::uint16_t> left_image, int min_disparity, int max_disparity,
                    const WlsOptions& options, DisparityMaps* maps, ImageView<const std::uint8_t> left_valid = {});

}  // namespace satstereo
