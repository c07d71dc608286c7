#pragma once

// The SIMD kernels behind RpcModel::ProjectBatch and RpcModel::LocalizeBatch (Google Highway, one
// lane per point, dispatched at run time to the best target of the CPU), with their scalar
// references. Exposed for the tests and benchmarks; applications call the RpcModel batch methods.
//
// The kernels use only IEEE-exact operations (add, subtract, multiply, divide; no fused multiply-add,
// the module is built with -ffp-contract=off) in the same order as the scalar code, so every target
// gives the same bits as the scalar references on every point.

#include <cstddef>
#include <cstdint>
#include <string>

#include "satstereo/rpc/rpc_model.h"

namespace satstereo::rpc_kernels {

// Ground to image, as RpcModel::Project(lon, lat, h) (which is this kernel's scalar reference).
void Project(const RpcModel& rpc, const double* lon_deg, const double* lat_deg, const double* h_m, double* col,
             double* row, std::size_t n);

// Newton iterations on (lon, lat) without step control, from the inverse polynomials when the RPC
// has them (else from the ground offsets). converged[i] is 1 when |Project(lon, lat, h) - (col, row)|
// <= tolerance_px within max_iterations; 0 otherwise (the caller then uses the step-controlled
// RpcModel::Localize). lon/lat of unconverged points are unspecified.
void LocalizeNewton(const RpcModel& rpc, const double* col, const double* row, const double* h_m, double* lon_deg,
                    double* lat_deg, std::uint8_t* converged, std::size_t n, int max_iterations, double tolerance_px);

// The coefficients of d/dx and d/dy of the four RPC cubics (x = normalized longitude, y = latitude),
// in the order of the ten monomials each derivative has (1, y, z, 2x, yz, 3xx, yy, zz, 2xy, 2xz for
// d/dx; 1, x, z, 2y, xz, 2xy, xx, 3yy, zz, 2yz for d/dy). Shared by LocalizeNewton and its reference.
struct GradientCoefficients {
  double samp_num_x[10], samp_num_y[10], samp_den_x[10], samp_den_y[10];
  double line_num_x[10], line_num_y[10], line_den_x[10], line_den_y[10];
};
GradientCoefficients GradientCoefficientsOf(const RpcModel& rpc);

// Scalar reference of LocalizeNewton: the same operations in the same order, one point at a time.
void LocalizeNewtonReference(const RpcModel& rpc, const double* col, const double* row, const double* h_m,
                             double* lon_deg, double* lat_deg, std::uint8_t* converged, std::size_t n,
                             int max_iterations, double tolerance_px);

// The Highway target the kernels dispatch to on this CPU ("AVX3_DL", "AVX3", "AVX2", ...), for
// benchmark reports. (Tests force targets with tests/simd_targets.h.)
std::string CurrentTarget();

}  // namespace satstereo::rpc_kernels
