#include "satstereo/rectify/pointing_correction.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "satstereo/core/error.h"

namespace satstereo {

bool SiftMatchOptions::Check(std::string* why) const {
  if (max_features < 10 || max_features > 1000000) return *why = "max_features must be in [10, 1e6]", false;
  if (!(ratio > 0 && ratio < 1)) return *why = "ratio must be in (0, 1)", false;
  if (!(epipolar_threshold_px > 0)) return *why = "epipolar_threshold_px must be > 0", false;
  if (min_matches < 3) return *why = "min_matches must be >= 3", false;
  if (heights_downsample < 1 || heights_downsample > 8) return *why = "heights_downsample must be in [1, 8]", false;
  if (block_px != 0 && (block_px < 128 || block_px > 65536)) {
    return *why = "block_px must be 0 (whole images) or in [128, 65536]", false;
  }
  return true;
}

namespace {

// 8-bit stretch between the 0.5 and 99.5 percentiles of the valid pixels (SIFT runs on 8 bits).
cv::Mat Stretch(ImageView<const std::uint16_t> image, ImageView<const std::uint8_t> mask, cv::Mat* cv_mask) {
  std::vector<std::uint16_t> values;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (mask.empty() || mask(x, y)) values.push_back(image(x, y));
  cv::Mat out(image.height, image.width, CV_8U, cv::Scalar(0));
  *cv_mask = cv::Mat(image.height, image.width, CV_8U, cv::Scalar(0));
  if (values.size() < 16) return out;
  auto at = [&](double q) {
    const std::size_t k = std::min(values.size() - 1, static_cast<std::size_t>(q * values.size()));
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
    return static_cast<double>(values[k]);
  };
  const double lo = at(0.005), hi = std::max(at(0.995), lo + 1);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const bool valid = mask.empty() || mask(x, y);
      out.at<std::uint8_t>(y, x) =
          static_cast<std::uint8_t>(std::clamp((image(x, y) - lo) / (hi - lo) * 255.0, 0.0, 255.0));
      cv_mask->at<std::uint8_t>(y, x) = valid ? 255 : 0;
    }
  }
  return out;
}

struct SiftFeatures {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  // one row per keypoint
};

// SIFT of an 8-bit image, block by block (SiftMatchOptions::block_px): each block is seen with a margin
// of its neighbours so that the keypoints near its edges have their surroundings, and keeps the
// keypoints of its own pixels. Each block keeps at most max_features (the image's strongest are among
// the blocks' strongest), the image the max_features of strongest response.
SiftFeatures DetectAndDescribe(const cv::Mat& image, const cv::Mat& mask, const SiftMatchOptions& options) {
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(options.max_features);
  SiftFeatures all;
  const int side = options.block_px > 0 ? options.block_px : std::max(image.cols, image.rows);
  // Blocks of equal size, at most `side`.
  const int nx = std::max(1, (image.cols + side - 1) / side), ny = std::max(1, (image.rows + side - 1) / side);
  const int bw = (image.cols + nx - 1) / nx, bh = (image.rows + ny - 1) / ny;
  std::vector<cv::Mat> descriptors;
  for (int by = 0; by < ny; ++by) {
    for (int bx = 0; bx < nx; ++bx) {
      const cv::Rect own(bx * bw, by * bh, std::min(bw, image.cols - bx * bw), std::min(bh, image.rows - by * bh));
      if (own.width <= 0 || own.height <= 0 || cv::countNonZero(mask(own)) == 0) continue;
      const cv::Rect seen = cv::Rect(own.x - kSiftBlockMarginPx, own.y - kSiftBlockMarginPx,
                                     own.width + 2 * kSiftBlockMarginPx, own.height + 2 * kSiftBlockMarginPx) &
                            cv::Rect(0, 0, image.cols, image.rows);
      std::vector<cv::KeyPoint> k;
      cv::Mat d;
      sift->detectAndCompute(image(seen), mask(seen), k, d);
      for (std::size_t i = 0; i < k.size(); ++i) {
        k[i].pt.x += static_cast<float>(seen.x);
        k[i].pt.y += static_cast<float>(seen.y);
        // Whose pixel holds the keypoint (centres at integers + 0.25, see SiftMatches).
        const int px = static_cast<int>(std::floor(k[i].pt.x)), py = static_cast<int>(std::floor(k[i].pt.y));
        if (!own.contains(cv::Point(px, py))) continue;
        all.keypoints.push_back(k[i]);
        descriptors.push_back(d.row(static_cast<int>(i)));
      }
    }
  }
  if (static_cast<int>(all.keypoints.size()) > options.max_features) {
    // The strongest, in the order found (ties by that order).
    std::vector<int> order(all.keypoints.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return all.keypoints[a].response > all.keypoints[b].response; });
    order.resize(static_cast<std::size_t>(options.max_features));
    std::sort(order.begin(), order.end());
    std::vector<cv::KeyPoint> kept;
    std::vector<cv::Mat> kept_descriptors;
    for (const int i : order) {
      kept.push_back(all.keypoints[static_cast<std::size_t>(i)]);
      kept_descriptors.push_back(descriptors[static_cast<std::size_t>(i)]);
    }
    all.keypoints = std::move(kept);
    descriptors = std::move(kept_descriptors);
  }
  if (!descriptors.empty()) cv::vconcat(descriptors, all.descriptors);
  return all;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

