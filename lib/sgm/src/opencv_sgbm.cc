#include "satstereo/sgm/opencv_sgbm.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <vector>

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

// Scales 16-bit pixels to 8 bits over the 0.5 % - 99.5 % range of the pair.
void ScaleTo8Bits(ImageView<const std::uint16_t> a, ImageView<const std::uint16_t> b, Image<std::uint8_t>* a8,
                  Image<std::uint8_t>* b8) {
  std::vector<std::int64_t> histogram(65536, 0);
  for (auto view : {a, b}) {
    for (int y = 0; y < view.height; ++y) {
      for (int x = 0; x < view.width; ++x) ++histogram[view(x, y)];
    }
  }
  const std::int64_t count = 2 * static_cast<std::int64_t>(a.width) * a.height;
  int low = 0, high = 65535;
  for (std::int64_t seen = 0; low < 65535 && (seen += histogram[low]) < count / 200;) ++low;
  for (std::int64_t seen = 0; high > 0 && (seen += histogram[high]) < count / 200;) --high;
  const double scale = 255.0 / std::max(1, high - low);
  auto convert = [&](ImageView<const std::uint16_t> in, Image<std::uint8_t>* out) {
    out->Reset(in.width, in.height);
    for (int y = 0; y < in.height; ++y) {
      for (int x = 0; x < in.width; ++x) {
        out->view()(x, y) = static_cast<std::uint8_t>(std::clamp(std::lround((in(x, y) - low) * scale), 0L, 255L));
      }
    }
  };
  convert(a, a8);
  convert(b, b8);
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
  ScaleTo8Bits(left, right, &l8, &r8);
  return MatchOpenCvSgbm(l8.view(), r8.view(), options);
}

}  // namespace satstereo
