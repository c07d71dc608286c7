#include "satstereo/rectify/rectify_tile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "satstereo/core/error.h"
#include "satstereo/geo/geoid.h"
#include "satstereo/rectify/ground_truth_disparity.h"
#include "satstereo/rectify/resample.h"

namespace satstereo {

namespace {

// SIFT matches between the tile of the left image and the part of the right image it can map to,
// in the rectified coordinates of `rect` (epipolar-filtered there).
std::vector<PointMatch> SiftMatchesOfTile(const RasterDataset& left_image, const RasterDataset& right_image,
                                          const Rectification& rect, const SiftMatchOptions& options) {
  const TileWindow& t = rect.tile;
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
  const Image<std::uint16_t> l = left_image.ReadAs<std::uint16_t>(1, PixelWindow{t.x, t.y, t.width, t.height});
  const Image<std::uint16_t> r = right_image.ReadAs<std::uint16_t>(1, PixelWindow{ax, ay, bx - ax, by - ay});
  SiftMatchOptions raw = options;
  raw.epipolar_threshold_px = 1e9;  // unrectified: the filter runs in rectified coordinates below
  std::vector<PointMatch> out;
  for (PointMatch m : SiftMatches(l.view(), {}, r.view(), {}, raw)) {
    const Eigen::Vector2d a = rect.LeftToRectified(m.x1 + t.x, m.y1 + t.y);
    const Eigen::Vector2d b = rect.RightToRectified(m.x2 + ax, m.y2 + ay);
    if (std::abs(b.y() - a.y()) >= options.epipolar_threshold_px) continue;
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
    const Eigen::Vector2d p = r.RectifiedToLeft(m.x1, m.y1);
    double disparity[2];
    for (int e = 0; e < 2; ++e) {
      const double h = e == 0 ? h0 : h1;
      double lon, lat;
      left.Localize(p.x(), p.y(), h, &lon, &lat);
      const ImagePoint q2 = right.Project(lon, lat, h);
      disparity[e] = m.x1 - r.RightToRectified(q2.col, q2.row).x();
    }
    if (std::abs(disparity[1] - disparity[0]) < 1e-9) continue;
    heights.push_back(h0 + (m.x1 - m.x2 - disparity[0]) / (disparity[1] - disparity[0]) * (h1 - h0));
  }
  std::sort(heights.begin(), heights.end());
  return heights;
}

}  // namespace

RectifiedTile RectifyTile(const RasterDataset& left_image, const RasterDataset& right_image, const RpcModel& left,
                          const RpcModel& right, const TileRectifyRequest& q) {
  RectifiedTile out;
  out.height_range_source = "given";
  double min_h = q.min_h, max_h = q.max_h;
  const TileWindow& tile = q.tile;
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
    const std::vector<PointMatch> matches = SiftMatchesOfTile(left_image, right_image, out.rect, q.sift);
    const std::vector<double> heights = HeightsOfMatches(matches, out.rect, left, right, min_h, max_h);
    if (static_cast<int>(heights.size()) < q.sift.min_matches) {
      throw Error(ErrorCategory::kNoOverlap, "rectify: only " + std::to_string(heights.size()) +
                                                 " consistent SIFT matches between the tile and the right image "
                                                 "(clouds, water, no texture?): give a height range or a DEM");
    }
    auto at = [&](double f) {
      return heights[std::min(heights.size() - 1, static_cast<std::size_t>(f * heights.size()))];
    };
    min_h = at(0.01) - q.dem_margin_m;
    max_h = at(0.99) + q.dem_margin_m;
    char text[160];
    std::snprintf(text, sizeof(text), "SIFT: %zu consistent matches of %zu, heights p1 - p99 with a margin of %.1f m",
                  heights.size(), matches.size(), q.dem_margin_m);
    out.height_range_source = text;
    out.rect =
        ComputeRectification(left, right, tile, min_h, max_h, q.options, right_image.width(), right_image.height());
  }
  Rectification& r = out.rect;
  if (!q.crops) return out;
  out.left = ResampleBicubic(left_image, r.left_map, r.width, r.height, &out.left_mask);
  out.right = ResampleBicubic(right_image, r.right_map, r.right_width, r.right_height, &out.right_mask);
  if (q.correct_pointing) {
    std::vector<PointMatch> matches =
        SiftMatches(out.left.view(), out.left_mask.view(), out.right.view(), out.right_mask.view(), q.sift);
    out.pointing = CorrectPointing(&r, &matches, q.sift);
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
