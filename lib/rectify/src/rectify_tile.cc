#include "satstereo/rectify/rectify_tile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "satstereo/core/error.h"
#include "satstereo/geo/geoid.h"
#include "satstereo/rectify/disparity_heights.h"
#include "satstereo/rectify/height_range_from_dem.h"
#include "satstereo/rectify/resample.h"

namespace satstereo {

namespace {

// The mean of each factor x factor block (the last partial blocks dropped).
Image<std::uint16_t> BoxDownsample(const Image<std::uint16_t>& image, int factor) {
  if (factor == 1) return image.Clone();
  Image<std::uint16_t> out(image.width() / factor, image.height() / factor);
  const int area = factor * factor;
  for (int y = 0; y < out.height(); ++y) {
    for (int x = 0; x < out.width(); ++x) {
      int sum = 0;
      for (int dy = 0; dy < factor; ++dy) {
        for (int dx = 0; dx < factor; ++dx) sum += image(factor * x + dx, factor * y + dy);
      }
      out(x, y) = static_cast<std::uint16_t>((sum + area / 2) / area);
    }
  }
  return out;
}

// SIFT matches between the tile of the left image and the part of the right image it can map to,
// in full-image pixels.
std::vector<PointMatch> SiftMatchesOfTile(const RasterDataset& left_image, const RasterDataset& right_image,
                                          const Rectification& rect, const SiftMatchOptions& options) {
  const PixelWindow& t = rect.tile;
  // The right window: the rectified crop's corners and the range, back in the right image.
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (double u : {0.0, static_cast<double>(rect.width - 1)}) {
    for (double v : {0.0, static_cast<double>(rect.height - 1)}) {
      const Eigen::Vector2d p = rect.RectifiedToRight(u, v);
      x0 = std::min(x0, p.x());
      x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y());
      y1 = std::max(y1, p.y());
    }
  }
  const int ax = std::clamp(static_cast<int>(std::floor(x0)) - 16, 0, right_image.width());
  const int ay = std::clamp(static_cast<int>(std::floor(y0)) - 16, 0, right_image.height());
  const int bx = std::clamp(static_cast<int>(std::ceil(x1)) + 16, 0, right_image.width());
  const int by = std::clamp(static_cast<int>(std::ceil(y1)) + 16, 0, right_image.height());
  if (bx - ax < 16 || by - ay < 16) return {};
  const int f = options.heights_downsample;
  const Image<std::uint16_t> l =
      BoxDownsample(left_image.ReadAs<std::uint16_t>(1, PixelWindow{t.x, t.y, t.width, t.height}), f);
  const Image<std::uint16_t> r =
      BoxDownsample(right_image.ReadAs<std::uint16_t>(1, PixelWindow{ax, ay, bx - ax, by - ay}), f);
  SiftMatchOptions raw = options;
  raw.epipolar_threshold_px = 1e9;  // unrectified: the filter runs in rectified coordinates below
  std::vector<PointMatch> out;
  // A block's centre: pixel x of the small image covers pixels f x .. f x + f - 1.
  const double centre = 0.5 * (f - 1);
  for (PointMatch m : SiftMatches(l.view(), {}, r.view(), {}, raw)) {
    out.push_back(
        {f * m.x1 + centre + t.x, f * m.y1 + centre + t.y, f * m.x2 + centre + ax, f * m.y2 + centre + ay, 0});
  }
  return out;
}

// Matches in full-image pixels -> rectified coordinates of `rect`, those within the epipolar band.
std::vector<PointMatch> RectifiedMatches(const std::vector<PointMatch>& image_matches, const Rectification& rect,
                                         double epipolar_threshold_px) {
  std::vector<PointMatch> out;
  for (const PointMatch& m : image_matches) {
    const Eigen::Vector2d a = rect.LeftToRectified(m.x1, m.y1);
    const Eigen::Vector2d b = rect.RightToRectified(m.x2, m.y2);
    if (std::abs(b.y() - a.y()) >= epipolar_threshold_px) continue;
    out.push_back({a.x(), a.y(), b.x(), b.y(), 0});
  }
  return out;
}

// The heights of the SIFT matches that agree on the vertical parallax (the relative pointing error is
// one shift on a tile; a false match lands anywhere within the epipolar band), from the disparity of
// each left pixel at the two ends of the maps' height range (heights are linear in it).
std::vector<double> HeightsOfMatches(const std::vector<PointMatch>& matches, const Rectification& r,
                                     const RpcModel& left, const RpcModel& right, double h0, double h1) {
  std::vector<double> dv;
  for (const PointMatch& m : matches) dv.push_back(m.y2 - m.y1);
  std::vector<double> sorted = dv;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted.empty() ? 0 : sorted[sorted.size() / 2];
  std::vector<double> heights;
  for (std::size_t k = 0; k < matches.size(); ++k) {
    if (std::abs(dv[k] - median) >= 1.5) continue;
    const PointMatch& m = matches[k];
    const double h = HeightOfDisparity(r, left, right, m.x1, m.y1, m.x1 - m.x2, h0, h1);
    if (std::isfinite(h)) heights.push_back(h);
  }
  std::sort(heights.begin(), heights.end());
  return heights;
}

}  // namespace

MatchHeightOptions RpcHeightValidity(const RpcModel& left, const RpcModel& right) {
  MatchHeightOptions o;
  const double lo = std::max(left.height_off - left.height_scale, right.height_off - right.height_scale);
  const double hi = std::min(left.height_off + left.height_scale, right.height_off + right.height_scale);
  o.valid_min_h_m =
      lo <= hi ? lo : std::min(left.height_off - left.height_scale, right.height_off - right.height_scale);
  o.valid_max_h_m =
      lo <= hi ? hi : std::max(left.height_off + left.height_scale, right.height_off + right.height_scale);
  return o;
}

