// Highway kernels for batch RPC projection and localization: one lane per point. Compiled once per
// x86 target (foreach_target.h re-includes this file), dispatched at run time.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "rpc_kernels.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>
#include <array>

#include "satstereo/rpc/rpc_kernels.h"

HWY_BEFORE_NAMESPACE();
namespace satstereo::rpc_kernels::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;

// The 20 RPC00B monomials, with the products grouped exactly as RpcMonomials() writes them.
HWY_INLINE void Monomials(V x, V y, V z, V m[20]) {
  const D d;
  m[0] = hn::Set(d, 1.0);
  m[1] = x;
  m[2] = y;
  m[3] = z;
  m[4] = hn::Mul(x, y);
  m[5] = hn::Mul(x, z);
  m[6] = hn::Mul(y, z);
  m[7] = hn::Mul(x, x);
  m[8] = hn::Mul(y, y);
  m[9] = hn::Mul(z, z);
  m[10] = hn::Mul(m[4], z);  // (x y) z
  m[11] = hn::Mul(m[7], x);  // (x x) x
  m[12] = hn::Mul(m[4], y);  // (x y) y
  m[13] = hn::Mul(m[5], z);  // (x z) z
  m[14] = hn::Mul(m[7], y);  // (x x) y
  m[15] = hn::Mul(m[8], y);  // (y y) y
  m[16] = hn::Mul(m[6], z);  // (y z) z
  m[17] = hn::Mul(m[7], z);  // (x x) z
  m[18] = hn::Mul(m[8], z);  // (y y) z
  m[19] = hn::Mul(m[9], z);  // (z z) z
}

// sum_k c[k] m[k] from 0, left to right (as Dot20 in rpc_model.cc).
template <int K>
HWY_INLINE V Dot(const double* c, const V* m) {
  const D d;
  V s = hn::Zero(d);
  for (int k = 0; k < K; ++k) s = hn::Add(s, hn::Mul(hn::Set(d, c[k]), m[k]));
  return s;
}

// d m / dx and d m / dy for the 10 monomials that depend on x (resp. y).
HWY_INLINE void GradientMonomials(V x, V y, const V m[20], V gx[10], V gy[10]) {
  const D d;
  const V one = hn::Set(d, 1.0), three = hn::Set(d, 3.0);
  gx[0] = one;
  gx[1] = y;
  gx[2] = m[3];                  // z
  gx[3] = hn::Add(x, x);         // 2x
  gx[4] = m[6];                  // yz
  gx[5] = hn::Mul(three, m[7]);  // 3xx
  gx[6] = m[8];                  // yy
  gx[7] = m[9];                  // zz
  gx[8] = hn::Add(m[4], m[4]);   // 2xy
  gx[9] = hn::Add(m[5], m[5]);   // 2xz
  gy[0] = one;
  gy[1] = x;
  gy[2] = m[3];                  // z
  gy[3] = hn::Add(y, y);         // 2y
  gy[4] = m[5];                  // xz
  gy[5] = hn::Add(m[4], m[4]);   // 2xy
  gy[6] = m[7];                  // xx
  gy[7] = hn::Mul(three, m[8]);  // 3yy
  gy[8] = m[9];                  // zz
  gy[9] = hn::Add(m[6], m[6]);   // 2yz
}

// Runs `body(offset, count)` on full vectors, then once on a padded copy of the tail so that every
// point goes through the same vector code.
template <class Body>
HWY_INLINE void ForEachVector(std::size_t n, Body&& body) {
  const D d;
  const std::size_t lanes = hn::Lanes(d);
  std::size_t i = 0;
  for (; i + lanes <= n; i += lanes) body(i, lanes);
  if (i < n) body(i, n - i);
}

