#include "satstereo/rectify/rectification.h"

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "satstereo/core/error.h"

namespace satstereo {

std::vector<PointMatch> VirtualCorrespondences(const RpcModel& left, const RpcModel& right, const PixelWindow& tile,
                                               double min_h, double max_h, int grid, int heights) {
  std::vector<PointMatch> matches;
  matches.reserve(static_cast<std::size_t>(grid) * grid * heights);
  for (int i = 0; i < grid; ++i) {
    for (int j = 0; j < grid; ++j) {
      const double x = tile.x + (tile.width - 1) * (grid == 1 ? 0.5 : static_cast<double>(i) / (grid - 1));
      const double y = tile.y + (tile.height - 1) * (grid == 1 ? 0.5 : static_cast<double>(j) / (grid - 1));
      for (int k = 0; k < heights; ++k) {
        const double h = heights == 1 ? 0.5 * (min_h + max_h) : min_h + (max_h - min_h) * k / (heights - 1);
        double lon, lat;
        left.Localize(x, y, h, &lon, &lat);
        const ImagePoint p = right.Project(lon, lat, h);
        matches.push_back({x, y, p.col, p.row, h});
      }
    }
  }
  return matches;
}

AffineEpipolar FitAffineEpipolar(const std::vector<PointMatch>& matches) {
  if (matches.size() < 4) throw Error(ErrorCategory::kDegenerateGeometry, "affine epipolar fit: fewer than 4 matches");
  Eigen::Vector4d mean = Eigen::Vector4d::Zero();
  for (const PointMatch& m : matches) mean += Eigen::Vector4d(m.x1, m.y1, m.x2, m.y2);
  mean /= static_cast<double>(matches.size());
  Eigen::MatrixXd a(matches.size(), 4);
  for (std::size_t i = 0; i < matches.size(); ++i) {
    a.row(i) = (Eigen::Vector4d(matches[i].x1, matches[i].y1, matches[i].x2, matches[i].y2) - mean).transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::Vector4d s = svd.singularValues();
  // The points lie on a 3-D affine subspace (the tile's plane times the heights): one small singular
  // value. Two mean the heights did not move the right point along a line of their own.
  if (!(s(2) > 1e-6 * s(0))) {
    throw Error(ErrorCategory::kDegenerateGeometry,
                "affine epipolar fit: the heights do not move the right image points (the same image twice, or no "
                "baseline between the views)");
  }
  const Eigen::Vector4d v = svd.matrixV().col(3);
  AffineEpipolar f{v(0), v(1), v(2), v(3), -v.dot(mean)};
  if (!(std::hypot(f.a, f.b) > 1e-6 && std::hypot(f.c, f.d) > 1e-6)) {
    throw Error(ErrorCategory::kDegenerateGeometry, "affine epipolar fit: epipolar lines are not lines in both images");
  }
  return f;
}

bool RectifyOptions::Check(std::string* why) const {
  if (grid < 2 || grid > 100 || heights < 2 || heights > 100) {
    return *why = "grid and heights must be in [2, 100]", false;
  }
  if (!(disparity_margin_px >= 0 && disparity_margin_px < 1000)) return *why = "disparity margin out of range", false;
  if (max_disparities < 1) return *why = "max_disparities must be >= 1", false;
  return true;
}

namespace {
Eigen::Vector2d Apply(const Eigen::Matrix3d& m, double x, double y) {
  return {m(0, 0) * x + m(0, 1) * y + m(0, 2), m(1, 0) * x + m(1, 1) * y + m(1, 2)};
}
}  // namespace

Eigen::Vector2d Rectification::LeftToRectified(double x, double y) const { return Apply(left_map, x, y); }
Eigen::Vector2d Rectification::RightToRectified(double x, double y) const { return Apply(right_map, x, y); }
Eigen::Vector2d Rectification::RectifiedToLeft(double u, double v) const { return Apply(left_map.inverse(), u, v); }
Eigen::Vector2d Rectification::RectifiedToRight(double u, double v) const { return Apply(right_map.inverse(), u, v); }

void SetDisparityRange(Rectification* rect, int min_disparity, int max_disparity, int max_disparities) {
  if (min_disparity > max_disparity) {
    throw Error(ErrorCategory::kInvalidInput, "rectification: empty disparity range [" + std::to_string(min_disparity) +
                                                  ", " + std::to_string(max_disparity) + "]");
  }
  if (max_disparity - min_disparity + 1 > max_disparities) {
    throw Error(ErrorCategory::kOutOfMemoryBudget,
                "rectification: " + std::to_string(max_disparity - min_disparity + 1) + " disparities, more than " +
                    std::to_string(max_disparities));
  }
  Eigen::Matrix3d shift = Eigen::Matrix3d::Identity();
  shift(0, 2) = max_disparity;
  rect->right_map = shift * rect->right_map;
  rect->min_disparity = min_disparity - max_disparity;
  rect->max_disparity = 0;
  rect->width = rect->right_width = rect->tile_box_width + (max_disparity - min_disparity);
}

Rectification ComputeRectification(const RpcModel& left, const RpcModel& right, const PixelWindow& tile, double min_h,
                                   double max_h, const RectifyOptions& options, int right_image_width,
                                   int right_image_height) {
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "rectification options: " + why);
  if (tile.width < 8 || tile.height < 8 || tile.width > 20000 || tile.height > 20000) {
    throw Error(ErrorCategory::kInvalidInput, "rectification: tile " + std::to_string(tile.width) + " x " +
                                                  std::to_string(tile.height) + " is too small or absurd");
  }
  if (!(std::isfinite(min_h) && std::isfinite(max_h) && min_h < max_h && max_h - min_h < 20000)) {
    throw Error(ErrorCategory::kInvalidInput, "rectification: height range [" + std::to_string(min_h) + ", " +
                                                  std::to_string(max_h) + "] is empty, inverted or absurd");
  }
  const std::vector<PointMatch> matches =
      VirtualCorrespondences(left, right, tile, min_h, max_h, options.grid, options.heights);
  if (right_image_width > 0 && right_image_height > 0) {
    int inside = 0;
    for (const PointMatch& m : matches) {
      inside += m.x2 >= 0 && m.y2 >= 0 && m.x2 <= right_image_width - 1 && m.y2 <= right_image_height - 1;
    }
    if (inside == 0) {
      throw Error(ErrorCategory::kNoOverlap, "rectification: the tile does not project into the right image");
    }
  }
  AffineEpipolar f = FitAffineEpipolar(matches);
  // Keep the left image's orientation: its rectified x axis along +x (flip every sign otherwise).
  if (f.b < 0) f = {-f.a, -f.b, -f.c, -f.d, -f.e};
  const double n1 = std::hypot(f.a, f.b);
  // Left: a rotation making the epipolar lines a x1 + b y1 = const horizontal.
  Eigen::Matrix3d l = Eigen::Matrix3d::Identity();
  l << f.b / n1, -f.a / n1, 0, f.a / n1, f.b / n1, 0, 0, 0, 1;
  // Right: a rotation and the zoom that gives y2' = y1' on the constraint, then an affine map of x
  // alone (the epipolar property is kept) that makes the disparity of a constant height constant over
  // the tile: x2'' = (1 + k) x2' + s y2' + t, from the fit x1' - x2' = k x2' + s y2' + t + c h. Views of
  // different incidences see the ground at different scales across the track (cos 12 / cos 37 = 1.22:
  // 270 px of disparity over a 1260 px tile at one height); the height term keeps the parallax out
  // of k, which would otherwise partly absorb it through x2'.
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  r << -f.d / n1, f.c / n1, 0, -f.c / n1, -f.d / n1, -f.e / n1, 0, 0, 1;
  {
    double mean_h = 0;
    for (const PointMatch& m : matches) mean_h += m.h / static_cast<double>(matches.size());
    Eigen::MatrixXd design(matches.size(), 4);
    Eigen::VectorXd rhs(matches.size());
    for (std::size_t i = 0; i < matches.size(); ++i) {
      const Eigen::Vector2d p1 = Apply(l, matches[i].x1, matches[i].y1), p2 = Apply(r, matches[i].x2, matches[i].y2);
      design(i, 0) = p2.x();
      design(i, 1) = p2.y();
      design(i, 2) = 1.0;
      design(i, 3) = matches[i].h - mean_h;
      rhs(i) = p1.x() - p2.x();
    }
    const Eigen::Vector4d kst = design.colPivHouseholderQr().solve(rhs);
    Eigen::Matrix3d x_map = Eigen::Matrix3d::Identity();
    x_map(0, 0) = 1.0 + kst(0);
    x_map(0, 1) = kst(1);
    x_map(0, 2) = kst(2);
    r = x_map * r;
  }
  // The left crop: the tile's rectified bounding box, from (0, 0).
  double min_u = 1e300, max_u = -1e300, min_v = 1e300, max_v = -1e300;
  for (double cx : {static_cast<double>(tile.x), tile.x + tile.width - 1.0}) {
    for (double cy : {static_cast<double>(tile.y), tile.y + tile.height - 1.0}) {
      const Eigen::Vector2d p = Apply(l, cx, cy);
      min_u = std::min(min_u, p.x());
      max_u = std::max(max_u, p.x());
      min_v = std::min(min_v, p.y());
      max_v = std::max(max_v, p.y());
    }
  }
  // Disparities of the virtual correspondences, and their vertical parallax.
  double dmin = 1e300, dmax = -1e300, sum2 = 0, worst = 0;
  for (const PointMatch& m : matches) {
    const Eigen::Vector2d p1 = Apply(l, m.x1, m.y1), p2 = Apply(r, m.x2, m.y2);
    dmin = std::min(dmin, p1.x() - p2.x());
    dmax = std::max(dmax, p1.x() - p2.x());
    const double dy = p1.y() - p2.y();
    sum2 += dy * dy;
    worst = std::max(worst, std::abs(dy));
  }
  const int lo = static_cast<int>(std::floor(dmin - options.disparity_margin_px));
  const int hi = static_cast<int>(std::ceil(dmax + options.disparity_margin_px));
  if (hi - lo + 1 > options.max_disparities) {
    throw Error(ErrorCategory::kOutOfMemoryBudget,
                "rectification: the height range gives " + std::to_string(hi - lo + 1) + " disparities, more than " +
                    std::to_string(options.max_disparities) + "; narrow the height range or the tile");
  }
  Rectification out;
  // Shift the right x so that the largest disparity is 0: disparities are in [lo - hi, 0], and both
  // crops are the tile's box extended to the right by the range's width, so that every left pixel
  // of the tile has all its candidates in the right crop (and the pair has one size).
  Eigen::Matrix3d to_crop = Eigen::Matrix3d::Identity();
  to_crop(0, 2) = -std::floor(min_u);
  to_crop(1, 2) = -std::floor(min_v);
  out.left_map = to_crop * l;
  Eigen::Matrix3d right_shift = Eigen::Matrix3d::Identity();
  right_shift(0, 2) = hi;
  out.right_map = to_crop * right_shift * r;
  out.tile_box_width = static_cast<int>(std::ceil(max_u) - std::floor(min_u)) + 1;
  out.width = out.tile_box_width + (hi - lo);
  out.height = static_cast<int>(std::ceil(max_v) - std::floor(min_v)) + 1;
  out.min_disparity = lo - hi;
  out.max_disparity = 0;
  out.right_width = out.width;
  out.right_height = out.height;
  out.residual_rms_px = std::sqrt(sum2 / static_cast<double>(matches.size()));
  out.residual_max_px = worst;
  out.num_correspondences = static_cast<int>(matches.size());
  out.min_h_m = min_h;
  out.max_h_m = max_h;
  out.tile = tile;
  return out;
}

PixelWindow WindowOfGroundPoints(const RpcModel& rpc, int width, int height, const std::vector<GeodeticPoint>& points,
                                 int min_size) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const GeodeticPoint& g : points) {
    const ImagePoint p = rpc.Project(g.lon_deg, g.lat_deg, g.h_m);
    x0 = std::min(x0, p.col);
    x1 = std::max(x1, p.col);
    y0 = std::min(y0, p.row);
    y1 = std::max(y1, p.row);
  }
  if (!(x0 <= x1 && y0 <= y1)) return {};
  const int ax = std::max(0, static_cast<int>(std::floor(std::max(x0, -1e9))));
  const int ay = std::max(0, static_cast<int>(std::floor(std::max(y0, -1e9))));
  const int bx = std::min(width, static_cast<int>(std::ceil(std::min(x1, 1e9))) + 1);
  const int by = std::min(height, static_cast<int>(std::ceil(std::min(y1, 1e9))) + 1);
  if (bx - ax < min_size || by - ay < min_size) return {};
  return PixelWindow{ax, ay, bx - ax, by - ay};
}

}  // namespace satstereo
