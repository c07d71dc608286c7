// Scalar reference of the localization kernel (rpc_kernels.cc): the same operations in the same
// order, one point at a time. (The projection kernel's reference is RpcModel::Project.)

#include <cmath>

#include "satstereo/rpc/rpc_kernels.h"

namespace satstereo::rpc_kernels {

namespace {

double Dot(const double* c, const double* m, int count) {
  double s = 0.0;
  for (int k = 0; k < count; ++k) s = s + c[k] * m[k];
  return s;
}

}  // namespace

GradientCoefficients GradientCoefficientsOf(const RpcModel& rpc) {
  const int x_terms[10] = {1, 4, 5, 7, 10, 11, 12, 13, 14, 17};
  const int y_terms[10] = {2, 4, 6, 8, 10, 12, 14, 15, 16, 18};
  GradientCoefficients g;
  for (int i = 0; i < 10; ++i) {
    g.samp_num_x[i] = rpc.samp.num[x_terms[i]];
    g.samp_num_y[i] = rpc.samp.num[y_terms[i]];
    g.samp_den_x[i] = rpc.samp.den[x_terms[i]];
    g.samp_den_y[i] = rpc.samp.den[y_terms[i]];
    g.line_num_x[i] = rpc.line.num[x_terms[i]];
    g.line_num_y[i] = rpc.line.num[y_terms[i]];
    g.line_den_x[i] = rpc.line.den[x_terms[i]];
    g.line_den_y[i] = rpc.line.den[y_terms[i]];
  }
  return g;
}

void LocalizeNewtonReference(const RpcModel& rpc, const double* col, const double* row, const double* h_m,
                             double* lon_deg, double* lat_deg, std::uint8_t* converged, std::size_t n,
                             int max_iterations, double tolerance_px) {
  const double inv_lon = 1.0 / rpc.lon_scale, inv_lat = 1.0 / rpc.lat_scale, inv_h = 1.0 / rpc.height_scale;
  const double inv_samp = 1.0 / rpc.samp_scale, inv_line = 1.0 / rpc.line_scale;
  const double tolerance2 = tolerance_px * tolerance_px;
  const GradientCoefficients g = GradientCoefficientsOf(rpc);
  const double *snx = g.samp_num_x, *sny = g.samp_num_y, *sdx = g.samp_den_x, *sdy = g.samp_den_y;
  const double *lnx = g.line_num_x, *lny = g.line_num_y, *ldx = g.line_den_x, *ldy = g.line_den_y;
  const bool has_inverse = rpc.inverse_lon.has_value() && rpc.inverse_lat.has_value();

  for (std::size_t i = 0; i < n; ++i) {
    const double z = (h_m[i] - rpc.height_off) * inv_h;
    double lon = rpc.lon_off, lat = rpc.lat_off;
    if (has_inverse) {
      double m[20];
      RpcMonomials((col[i] - rpc.samp_off) * inv_samp, (row[i] - rpc.line_off) * inv_line, z, m);
      const double lon0 =
          Dot(rpc.inverse_lon->num.data(), m, 20) / Dot(rpc.inverse_lon->den.data(), m, 20) * rpc.lon_scale +
          rpc.lon_off;
      const double lat0 =
          Dot(rpc.inverse_lat->num.data(), m, 20) / Dot(rpc.inverse_lat->den.data(), m, 20) * rpc.lat_scale +
          rpc.lat_off;
      if (std::isfinite(lon0) && std::isfinite(lat0)) {
        lon = lon0;
        lat = lat0;
      }
    }
    bool done = false;
    for (int iteration = 0;; ++iteration) {
      const double x = (lon - rpc.lon_off) * inv_lon;
      const double y = (lat - rpc.lat_off) * inv_lat;
      double m[20];
      RpcMonomials(x, y, z, m);
      const double sn = Dot(rpc.samp.num.data(), m, 20), sd = Dot(rpc.samp.den.data(), m, 20);
      const double ln = Dot(rpc.line.num.data(), m, 20), ld = Dot(rpc.line.den.data(), m, 20);
      const double rc = col[i] - (sn / sd * rpc.samp_scale + rpc.samp_off);
      const double rr = row[i] - (ln / ld * rpc.line_scale + rpc.line_off);
      done = done || rc * rc + rr * rr <= tolerance2;
      if (done || iteration == max_iterations) break;
      const double gx[10] = {1.0, y, z, x + x, m[6], 3.0 * m[7], m[8], m[9], m[4] + m[4], m[5] + m[5]};
      const double gy[10] = {1.0, x, z, y + y, m[5], m[4] + m[4], m[7], 3.0 * m[8], m[9], m[6] + m[6]};
      const double kc = rpc.samp_scale / (sd * sd);
      const double kr = rpc.line_scale / (ld * ld);
      const double dc_dlon = (Dot(snx, gx, 10) * sd - sn * Dot(sdx, gx, 10)) * kc * inv_lon;
      const double dc_dlat = (Dot(sny, gy, 10) * sd - sn * Dot(sdy, gy, 10)) * kc * inv_lat;
      const double dr_dlon = (Dot(lnx, gx, 10) * ld - ln * Dot(ldx, gx, 10)) * kr * inv_lon;
      const double dr_dlat = (Dot(lny, gy, 10) * ld - ln * Dot(ldy, gy, 10)) * kr * inv_lat;
      const double det = dc_dlon * dr_dlat - dc_dlat * dr_dlon;
      lon = lon + (dr_dlat * rc - dc_dlat * rr) / det;
      lat = lat + (dc_dlon * rr - dr_dlon * rc) / det;
    }
    lon_deg[i] = lon;
    lat_deg[i] = lat;
    converged[i] = done ? 1 : 0;
  }
}

}  // namespace satstereo::rpc_kernels