// The four RPC00B sums of one projection (sample and line numerators and denominators), the four
// accumulation chains interleaved, each still summed left to right from 0 as Dot20 does.
struct ProjectionSums {
  V sn, sd, ln, ld;
};
template <int U>
HWY_INLINE void Sums(const RpcModel& rpc, const V* x, const V* y, const V* z, ProjectionSums* out) {
  const D d;
  V m[U][20];
  for (int u = 0; u < U; ++u) {
    Monomials(x[u], y[u], z[u], m[u]);
    out[u].sn = out[u].sd = out[u].ln = out[u].ld = hn::Zero(d);
  }
  for (int k = 0; k < 20; ++k) {
    const V csn = hn::Set(d, rpc.samp.num[k]), csd = hn::Set(d, rpc.samp.den[k]);
    const V cln = hn::Set(d, rpc.line.num[k]), cld = hn::Set(d, rpc.line.den[k]);
    for (int u = 0; u < U; ++u) {
      out[u].sn = hn::Add(out[u].sn, hn::Mul(csn, m[u][k]));
      out[u].sd = hn::Add(out[u].sd, hn::Mul(csd, m[u][k]));
      out[u].ln = hn::Add(out[u].ln, hn::Mul(cln, m[u][k]));
      out[u].ld = hn::Add(out[u].ld, hn::Mul(cld, m[u][k]));
    }
  }
}

void ProjectKernel(const RpcModel& rpc, const double* lon, const double* lat, const double* h, double* col, double* row,
                   std::size_t n) {
  const D d;
  const std::size_t lanes = hn::Lanes(d);
  const V lon_off = hn::Set(d, rpc.lon_off), lat_off = hn::Set(d, rpc.lat_off), h_off = hn::Set(d, rpc.height_off);
  const V inv_lon = hn::Set(d, 1.0 / rpc.lon_scale), inv_lat = hn::Set(d, 1.0 / rpc.lat_scale),
          inv_h = hn::Set(d, 1.0 / rpc.height_scale);
  const V samp_scale = hn::Set(d, rpc.samp_scale), samp_off = hn::Set(d, rpc.samp_off);
  const V line_scale = hn::Set(d, rpc.line_scale), line_off = hn::Set(d, rpc.line_off);
  // U vectors at once: 4 U independent accumulation chains keep the floating-point pipes busy.
  constexpr int kUnroll = 2;
  auto project = [&]<int U>(const double* in_lon, const double* in_lat, const double* in_h, double* out_col,
                            double* out_row) {
    V x[U], y[U], z[U];
    for (int u = 0; u < U; ++u) {
      x[u] = hn::Mul(hn::Sub(hn::LoadU(d, in_lon + u * lanes), lon_off), inv_lon);
      y[u] = hn::Mul(hn::Sub(hn::LoadU(d, in_lat + u * lanes), lat_off), inv_lat);
      z[u] = hn::Mul(hn::Sub(hn::LoadU(d, in_h + u * lanes), h_off), inv_h);
    }
    ProjectionSums sums[U];
    Sums<U>(rpc, x, y, z, sums);
    for (int u = 0; u < U; ++u) {
      hn::StoreU(hn::Add(hn::Mul(hn::Div(sums[u].sn, sums[u].sd), samp_scale), samp_off), d, out_col + u * lanes);
      hn::StoreU(hn::Add(hn::Mul(hn::Div(sums[u].ln, sums[u].ld), line_scale), line_off), d, out_row + u * lanes);
    }
  };
  std::size_t i = 0;
  for (; i + kUnroll * lanes <= n; i += kUnroll * lanes) {
    project.template operator()<kUnroll>(lon + i, lat + i, h + i, col + i, row + i);
  }
  for (; i + lanes <= n; i += lanes) project.template operator()<1>(lon + i, lat + i, h + i, col + i, row + i);
  if (i < n) {
    // The tail through the same vector code, padded with copies of the last point.
    const std::size_t count = n - i;
    HWY_ALIGN double buffer[5][HWY_MAX_BYTES / sizeof(double)];
    for (std::size_t k = 0; k < lanes; ++k) {
      const std::size_t j = i + std::min(k, count - 1);
      buffer[0][k] = lon[j];
      buffer[1][k] = lat[j];
      buffer[2][k] = h[j];
    }
    project.template operator()<1>(buffer[0], buffer[1], buffer[2], buffer[3], buffer[4]);
    for (std::size_t k = 0; k < count; ++k) col[i + k] = buffer[3][k];
    for (std::size_t k = 0; k < count; ++k) row[i + k] = buffer[4][k];
  }
}

