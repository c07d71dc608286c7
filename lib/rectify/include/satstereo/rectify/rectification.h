#pragma once

// Epipolar rectification of an RPC pair on a tile (de Franchis, Meinhardt-Llopis, Michel, Morel,
// Facciolo 2014, "On stereo-rectification of pushbroom images"): on a tile small enough for an affine
// camera, virtual correspondences (a grid of left pixels localized at several heights and projected
// into the right image) determine an affine fundamental matrix; affine rectifying maps (rotation, zoom,
// shear, translation) make its epipolar lines horizontal while keeping the left image's ground
// sampling, and the right's x is scaled to the left's so that a constant height has one disparity
// over the tile (the range then spans the heights, not the views' difference of scale).
//
// Pixel convention: satstereo's (RPC00B: the centre of the first pixel is (0, 0)) in both the full
// images and the rectified crops.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "satstereo/core/pixel_window.h"
#include "satstereo/core/schema.h"
#include "satstereo/geo/geodetic.h"
#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

// The window of an image (width x height) holding the projections of ground points: their bounding box
// widened to whole pixels and clipped to the image; empty (width 0) when less than min_size x min_size
// of it is inside.
PixelWindow WindowOfGroundPoints(const RpcModel& rpc, int width, int height, const std::vector<GeodeticPoint>& points,
                                 int min_size);

// A correspondence (x1, y1) <-> (x2, y2) in full-image pixels, and the height that made it.
struct PointMatch {
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;
  double h = 0;
};

// The grid of left pixels over the tile (grid x grid, corners included) localized at `heights`
// heights evenly spread over [min_h, max_h] and projected into the right image.
std::vector<PointMatch> VirtualCorrespondences(const RpcModel& left, const RpcModel& right, const PixelWindow& tile,
                                               double min_h, double max_h, int grid = 10, int heights = 5);

// The affine epipolar constraint a x1 + b y1 + c x2 + d y2 + e = 0 (an affine fundamental matrix),
// (a, b, c, d) of unit norm, fitted by orthogonal regression (the Gold Standard estimate of Hartley &
// Zisserman, 14.2). Throws Error(kDegenerateGeometry) when the matches do not determine it (the same
// image twice, or views with no parallax between the heights).
struct AffineEpipolar {
  double a = 0, b = 0, c = 0, d = 0, e = 0;
  double Residual(const PointMatch& m) const { return a * m.x1 + b * m.y1 + c * m.x2 + d * m.y2 + e; }
};
AffineEpipolar FitAffineEpipolar(const std::vector<PointMatch>& matches);

struct RectifyOptions {
  int grid = 10;                   // virtual correspondences per tile side
  int heights = 5;                 // and heights
  double disparity_margin_px = 4;  // added on both sides of the range the heights give
  // Refuse ranges wider than this (memory of the matcher): an error, never a silent crop.
  int max_disparities = 1024;
  bool Check(std::string* why) const;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"grid", "", 2, 100, "virtual correspondences per tile side"}, o.grid);
    visit(Field{"heights", "", 2, 100, "heights of the virtual correspondences, from min to max"}, o.heights);
    visit(Field{"disparity_margin_px", "px", 0, 1000, "added on both sides of the range the heights give", "margin"},
          o.disparity_margin_px);
    visit(Field{"max_disparities", "", 1, kUnbounded,
                "ranges wider than this are refused (the matcher's memory): an error, never a silent crop"},
          o.max_disparities);
  }
};

// The rectification of one tile.
struct Rectification {
  // Full-image pixel -> rectified pixel (affine: the last row is 0 0 1).
  Eigen::Matrix3d left_map = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d right_map = Eigen::Matrix3d::Identity();
  // The rectified crops: the tile's bounding box extended to the right by the disparity range's
  // width, the same size for both (kept apart for crops that differ).
  int width = 0, height = 0;
  int right_width = 0, right_height = 0;
  int tile_box_width = 0;  // the width before the extension
  // Disparity x_left - x_right of the rectified crops, both ends included; covers the height range
  // with the margin.
  int min_disparity = 0, max_disparity = 0;
  double residual_rms_px = 0, residual_max_px = 0;  // vertical parallax of the virtual correspondences
  int num_correspondences = 0;
  double min_h_m = 0, max_h_m = 0;
  PixelWindow tile;

  Eigen::Vector2d LeftToRectified(double x, double y) const;
  Eigen::Vector2d RightToRectified(double x, double y) const;
  Eigen::Vector2d RectifiedToLeft(double u, double v) const;
  Eigen::Vector2d RectifiedToRight(double u, double v) const;
};

// Sets the disparity range to [min_disparity, max_disparity] of the current rectified crops (e.g. from
// matches): the right map is shifted so that the range becomes [min - max, 0] and the crops are
// resized. Throws Error(kInvalidInput) for an empty range, Error(kOutOfMemoryBudget) above
// max_disparities.
void SetDisparityRange(Rectification* rect, int min_disparity, int max_disparity, int max_disparities);

// Throws Error(kInvalidInput) for a bad tile, range or options, Error(kNoOverlap) when the tile's
// virtual correspondences fall outside the right image (`right_width` x `right_height` when given,
// > 0), Error(kDegenerateGeometry) as FitAffineEpipolar, Error(kOutOfMemoryBudget) for a range wider
// than max_disparities.
Rectification ComputeRectification(const RpcModel& left, const RpcModel& right, const PixelWindow& tile, double min_h,
                                   double max_h, const RectifyOptions& options = {}, int right_image_width = 0,
                                   int right_image_height = 0);

}  // namespace satstereo