RectifiedTile RectifyTile(const RasterDataset& left_image, const RasterDataset& right_image, const RpcModel& left,
                          const RpcModel& right, const TileRectifyRequest& q) {
  // The labels are the left image's pixels' (a smaller image would label the wrong pixels).
  if (q.left_labels &&
      (q.left_labels->width() != left_image.width() || q.left_labels->height() != left_image.height())) {
    throw Error(ErrorCategory::kInvalidInput,
                q.left_labels->path() + ": the label image is " + std::to_string(q.left_labels->width()) + " x " +
                    std::to_string(q.left_labels->height()) + ", its image " + std::to_string(left_image.width()) +
                    " x " + std::to_string(left_image.height()));
  }
  RectifiedTile out;
  out.height_range_source = "given";
  double min_h = q.min_h, max_h = q.max_h;
  const PixelWindow& tile = q.tile;
  const bool from_sift = !q.has_height_range && q.dem == nullptr;
  if (from_sift) {
    // No heights known: the maps from the RPC's whole height range; the disparity range from SIFT below.
    min_h = left.height_off - left.height_scale;
    max_h = left.height_off + left.height_scale;
    out.height_range_source = "SIFT";
  } else if (!q.has_height_range) {
    const DemHeightRange range = HeightRangeFromDem(left, tile, *q.dem, q.geoid, q.dem_margin_m);
    min_h = range.min_h_m;
    max_h = range.max_h_m;
    char text[96];
    std::snprintf(text, sizeof(text), ", %d samples, margin %.1f m", range.samples, q.dem_margin_m);
    out.height_range_source = "DEM " + q.dem_name + (q.geoid_name.empty() ? "" : " + geoid " + q.geoid_name) + text;
  }
  RectifyOptions options = q.options;
  if (from_sift) options.max_disparities = 1 << 30;  // the RPC's range only shapes the maps
  out.rect = ComputeRectification(left, right, tile, min_h, max_h, options, right_image.width(), right_image.height());
  if (from_sift) {
    out.image_matches = SiftMatchesOfTile(left_image, right_image, out.rect, q.sift);
    const std::vector<PointMatch> matches = RectifiedMatches(out.image_matches, out.rect, q.sift.epipolar_threshold_px);
    out.sift_heights = HeightsOfMatches(matches, out.rect, left, right, min_h, max_h);
    const std::vector<double>& heights = out.sift_heights;
    // The tile's own matches: percentiles 1 - 99 inside both RPCs' validity. No support is asked: a
    // tall roof may hold one or two matches, and the job cuts the range at the plan's heights.
    MatchHeightOptions robust = RpcHeightValidity(left, right);
    robust.trim_fraction = 0.01;
    robust.min_support = 0;
    int counted = 0;
    const std::optional<std::array<double, 2>> range = RobustHeightRange(heights, robust, &counted);
    if (static_cast<int>(heights.size()) < q.sift.min_matches || !range) {
      throw Error(ErrorCategory::kNoOverlap, "rectify: only " + std::to_string(heights.size()) +
                                                 " consistent SIFT matches between the tile and the right image "
                                                 "(clouds, water, no texture?): give a height range or a DEM");
    }
    min_h = (*range)[0] - q.dem_margin_m;
    max_h = (*range)[1] + q.dem_margin_m;
    char text[200];
    std::snprintf(text, sizeof(text),
                  "SIFT: %zu consistent matches of %zu, heights p1 - p99 of the %d inside the RPCs' validity with a "
                  "margin of %.1f m",
                  heights.size(), matches.size(), counted, q.dem_margin_m);
    out.height_range_source = text;
    out.rect =
        ComputeRectification(left, right, tile, min_h, max_h, q.options, right_image.width(), right_image.height());
  }
  Rectification& r = out.rect;
  if (!q.crops) return out;
  out.left = ResampleBicubic(left_image, r.left_map, r.width, r.height, &out.left_mask);
  out.right = ResampleBicubic(right_image, r.right_map, r.right_width, r.right_height, &out.right_mask);
  if (q.correct_pointing) {
    // The matches of the heights (this call's or an earlier one's) when most of them agree on the
    // vertical parallax: the same points, found once. Else (few, or mostly false: the heights' SIFT
    // runs on downsampled images) SIFT on the rectified crops.
    const std::vector<PointMatch>* known = from_sift ? &out.image_matches : q.image_matches;
    std::vector<PointMatch> matches;
    if (known) matches = RectifiedMatches(*known, r, q.sift.epipolar_threshold_px);
    const char* matches_from = "the heights' SIFT matches";
    if (!MatchesAgreeOnOneShift(matches, q.sift.min_matches)) {
      matches = SiftMatches(out.left.view(), out.left_mask.view(), out.right.view(), out.right_mask.view(), q.sift);
      matches_from = "SIFT on the rectified crops";
    }
    out.pointing = CorrectPointing(&r, &matches, q.sift);
    out.pointing.matches_from = matches_from;
    if (out.pointing.applied) {
      out.right = ResampleBicubic(right_image, r.right_map, r.right_width, r.right_height, &out.right_mask);
    }
  } else {
    out.pointing.note = "not asked for";
  }
  if (q.left_labels) out.left_labels = ResampleNearest(*q.left_labels, r.left_map, r.width, r.height);
  return out;
}

}  // namespace satstereo