void LocalizeNewtonKernel(const RpcModel& rpc, const double* col, const double* row, const double* h, double* lon,
                          double* lat, std::uint8_t* converged, std::size_t n, int max_iterations,
                          double tolerance_px) {
  const D d;
  const std::size_t lanes = hn::Lanes(d);
  const V lon_off = hn::Set(d, rpc.lon_off), lat_off = hn::Set(d, rpc.lat_off), h_off = hn::Set(d, rpc.height_off);
  const V lon_scale = hn::Set(d, rpc.lon_scale), lat_scale = hn::Set(d, rpc.lat_scale);
  const V inv_lon = hn::Set(d, 1.0 / rpc.lon_scale), inv_lat = hn::Set(d, 1.0 / rpc.lat_scale),
          inv_h = hn::Set(d, 1.0 / rpc.height_scale);
  const V samp_scale = hn::Set(d, rpc.samp_scale), samp_off = hn::Set(d, rpc.samp_off);
  const V line_scale = hn::Set(d, rpc.line_scale), line_off = hn::Set(d, rpc.line_off);
  const V inv_samp = hn::Set(d, 1.0 / rpc.samp_scale), inv_line = hn::Set(d, 1.0 / rpc.line_scale);
  const V tolerance2 = hn::Set(d, tolerance_px * tolerance_px);
  const GradientCoefficients g = GradientCoefficientsOf(rpc);
  const double *snx = g.samp_num_x, *sny = g.samp_num_y, *sdx = g.samp_den_x, *sdy = g.samp_den_y;
  const double *lnx = g.line_num_x, *lny = g.line_num_y, *ldx = g.line_den_x, *ldy = g.line_den_y;
  const bool has_inverse = rpc.inverse_lon.has_value() && rpc.inverse_lat.has_value();

  HWY_ALIGN double buffer[5][HWY_MAX_BYTES / sizeof(double)];
  ForEachVector(n, [&](std::size_t i, std::size_t count) {
    V vcol, vrow, vh;
    if (count == lanes) {
      vcol = hn::LoadU(d, col + i);
      vrow = hn::LoadU(d, row + i);
      vh = hn::LoadU(d, h + i);
    } else {
      for (std::size_t k = 0; k < lanes; ++k) {
        const std::size_t j = i + std::min(k, count - 1);
        buffer[0][k] = col[j];
        buffer[1][k] = row[j];
        buffer[2][k] = h[j];
      }
      vcol = hn::Load(d, buffer[0]);
      vrow = hn::Load(d, buffer[1]);
      vh = hn::Load(d, buffer[2]);
    }
    const V z = hn::Mul(hn::Sub(vh, h_off), inv_h);
    V vlon = lon_off, vlat = lat_off;
    if (has_inverse) {
      V m[20];
      Monomials(hn::Mul(hn::Sub(vcol, samp_off), inv_samp), hn::Mul(hn::Sub(vrow, line_off), inv_line), z, m);
      const V lon0 = hn::Add(
          hn::Mul(hn::Div(Dot<20>(rpc.inverse_lon->num.data(), m), Dot<20>(rpc.inverse_lon->den.data(), m)), lon_scale),
          lon_off);
      const V lat0 = hn::Add(
          hn::Mul(hn::Div(Dot<20>(rpc.inverse_lat->num.data(), m), Dot<20>(rpc.inverse_lat->den.data(), m)), lat_scale),
          lat_off);
      const auto finite = hn::And(hn::IsFinite(lon0), hn::IsFinite(lat0));
      vlon = hn::IfThenElse(finite, lon0, lon_off);
      vlat = hn::IfThenElse(finite, lat0, lat_off);
    }
    auto done = hn::FirstN(d, 0);
    for (int iteration = 0;; ++iteration) {
      const V x = hn::Mul(hn::Sub(vlon, lon_off), inv_lon);
      const V y = hn::Mul(hn::Sub(vlat, lat_off), inv_lat);
      V m[20], gx[10], gy[10];
      Monomials(x, y, z, m);
      ProjectionSums sums;
      Sums<1>(rpc, &x, &y, &z, &sums);
      const V sn = sums.sn, sd = sums.sd, ln = sums.ln, ld = sums.ld;
      const V rc = hn::Sub(vcol, hn::Add(hn::Mul(hn::Div(sn, sd), samp_scale), samp_off));
      const V rr = hn::Sub(vrow, hn::Add(hn::Mul(hn::Div(ln, ld), line_scale), line_off));
      const V error2 = hn::Add(hn::Mul(rc, rc), hn::Mul(rr, rr));
      done = hn::Or(done, hn::Le(error2, tolerance2));
      if (hn::AllTrue(d, done) || iteration == max_iterations) break;
      GradientMonomials(x, y, m, gx, gy);
      // Pixels per degree: d(n/d) = (n' d - n d') / d^2, times the image scale and 1 / ground scale.
      const V kc = hn::Div(samp_scale, hn::Mul(sd, sd));
      const V kr = hn::Div(line_scale, hn::Mul(ld, ld));
      const V dc_dlon =
          hn::Mul(hn::Mul(hn::Sub(hn::Mul(Dot<10>(snx, gx), sd), hn::Mul(sn, Dot<10>(sdx, gx))), kc), inv_lon);
      const V dc_dlat =
          hn::Mul(hn::Mul(hn::Sub(hn::Mul(Dot<10>(sny, gy), sd), hn::Mul(sn, Dot<10>(sdy, gy))), kc), inv_lat);
      const V dr_dlon =
          hn::Mul(hn::Mul(hn::Sub(hn::Mul(Dot<10>(lnx, gx), ld), hn::Mul(ln, Dot<10>(ldx, gx))), kr), inv_lon);
      const V dr_dlat =
          hn::Mul(hn::Mul(hn::Sub(hn::Mul(Dot<10>(lny, gy), ld), hn::Mul(ln, Dot<10>(ldy, gy))), kr), inv_lat);
      const V det = hn::Sub(hn::Mul(dc_dlon, dr_dlat), hn::Mul(dc_dlat, dr_dlon));
      const V step_lon = hn::Div(hn::Sub(hn::Mul(dr_dlat, rc), hn::Mul(dc_dlat, rr)), det);
      const V step_lat = hn::Div(hn::Sub(hn::Mul(dc_dlon, rr), hn::Mul(dr_dlon, rc)), det);
      vlon = hn::IfThenElse(done, vlon, hn::Add(vlon, step_lon));
      vlat = hn::IfThenElse(done, vlat, hn::Add(vlat, step_lat));
    }
    const V flag = hn::IfThenElseZero(done, hn::Set(d, 1.0));
    if (count == lanes) {
      hn::StoreU(vlon, d, lon + i);
      hn::StoreU(vlat, d, lat + i);
    }
    hn::Store(flag, d, buffer[3]);
    for (std::size_t k = 0; k < count; ++k) converged[i + k] = buffer[3][k] != 0.0 ? 1 : 0;
    if (count != lanes) {
      hn::Store(vlon, d, buffer[3]);
      hn::Store(vlat, d, buffer[4]);
      for (std::size_t k = 0; k < count; ++k) lon[i + k] = buffer[3][k];
      for (std::size_t k = 0; k < count; ++k) lat[i + k] = buffer[4][k];
    }
  });
}

}  // namespace satstereo::rpc_kernels::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace satstereo::rpc_kernels {

HWY_EXPORT(ProjectKernel);
HWY_EXPORT(LocalizeNewtonKernel);

void Project(const RpcModel& rpc, const double* lon_deg, const double* lat_deg, const double* h_m, double* col,
             double* row, std::size_t n) {
  HWY_DYNAMIC_DISPATCH(ProjectKernel)(rpc, lon_deg, lat_deg, h_m, col, row, n);
}

void LocalizeNewton(const RpcModel& rpc, const double* col, const double* row, const double* h_m, double* lon_deg,
                    double* lat_deg, std::uint8_t* converged, std::size_t n, int max_iterations, double tolerance_px) {
  HWY_DYNAMIC_DISPATCH(LocalizeNewtonKernel)
  (rpc, col, row, h_m, lon_deg, lat_deg, converged, n, max_iterations, tolerance_px);
}

std::string CurrentTarget() {
  const std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();
  return targets.empty() ? std::string() : hwy::TargetName(targets.front());
}

}  // namespace satstereo::rpc_kernels
#endif  // HWY_ONCE
