#pragma once

// Points triangulated with fitted 3x4 projections, moved onto the RPCs themselves.

#include <cstddef>
#include <cstdint>

#include "satstereo/rpc/rpc_model.h"

namespace satstereo::internal {

// Image points in both images and the ground points to refine, structure of arrays.
struct RpcIntersections {
  const double *left_col, *left_row, *right_col, *right_row;
  double *lon_deg, *lat_deg, *h_m;  // in: the start (the fitted projections' intersection); out: refined
  std::uint8_t* ok;                 // out: 0 where the iteration broke down (a non-finite step or point)
  std::size_t n;
};

// Moves each point to the least-squares intersection of its two image points on the RPCs: Gauss-
// Newton on (lon, lat, h) over the four reprojection equations, until the step is below 1e-6 m in
// height and 1e-11 degrees across (at most 6 steps; as far as it got, when finite, after that).
// Points go kChunk at a time: both RPCs are projected a SIMD batch at a time (rpc_kernels::Project),
// and the Jacobian is the one at the chunk's first finite point, kept for all its points and steps (a
// chord method). The points start within a fitted projection's error (a few hundredths of a pixel)
// of the solution and the Jacobian changes by parts in 10^4 over a chunk of a row, so each step
// still divides the error by thousands: two steps reach the tolerance.
void RefineOnRpcs(const RpcModel& left, const RpcModel& right, const RpcIntersections& points);

constexpr std::size_t kRpcIntersectionChunk = 64;

}  // namespace satstereo::internal
