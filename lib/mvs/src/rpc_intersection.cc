#include "rpc_intersection.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>

#include "satstereo/rpc/rpc_kernels.h"

namespace satstereo::internal {

namespace {

constexpr int kMaxSteps = 6;

// (J^T J)^-1 J^T of the four reprojection equations at (lon, lat, h), or false when singular.
bool StepMatrix(const RpcModel& left, const RpcModel& right, double lon, double lat, double h,
                Eigen::Matrix<double, 3, 4>* step) {
  RpcJacobian jl, jr;
  left.Project(lon, lat, h, &jl);
  right.Project(lon, lat, h, &jr);
  Eigen::Matrix<double, 4, 3> J;
  J << jl.dcol_dlon, jl.dcol_dlat, jl.dcol_dh, jl.drow_dlon, jl.drow_dlat, jl.drow_dh, jr.dcol_dlon, jr.dcol_dlat,
      jr.dcol_dh, jr.drow_dlon, jr.drow_dlat, jr.drow_dh;
  const Eigen::Matrix3d normal = J.transpose() * J;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(normal);
  if (ldlt.info() != Eigen::Success) return false;
  *step = ldlt.solve(J.transpose());
  return step->allFinite();
}

}  // namespace

void RefineOnRpcs(const RpcModel& left, const RpcModel& right, const RpcIntersections& p) {
  constexpr std::size_t kChunk = kRpcIntersectionChunk;
  std::array<double, kChunk> lon, lat, h, lc, lr, rc, rr;
  std::array<bool, kChunk> active;
  for (std::size_t begin = 0; begin < p.n; begin += kChunk) {
    const std::size_t n = std::min(kChunk, p.n - begin);
    std::uint8_t* ok = p.ok + begin;
    // The Jacobian at the chunk's first finite point.
    std::size_t first = begin;
    while (first < begin + n &&
           !(std::isfinite(p.lon_deg[first]) && std::isfinite(p.lat_deg[first]) && std::isfinite(p.h_m[first]))) {
      ++first;
    }
    Eigen::Matrix<double, 3, 4> step_matrix;
    const bool solvable =
        first < begin + n && StepMatrix(left, right, p.lon_deg[first], p.lat_deg[first], p.h_m[first], &step_matrix);
    for (std::size_t i = 0; i < n; ++i) {
      lon[i] = p.lon_deg[begin + i];
      lat[i] = p.lat_deg[begin + i];
      h[i] = p.h_m[begin + i];
      active[i] = solvable;
      ok[i] = solvable ? 1 : 0;
    }
    for (int s = 0; s < kMaxSteps && std::find(active.begin(), active.begin() + n, true) != active.begin() + n; ++s) {
      rpc_kernels::Project(left, lon.data(), lat.data(), h.data(), lc.data(), lr.data(), n);
      rpc_kernels::Project(right, lon.data(), lat.data(), h.data(), rc.data(), rr.data(), n);
      for (std::size_t i = 0; i < n; ++i) {
        if (!active[i]) continue;
        const std::size_t k = begin + i;
        const Eigen::Vector4d r(lc[i] - p.left_col[k], lr[i] - p.left_row[k], rc[i] - p.right_col[k],
                                rr[i] - p.right_row[k]);
        const Eigen::Vector3d step = -(step_matrix * r);
        if (!step.allFinite()) {
          active[i] = false;
          ok[i] = 0;
          continue;
        }
        lon[i] += step(0);
        lat[i] += step(1);
        h[i] += step(2);
        if (std::abs(step(2)) < 1e-6 && std::abs(step(0)) + std::abs(step(1)) < 1e-11) active[i] = false;
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (ok[i] && !std::isfinite(h[i])) ok[i] = 0;
      p.lon_deg[begin + i] = lon[i];
      p.lat_deg[begin + i] = lat[i];
      p.h_m[begin + i] = h[i];
    }
  }
}

}  // namespace satstereo::internal
