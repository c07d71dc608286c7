#include "satstereo/rpc/rpc_model.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "satstereo/core/error.h"
#include "satstereo/rpc/rpc_kernels.h"

namespace satstereo {

void RpcMonomials(double x, double y, double z, double m[20]) {
  m[0] = 1.0;
  m[1] = x;
  m[2] = y;
  m[3] = z;
  m[4] = x * y;
  m[5] = x * z;
  m[6] = y * z;
  m[7] = x * x;
  m[8] = y * y;
  m[9] = z * z;
  m[10] = x * y * z;
  m[11] = x * x * x;
  m[12] = x * y * y;
  m[13] = x * z * z;
  m[14] = x * x * y;
  m[15] = y * y * y;
  m[16] = y * z * z;
  m[17] = x * x * z;
  m[18] = y * y * z;
  m[19] = z * z * z;
}

namespace {

constexpr long long kBatchBlock = 1024;  // points per OpenMP work item (8 KiB per array: stays in L1)

double Dot20(const std::array<double, 20>& c, const double m[20]) {
  double s = 0.0;
  for (int i = 0; i < 20; ++i) s += c[i] * m[i];
  return s;
}

// Derivatives of the 20 monomials with respect to x, y and z.
void MonomialGradients(double x, double y, double z, double dx[20], double dy[20], double dz[20]) {
  const double d_x[20] = {0,     1,         0,     0,     y,         z, 0, 2 * x,     0, 0,
                          y * z, 3 * x * x, y * y, z * z, 2 * x * y, 0, 0, 2 * x * z, 0, 0};
  const double d_y[20] = {0,     0, 1,         0, x,     0,         z,     0, 2 * y,     0,
                          x * z, 0, 2 * x * y, 0, x * x, 3 * y * y, z * z, 0, 2 * y * z, 0};
  const double d_z[20] = {0,     0, 0, 1,         0, x, y,         0,     0,     2 * z,
                          x * y, 0, 0, 2 * x * z, 0, 0, 2 * y * z, x * x, y * y, 3 * z * z};
  for (int i = 0; i < 20; ++i) {
    dx[i] = d_x[i];
    dy[i] = d_y[i];
    dz[i] = d_z[i];
  }
}

std::string PixelText(double col, double row, double h) {
  char buffer[128];
  std::snprintf(buffer, sizeof(buffer), "pixel (col %.3f, row %.3f) at height %.2f m", col, row, h);
  return buffer;
}

}  // namespace

double RationalPolynomial::Evaluate(double x, double y, double z) const {
  double m[20];
  RpcMonomials(x, y, z, m);
  return Dot20(num, m) / Dot20(den, m);
}

// Normalization multiplies by the reciprocal scale, as the batch kernels do (bit-identical results).
ImagePoint RpcModel::Project(double lon_deg, double lat_deg, double h_m) const {
  const double x = (lon_deg - lon_off) * (1.0 / lon_scale);
  const double y = (lat_deg - lat_off) * (1.0 / lat_scale);
  const double z = (h_m - height_off) * (1.0 / height_scale);
  double m[20];
  RpcMonomials(x, y, z, m);
  return ImagePoint{Dot20(samp.num, m) / Dot20(samp.den, m) * samp_scale + samp_off,
                    Dot20(line.num, m) / Dot20(line.den, m) * line_scale + line_off};
}

ImagePoint RpcModel::Project(double lon_deg, double lat_deg, double h_m, RpcJacobian* jacobian) const {
  const double x = (lon_deg - lon_off) * (1.0 / lon_scale);
  const double y = (lat_deg - lat_off) * (1.0 / lat_scale);
  const double z = (h_m - height_off) * (1.0 / height_scale);
  double m[20], dx[20], dy[20], dz[20];
  RpcMonomials(x, y, z, m);
  MonomialGradients(x, y, z, dx, dy, dz);
  // d(n/d) = (n' d - n d') / d^2, then the chain rule through the normalizations.
  auto ratio = [&](const RationalPolynomial& p, double scale, double* dvx, double* dvy, double* dvz) {
    const double n = Dot20(p.num, m), d = Dot20(p.den, m);
    const double inv_d2 = 1.0 / (d * d);
    *dvx = (Dot20(p.num, dx) * d - n * Dot20(p.den, dx)) * inv_d2 * scale / lon_scale;
    *dvy = (Dot20(p.num, dy) * d - n * Dot20(p.den, dy)) * inv_d2 * scale / lat_scale;
    *dvz = (Dot20(p.num, dz) * d - n * Dot20(p.den, dz)) * inv_d2 * scale / height_scale;
    return n / d;
  };
  ImagePoint p;
  p.col =
      ratio(samp, samp_scale, &jacobian->dcol_dlon, &jacobian->dcol_dlat, &jacobian->dcol_dh) * samp_scale + samp_off;
  p.row =
      ratio(line, line_scale, &jacobian->drow_dlon, &jacobian->drow_dlat, &jacobian->drow_dh) * line_scale + line_off;
  return p;
}

void RpcModel::Localize(double col, double row, double h_m, double* lon_deg, double* lat_deg,
                        const LocalizeOptions& options) const {
  if (!std::isfinite(col) || !std::isfinite(row) || !std::isfinite(h_m)) {
    throw Error(ErrorCategory::kInvalidInput, source + ": cannot localize non-finite " + PixelText(col, row, h_m));
  }
  double lon = lon_off, lat = lat_off;
  if (inverse_lon && inverse_lat) {
    const double x = (col - samp_off) * (1.0 / samp_scale);
    const double y = (row - line_off) * (1.0 / line_scale);
    const double z = (h_m - height_off) * (1.0 / height_scale);
    const double lon0 = inverse_lon->Evaluate(x, y, z) * lon_scale + lon_off;
    const double lat0 = inverse_lat->Evaluate(x, y, z) * lat_scale + lat_off;
    if (std::isfinite(lon0) && std::isfinite(lat0)) {
      lon = lon0;
      lat = lat0;
    }
  }
  // Newton on (lon, lat) with step halving: the residual must shrink at every accepted step, which
  // keeps the iteration from wandering off the polynomials' domain on strongly curved RPCs.
  RpcJacobian j;
  ImagePoint p = Project(lon, lat, h_m, &j);
  double error = std::hypot(p.col - col, p.row - row);
  for (int iteration = 0; iteration < options.max_iterations && error > options.tolerance_px; ++iteration) {
    const double det = j.dcol_dlon * j.drow_dlat - j.dcol_dlat * j.drow_dlon;
    if (!std::isfinite(det) || det == 0.0) break;
    const double rc = col - p.col, rr = row - p.row;
    double step_lon = (j.drow_dlat * rc - j.dcol_dlat * rr) / det;
    double step_lat = (-j.drow_dlon * rc + j.dcol_dlon * rr) / det;
    bool improved = false;
    for (int halving = 0; halving < 20; ++halving) {
      RpcJacobian j_try;
      const ImagePoint p_try = Project(lon + step_lon, lat + step_lat, h_m, &j_try);
      const double e_try = std::hypot(p_try.col - col, p_try.row - row);
      if (std::isfinite(e_try) && e_try < error) {
        lon += step_lon;
        lat += step_lat;
        p = p_try;
        j = j_try;
        error = e_try;
        improved = true;
        break;
      }
      step_lon *= 0.5;
      step_lat *= 0.5;
    }
    if (!improved) break;
  }
  if (!(error <= options.tolerance_px)) {
    char residual[64];
    std::snprintf(residual, sizeof(residual), "%.3g px", error);
    throw Error(ErrorCategory::kNumericalFailure, source + ": localization of " + PixelText(col, row, h_m) +
                                                      " did not converge (residual " + residual + ")");
  }
  *lon_deg = lon;
  *lat_deg = lat;
}

void RpcModel::ProjectBatch(std::span<const double> lon_deg, std::span<const double> lat_deg,
                            std::span<const double> h_m, std::span<double> col, std::span<double> row) const {
  const std::size_t n = lon_deg.size();
  if (lat_deg.size() != n || h_m.size() != n || col.size() != n || row.size() != n) {
    throw Error(ErrorCategory::kInvalidInput, "RpcModel::ProjectBatch: arrays of different sizes");
  }
  // OpenMP splits blocks across threads; the Highway kernel runs one SIMD lane per point.
  const long long count = static_cast<long long>(n);
#pragma omp parallel for schedule(static)
  for (long long begin = 0; begin < count; begin += kBatchBlock) {
    const std::size_t size = static_cast<std::size_t>(std::min(count - begin, kBatchBlock));
    rpc_kernels::Project(*this, &lon_deg[begin], &lat_deg[begin], &h_m[begin], &col[begin], &row[begin], size);
  }
}

std::size_t RpcModel::LocalizeBatch(std::span<const double> col, std::span<const double> row,
                                    std::span<const double> h_m, std::span<double> lon_deg, std::span<double> lat_deg,
                                    const LocalizeOptions& options) const {
  const std::size_t n = col.size();
  if (row.size() != n || h_m.size() != n || lon_deg.size() != n || lat_deg.size() != n) {
    throw Error(ErrorCategory::kInvalidInput, "RpcModel::LocalizeBatch: arrays of different sizes");
  }
  long long failures = 0;
  const long long count = static_cast<long long>(n);
#pragma omp parallel for schedule(static) reduction(+ : failures)
  for (long long begin = 0; begin < count; begin += kBatchBlock) {
    const std::size_t size = static_cast<std::size_t>(std::min(count - begin, kBatchBlock));
    std::uint8_t converged[kBatchBlock];
    // Plain Newton in SIMD first; the few points it does not settle go through the step-controlled
    // scalar Localize (and come out NaN if that fails too).
    rpc_kernels::LocalizeNewton(*this, &col[begin], &row[begin], &h_m[begin], &lon_deg[begin], &lat_deg[begin],
                                converged, size, options.max_iterations, options.tolerance_px);
    for (std::size_t k = 0; k < size; ++k) {
      if (converged[k]) continue;
      const std::size_t i = static_cast<std::size_t>(begin) + k;
      try {
        Localize(col[i], row[i], h_m[i], &lon_deg[i], &lat_deg[i], options);
      } catch (const Error&) {
        lon_deg[i] = lat_deg[i] = std::nan("");
        ++failures;
      }
    }
  }
  return static_cast<std::size_t>(failures);
}

RpcModel RpcModel::Crop(double x0, double y0) const {
  RpcModel out = *this;
  out.samp_off -= x0;
  out.line_off -= y0;
  return out;
}

RpcModel RpcModel::Scale(double factor) const {
  if (!(factor > 0.0) || !std::isfinite(factor)) {
    throw Error(ErrorCategory::kInvalidInput,
                source + ": RPC scale factor " + std::to_string(factor) + " must be positive and finite");
  }
  RpcModel out = *this;
  // col' = factor * (col + 0.5) - 0.5 with col = n * scale + off.
  out.samp_off = factor * (samp_off + 0.5) - 0.5;
  out.line_off = factor * (line_off + 0.5) - 0.5;
  out.samp_scale = factor * samp_scale;
  out.line_scale = factor * line_scale;
  return out;
}

}  // namespace satstereo
