#include "satstereo/sgm/opencv_sgbm.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <vector>

#include "eight_bit.h"
#include "satstereo/core/error.h"

namespace satstereo {

namespace {

int CvMode(OpenCvSgbmOptions::Mode mode) {
  switch (mode) {
    case OpenCvSgbmOptions::Mode::kSgbm: return cv::StereoSGBM::MODE_SGBM;
    case OpenCvSgbmOptions::Mode::kHh: return cv::StereoSGBM::MODE_HH;
    case OpenCvSgbmOptions::Mode::kSgbm3Way: return cv::StereoSGBM::MODE_SGBM_3WAY;
    case OpenCvSgbmOptions::Mode::kHh4: return cv::StereoSGBM::MODE_HH4;
  }
  return cv::StereoSGBM::MODE_HH;
}

}  // namespace

bool OpenCvSgbmOptions::Check(std::string* why) const {
  if (max_disparity < min_disparity) return *why = "empty disparity range", false;
  if (block_size < 1 || block_size % 2 == 0) return *why = "block_size must be odd and >= 1", false;
  if (p1 < 0 || p2 <= p1) return *why = "OpenCV needs 0 <= P1 < P2", false;
  return true;
}

DisparityMaps MatchOpenCvSgbm(ImageView<const std::uint8_t> left, ImageView<const std::uint8_t> right,
                              const OpenCvSgbmOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  if (!o.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "OpenCV SGBM: " + why);
  if (left.empty() || left.width != right.width || left.height != right.height) {
    throw Error(ErrorCategory::kInvalidInput, "OpenCV SGBM: the images must be non-empty and of one size");
  }
  const int count = (o.max_disparity - o.min_disparity + 1 + 15) / 16 * 16;
  auto sgbm =
      cv::StereoSGBM::create(o.min_disparity, count, o.block_size, o.p1, o.p2, o.disp12_max_diff, o.pre_filter_cap,
                             o.uniqueness_ratio, o.speckle_window_size, o.speckle_range, CvMode(o.mode));
  const cv::Mat l(left.height, left.width, CV_8U, const_cast<std::uint8_t*>(left.data), left.stride);
  const cv::Mat r(right.height, right.width, CV_8U, const_cast<std::uint8_t*>(right.data), right.stride);
  cv::Mat fixed;  // CV_16S, 1/16 px; (min_disparity - 1) * 16 marks invalid pixels
  sgbm->compute(l, r, fixed);
  DisparityMaps maps;
  maps.left.Reset(left.width, left.height);
  maps.right = Image<float>(left.width, left.height, std::numeric_limits<float>::quiet_NaN());
  maps.confidence = Image<float>(left.width, left.height, 0.0f);
  const int invalid = (o.min_disparity - 1) * 16;
  MatchSummary& s = maps.summary;
  for (int y = 0; y < left.height; ++y) {
    const auto* f = fixed.ptr<std::int16_t>(y);
    for (int x = 0; x < left.width; ++x) {
      const bool valid = f[x] > invalid && f[x] <= o.max_disparity * 16;
      maps.left.view()(x, y) = valid ? f[x] / 16.0f : std::numeric_limits<float>::quiet_NaN();
      s.valid_pixels += valid ? 1 : 0;
    }
  }
  s.width = left.width;
  s.height = left.height;
  s.disparities = o.max_disparity - o.min_disparity + 1;
  s.simd_target = "OpenCV StereoSGBM";
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return maps;
}

DisparityMaps MatchOpenCvSgbm(ImageView<const std::uint16_t> left, ImageView<const std::uint16_t> right,
                              const OpenCvSgbmOptions& options) {
  if (left.empty() || left.width != right.width || left.height != right.height) {
    throw Error(ErrorCategory::kInvalidInput, "OpenCV SGBM: the images must be non-empty and of one size");
  }
  Image<std::uint8_t> l8, r8;
  internal::ScaleTo8Bits(left, right, &l8, &r8);
  return MatchOpenCvSgbm(l8.view(), r8.view(), options);
}

}  // namespace satstereo