std::vector<PointMatch> SiftMatches(ImageView<const std::uint16_t> left, ImageView<const std::uint8_t> left_mask,
                                    ImageView<const std::uint16_t> right, ImageView<const std::uint8_t> right_mask,
                                    const SiftMatchOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "SIFT matching: " + why);
  cv::Mat lm, rm;
  const cv::Mat l8 = Stretch(left, left_mask, &lm), r8 = Stretch(right, right_mask, &rm);
  // Deterministic: OpenCV's SIFT output order is fixed, and so is the blocks'.
  const SiftFeatures fl = DetectAndDescribe(l8, lm, options), fr = DetectAndDescribe(r8, rm, options);
  const std::vector<cv::KeyPoint>& kl = fl.keypoints;
  const std::vector<cv::KeyPoint>& kr = fr.keypoints;
  std::vector<PointMatch> out;
  if (kl.size() < 2 || kr.size() < 2) return out;
  cv::BFMatcher matcher(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(fl.descriptors, fr.descriptors, knn, 2);
  for (const auto& pair : knn) {
    if (pair.size() < 2 || !(pair[0].distance < options.ratio * pair[1].distance)) continue;
    const cv::Point2f& a = kl[pair[0].queryIdx].pt;
    const cv::Point2f& b = kr[pair[0].trainIdx].pt;
    if (std::abs(b.y - a.y) >= options.epipolar_threshold_px) continue;
    // OpenCV 4.6's SIFT doubles the image with a centre-aligned resize and halves the keypoints'
    // coordinates: they come out 0.25 px right of and below the feature (OpenCV issue 23123, fixed by
    // enable_precise_upscale in 4.8). The same in both images of a rectified pair, but not once the
    // matches of unrectified images are mapped through two different rotations.
    out.push_back({a.x - 0.25, a.y - 0.25, b.x - 0.25, b.y - 0.25, 0});
  }
  return out;
}

bool MatchesAgreeOnOneShift(const std::vector<PointMatch>& matches, int min_matches) {
  if (static_cast<int>(matches.size()) < min_matches) return false;
  std::vector<double> dv;
  for (const PointMatch& m : matches) dv.push_back(m.y2 - m.y1);
  const double median = Median(dv);
  const auto agree = std::count_if(dv.begin(), dv.end(), [&](double v) { return std::abs(v - median) < 1.0; });
  return agree >= min_matches && 2 * agree >= static_cast<std::ptrdiff_t>(dv.size());
}

PointingCorrection CorrectPointing(Rectification* rect, std::vector<PointMatch>* matches,
                                   const SiftMatchOptions& options) {
  PointingCorrection c;
  c.matches = static_cast<int>(matches->size());
  if (c.matches < options.min_matches) {
    c.note = "only " + std::to_string(c.matches) + " SIFT matches (fewer than " + std::to_string(options.min_matches) +
             "): the rectification is kept uncorrected";
    return c;
  }
  std::vector<double> dv;
  for (const PointMatch& m : *matches) dv.push_back(m.y2 - m.y1);
  double shift = Median(dv);
  // Refine on the inliers (within 1 px of the median): their mean.
  std::vector<double> inliers;
  for (int pass = 0; pass < 2; ++pass) {
    inliers.clear();
    for (double v : dv)
      if (std::abs(v - shift) < 1.0) inliers.push_back(v);
    if (inliers.empty()) break;
    double sum = 0;
    for (double v : inliers) sum += v;
    shift = sum / static_cast<double>(inliers.size());
  }
  c.inliers = static_cast<int>(inliers.size());
  if (c.inliers < options.min_matches) {
    c.note = "the SIFT matches disagree (" + std::to_string(c.inliers) +
             " within 1 px of their median): the rectification is kept uncorrected";
    return c;
  }
  std::vector<double> before, after;
  double b2 = 0, a2 = 0;
  for (double v : inliers) {
    before.push_back(std::abs(v));
    after.push_back(std::abs(v - shift));
    b2 += v * v;
    a2 += (v - shift) * (v - shift);
  }
  c.before_median_abs_px = Median(before);
  c.after_median_abs_px = Median(after);
  c.before_rms_px = std::sqrt(b2 / static_cast<double>(inliers.size()));
  c.after_rms_px = std::sqrt(a2 / static_cast<double>(inliers.size()));
  c.shift_px = shift;
  c.applied = true;
  if (c.after_rms_px >= 0.5) {
    c.note = "the matches' residual parallax stays at " + std::to_string(c.after_rms_px) +
             " px RMS after the shift (more than a shift: a tile too large for one correction?)";
  }
  Eigen::Matrix3d t = Eigen::Matrix3d::Identity();
  t(1, 2) = -shift;
  rect->right_map = t * rect->right_map;
  for (PointMatch& m : *matches) m.y2 -= shift;
  return c;
}

bool DisparityRangeOfMatches(const std::vector<PointMatch>& matches, double lower_percent, double upper_percent,
                             double margin_px, int min_matches, int* min_disparity, int* max_disparity) {
  if (static_cast<int>(matches.size()) < min_matches) return false;
  std::vector<double> d;
  for (const PointMatch& m : matches) d.push_back(m.x1 - m.x2);
  std::sort(d.begin(), d.end());
  auto at = [&](double p) {
    return d[std::min(d.size() - 1, static_cast<std::size_t>(p / 100.0 * static_cast<double>(d.size())))];
  };
  *min_disparity = static_cast<int>(std::floor(at(lower_percent) - margin_px));
  *max_disparity = static_cast<int>(std::ceil(at(upper_percent) + margin_px));
  return true;
}

}  // namespace satstereo
