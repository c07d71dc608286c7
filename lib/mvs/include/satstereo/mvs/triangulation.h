#pragma once

// Triangulation of a rectified pair's disparity map: every valid rectified pixel (u, v) with disparity
// d is the correspondence left = L^-1 (u, v), right = R^-1 (u - d, v) in the full images (x_right =
// x_left - d), whose two viewing rays are intersected in one local ENU frame.
//
// The rays come from 3x4 projections fitted to the RPCs over the windows the pixels cover, both in the
// same frame (FitProjection): a closed-form ray per pixel instead of iterative RPC localizations, with
// the fit's residual reported. `refine_on_rpc` then moves each point to the least-squares intersection
// on the RPCs themselves (Gauss-Newton on the four reprojection equations).

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "satstereo/core/image.h"
#include "satstereo/core/schema.h"
#include "satstereo/geo/projected_crs.h"
#include "satstereo/mvs/point_cloud.h"
#include "satstereo/rpc/projection_fit.h"
#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

// A rectified pair: the cameras, the rectifying maps (full-image pixel -> rectified pixel, 3x3,
// affine or projective) and the tile's height range (where the projections are fitted).
struct StereoGeometry {
  const RpcModel* left = nullptr;
  const RpcModel* right = nullptr;
  Eigen::Matrix3d left_map = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d right_map = Eigen::Matrix3d::Identity();
  double min_h_m = 0, max_h_m = 0;
};

// Per-pixel layers on the rectified left grid, each optional (empty = absent).
struct TriangulationLayers {
  ImageView<const std::uint8_t> labels;  // rectified left labels (nearest neighbour)
  ImageView<const float> intensity;      // rectified left image
  ImageView<const float> confidence;     // matching confidence in [0, 1]
};

struct TriangulationOptions {
  double max_residual_m = 1.0, min_intersection_deg = 1.0;
  bool refine_on_rpc = false;
  double rpc_above_fit_px = 0;
  int projection_grid = 11;
  bool Check(std::string* why) const;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"max_residual_m", "m", kAboveZero, kUnbounded,
                "points whose rays pass farther apart are dropped (a vertical parallax the rectification left, or "
                "a wrong match in the left-right check's blind spot)"},
          o.max_residual_m);
    visit(Field{"min_intersection_deg", "deg", 0, 90,
                "points whose rays meet at a smaller angle (below 90) are dropped: their height is noise"},
          o.min_intersection_deg);
    visit(Field{"refine_on_rpc", "", 0, 0, "refine every point on the RPCs, the 3x4 projections only seeding it"},
          o.refine_on_rpc);
    visit(Field{"rpc_above_fit_px", "px", 0, kUnbounded,
                "refine on the RPCs when either projection's fit residual exceeds this; 0: never"},
          o.rpc_above_fit_px);
    visit(Field{"projection_grid", "points", 3, kUnbounded, "virtual points per axis of the projection fits"},
          o.projection_grid);
  }
};

struct TriangulationSummary {
  std::int64_t valid_disparities = 0;  // finite disparities
  std::int64_t triangulated = 0;       // points kept
  std::int64_t dropped_residual = 0;
  std::int64_t dropped_angle = 0;
  std::int64_t dropped_numerical = 0;                // a ray or a refinement that did not resolve
  double left_fit_max_px = 0, right_fit_max_px = 0;  // the projections against the RPCs
  bool refined_on_rpc = false;                       // refine_on_rpc, or rpc_above_fit_px exceeded
  double median_residual_m = 0;                      // over the kept points
  double median_intersection_deg = 0;
  double seconds = 0;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"valid_disparities", "", 0, 0, "finite disparities"}, o.valid_disparities);
    visit(Field{"triangulated", "", 0, 0, "points kept"}, o.triangulated);
    visit(Field{"dropped_residual", "", 0, 0, "rays farther apart than max_residual_m"}, o.dropped_residual);
    visit(Field{"dropped_angle", "", 0, 0, "rays closer than min_angle_deg"}, o.dropped_angle);
    visit(Field{"dropped_numerical", "", 0, 0, "a ray or a refinement that did not resolve"}, o.dropped_numerical);
    visit(Field{"left_fit_max_px", "px", 0, 0, "the left 3x4 projection against its RPC"}, o.left_fit_max_px);
    visit(Field{"right_fit_max_px", "px", 0, 0, "the right one"}, o.right_fit_max_px);
    visit(Field{"on_rpc", "", 0, 0, "the points were refined on the RPCs"}, o.refined_on_rpc);
    visit(Field{"median_residual_m", "m", 0, 0, "over the kept points"}, o.median_residual_m);
    visit(Field{"median_intersection_deg", "deg", 0, 0, "over the kept points"}, o.median_intersection_deg);
    visit(Field{"seconds", "s", 0, 0, "triangulation's time"}, o.seconds);
  }
};

// The two 3x4 projections triangulation intersects: fitted over the full-image windows, in one local
// ENU frame (at the left window's centre), over the heights widened by a tenth of their range plus
// 10 m. Their residuals (FitSummary::max_px) are what a plan certifies. Throws as FitProjection.
struct PairProjections {
  ProjectionFit left, right;
};
PairProjections FitPairProjections(const RpcModel& left, const RpcModel& right, const ImageWindow& left_window,
                                   const ImageWindow& right_window, double min_h_m, double max_h_m,
                                   const TriangulationOptions& options = {});

// Points in the projected CRS `crs`, in row-major pixel order, tagged with `pair_id`; their label is the
// label layer's (kNoLabel without one), intensity 0 and confidence 1 without those layers. A point's
// map coordinates and height come from the job's LocalMapProjection (geo/local_map_projection.h,
// within 1 mm of the exact conversions; measured within micrometres) when its box holds the point,
// else from the exact conversions, as every point refined on the RPCs.
// Deterministic and independent of the thread count. Throws Error(kInvalidInput) for missing cameras,
// bad options, a height range that is empty or layers of another size than the disparity,
// Error(kNumericalFailure) when a projection fit fails.
// `pixels` (optional): for each point, the index v * width + u of the disparity pixel it came from.
PointCloud TriangulateDisparity(const StereoGeometry& geometry, ImageView<const float> disparity,
                                const ProjectedCrs& crs, std::uint16_t pair_id, const TriangulationLayers& layers = {},
                                const TriangulationOptions& options = {}, TriangulationSummary* summary = nullptr,
                                std::vector<std::int32_t>* pixels = nullptr);

}  // namespace satstereo
