#include "satstereo/sgm/wls_filter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "eight_bit.h"
#include "satstereo/core/error.h"
#include "wls_plugin_loader.h"

namespace satstereo {

bool WlsOptions::Check(std::string* why) const { return CheckFieldRanges(*this, why, "WLS "); }

WlsSummary ApplyWls(ImageView<const std::uint16_t> left_image, int min_disparity, int max_disparity,
                    const WlsOptions& o, DisparityMaps* maps, ImageView<const std::uint8_t> left_valid) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  if (!o.Check(&why)) throw Error(ErrorCategory::kInvalidInput, why);
  Image<float>& left = maps->left;
  const Image<float>& right = maps->right;
  const int w = left.width(), h = left.height();
  if (left_image.width != w || left_image.height != h || right.width() != w || right.height() != h) {
    throw Error(ErrorCategory::kInvalidInput, "WLS: the image and the disparity maps differ in size");
  }
  if (max_disparity < min_disparity) throw Error(ErrorCategory::kInvalidInput, "WLS: empty disparity range");
  if (max_disparity - min_disparity + 4 > 2000) {
    throw Error(ErrorCategory::kInvalidInput, "WLS: disparity range too wide for OpenCV's 1/16 px 16-bit maps");
  }
  // Offset: d' = d - dmin + 2 >= 2 for valid pixels; 0 marks invalid left pixels. A right pixel xr
  // with disparity d pairs with left x = xr + d, i.e. OpenCV's right index x - d' = xr + dmin - 2:
  // the right map moves by dmin - 2 columns and holds -d' (OpenCV's right-disparity sign).
  const int offset = 2 - min_disparity;
  const int shift = min_disparity - 2;
  const float invalid_right = 16.0f * 4000.0f;  // fails every left-right test
  std::vector<float> left16(static_cast<std::size_t>(w) * h), right16(left16.size(), invalid_right);
  for (int y = 0; y < h; ++y) {
    const float* l = left.view().row(y);
    const float* r = right.view().row(y);
    float* lo = left16.data() + static_cast<std::size_t>(y) * w;
    float* ro = right16.data() + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      lo[x] = std::isfinite(l[x]) ? std::round(16.0f * (l[x] + offset)) : 0.0f;
      const int u = x + shift;
      if (u >= 0 && u < w && std::isfinite(r[x])) ro[u] = -std::round(16.0f * (r[x] + offset));
    }
  }
  Image<std::uint8_t> guide8;
  internal::ScaleTo8Bits(left_image, {}, &guide8, nullptr);

  std::vector<float> filtered(left16.size());
  internal::WlsPluginCall call;
  call.width = w;
  call.height = h;
  call.left16 = left16.data();
  call.right16 = right16.data();
  call.guide = guide8.view().data;
  call.guide_stride = guide8.view().stride;
  call.lambda = o.lambda;
  call.sigma_color = o.sigma_color;
  call.lr_threshold16 = static_cast<int>(std::lround(16.0 * o.lr_threshold_px));
  call.discontinuity_radius = o.discontinuity_radius;
  call.filtered = filtered.data();
  char error[512] = {};
  if (internal::WlsPlugin()(&call, error, sizeof(error)) != 0) {
    throw Error(ErrorCategory::kInvalidInput, std::string("WLS: OpenCV ximgproc failed: ") + error);
  }

  WlsSummary summary;
  for (int y = 0; y < h; ++y) {
    float* l = left.view().row(y);
    float* c = maps->confidence.view().row(y);
    const float* f = filtered.data() + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      const float value = f[x] / 16.0f - static_cast<float>(offset);
      const bool has_data = left_valid.empty() || left_valid(x, y) != 0;
      if (std::isfinite(l[x])) {
        if (!o.keep_input) {
          l[x] = value;
          ++summary.filtered_pixels;
        }
      } else if (o.fill && has_data && std::isfinite(value)) {
        l[x] = value;
        c[x] = -1.0f;
        ++summary.filled_pixels;
      }
    }
  }
  summary.plugin = internal::WlsPluginPath();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace satstereo
