#include "satstereo/sgm/wls_filter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/ximgproc/disparity_filter.hpp>

#include "eight_bit.h"
#include "satstereo/core/error.h"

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
  cv::Mat left16(h, w, CV_32F), right16(h, w, CV_32F, cv::Scalar(invalid_right));
  for (int y = 0; y < h; ++y) {
    const float* l = left.view().row(y);
    const float* r = right.view().row(y);
    auto* lo = left16.ptr<float>(y);
    auto* ro = right16.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      lo[x] = std::isfinite(l[x]) ? std::round(16.0f * (l[x] + offset)) : 0.0f;
      const int u = x + shift;
      if (u >= 0 && u < w && std::isfinite(r[x])) ro[u] = -std::round(16.0f * (r[x] + offset));
    }
  }
  Image<std::uint8_t> guide8;
  internal::ScaleTo8Bits(left_image, {}, &guide8, nullptr);
  const cv::Mat guide(h, w, CV_8U, guide8.view().data, guide8.view().stride);

  auto wls = cv::ximgproc::createDisparityWLSFilterGeneric(true);
  wls->setLambda(o.lambda);
  wls->setSigmaColor(o.sigma_color);
  wls->setLRCthresh(static_cast<int>(std::lround(16.0 * o.lr_threshold_px)));
  wls->setDepthDiscontinuityRadius(o.discontinuity_radius);
  cv::Mat filtered;
  wls->filter(left16, guide, filtered, right16, cv::Rect(0, 0, w, h));

  WlsSummary summary;
  for (int y = 0; y < h; ++y) {
    float* l = left.view().row(y);
    float* c = maps->confidence.view().row(y);
    const auto* f = filtered.ptr<float>(y);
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
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace satstereo
