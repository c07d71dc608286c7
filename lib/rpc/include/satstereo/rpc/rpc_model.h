#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>

namespace satstereo {

// Pixel convention of satstereo and of the RPC00B polynomials: image coordinates (col, row) with the
// CENTRE of the first pixel at (0, 0), so that pixel (i, j) of an image array is at integer (i, j).
// GDAL's RPC transformer (GDALCreateRPCTransformerV2) puts the CORNER of the first pixel at (0, 0):
// gdal_col = col + kGdalRpcPixelOffset (measured: tests/rpc/rpc_model_test.cc).
inline constexpr double kGdalRpcPixelOffset = 0.5;

// An image position in pixels, (col, row) = (x, y).
struct ImagePoint {
  double col = 0.0;
  double row = 0.0;
};

// Derivatives of (col, row) with respect to (lon_deg, lat_deg, h_m).
struct RpcJacobian {
  double dcol_dlon = 0, dcol_dlat = 0, dcol_dh = 0;
  double drow_dlon = 0, drow_dlat = 0, drow_dh = 0;
};

// The 20 cubic monomials of (x, y, z) in RPC00B term order (STDI-0002 Appendix E, RPC00B; also
// Pleiades DIMAP and DigitalGlobe RPB): 1 x y z xy xz yz x^2 y^2 z^2 xyz x^3 xy^2 xz^2 x^2y y^3 yz^2
// x^2z y^2z z^3, where for the ground-to-image model x = longitude, y = latitude, z = height.
void RpcMonomials(double x, double y, double z, double out[20]);

// A rational polynomial: num(x, y, z) / den(x, y, z), 20 coefficients each, RPC00B term order.
struct RationalPolynomial {
  std::array<double, 20> num{};
  std::array<double, 20> den{};
  double Evaluate(double x, double y, double z) const;
};

struct LocalizeOptions {
  int max_iterations = 30;
  // Converged when the reprojection is this close to the pixel. 1e-7 px is a few hundred ulps of a
  // 40000-px coordinate: tighter is not attainable in double precision on full-scene RPCs.
  double tolerance_px = 1e-7;
};

// The RPC00B camera model: normalized ground (lon, lat, h) -> normalized image (col, row) by ratios
// of cubic polynomials, plus offsets and scales. Immutable once built; thread-safe.
struct RpcModel {
  double line_off = 0, samp_off = 0, lat_off = 0, lon_off = 0, height_off = 0;
  double line_scale = 1, samp_scale = 1, lat_scale = 1, lon_scale = 1, height_scale = 1;
  // Ground to image: row = line(lon, lat, h), col = samp(lon, lat, h) in normalized units.
  RationalPolynomial line;
  RationalPolynomial samp;
  // Optional image-to-ground polynomials some vendors supply (Pléiades/SPOT "Direct_Model", rpcm
  // JSON): lon, lat in normalized units as functions of (x = col, y = row, z = h), normalized with the
  // same offsets and scales. Used only as the starting point of Localize(); the result is always
  // refined on the ground-to-image model.
  std::optional<RationalPolynomial> inverse_lon;
  std::optional<RationalPolynomial> inverse_lat;
  double err_bias_m = -1.0;  // RPC00B ERR_BIAS, ERR_RAND (metres; -1 = unknown)
  double err_rand_m = -1.0;
  std::string source;  // where it came from, for messages: "img_01.tif (GDAL RPC domain)"

  // Ground (lon, lat in degrees, ellipsoidal height in metres) to image pixel, RPC00B convention.
  ImagePoint Project(double lon_deg, double lat_deg, double h_m) const;
  ImagePoint Project(double lon_deg, double lat_deg, double h_m, RpcJacobian* jacobian) const;

  // Image pixel at height h to ground (lon, lat) by Newton iterations on Project(). Throws
  // Error(kNumericalFailure) naming the pixel when it does not converge: never a silent wrong answer.
  void Localize(double col, double row, double h_m, double* lon_deg, double* lat_deg,
                const LocalizeOptions& options = {}) const;

  // Structure-of-arrays batches for millions of points, parallel with OpenMP; all spans equal size.
  void ProjectBatch(std::span<const double> lon_deg, std::span<const double> lat_deg, std::span<const double> h_m,
                    std::span<double> col, std::span<double> row) const;
  // Points that do not converge get NaN; returns how many did not.
  std::size_t LocalizeBatch(std::span<const double> col, std::span<const double> row, std::span<const double> h_m,
                            std::span<double> lon_deg, std::span<double> lat_deg,
                            const LocalizeOptions& options = {}) const;

  // The model of the window whose first pixel is full-image pixel (x0, y0).
  RpcModel Crop(double x0, double y0) const;
  // The model of the image resampled by `factor` (factor 0.5 = half the size), pixel centres mapped
  // as col' = factor * (col + 0.5) - 0.5 so that the image extents coincide.
  RpcModel Scale(double factor) const;
};

// The ten normalization terms under their RPC00B / GDAL metadata names, offsets first, in the order
// the formats list them.
struct RpcNormalizationTerm {
  const char* name;
  double RpcModel::*member;
  bool is_scale;
};
inline constexpr RpcNormalizationTerm kRpcNormalization[] = {
    {"LINE_OFF", &RpcModel::line_off, false},     {"SAMP_OFF", &RpcModel::samp_off, false},
    {"LAT_OFF", &RpcModel::lat_off, false},       {"LONG_OFF", &RpcModel::lon_off, false},
    {"HEIGHT_OFF", &RpcModel::height_off, false}, {"LINE_SCALE", &RpcModel::line_scale, true},
    {"SAMP_SCALE", &RpcModel::samp_scale, true},  {"LAT_SCALE", &RpcModel::lat_scale, true},
    {"LONG_SCALE", &RpcModel::lon_scale, true},   {"HEIGHT_SCALE", &RpcModel::height_scale, true}};

}  // namespace satstereo
