#include "satstereo/mvs/dsm_registration.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "satstereo/core/order_statistics.h"

namespace satstereo {

namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

// Mean |dz - median dz| for the integer shift (sx, sy), on every `stride`-th cell (robust, for the
// search); with `squared`, the mean of (dz - mean dz)^2 (smooth near the optimum, for the quadratic
// refinement).
double ShiftScore(ImageView<const float> dsm, ImageView<const float> truth, int sx, int sy, int stride,
                  bool squared = false) {
  std::vector<double> dz;
  for (int y = 0; y < truth.height; y += stride) {
    const int yy = y - sy;
    if (yy < 0 || yy >= dsm.height) continue;
    for (int x = 0; x < truth.width; x += stride) {
      const int xx = x - sx;
      if (xx < 0 || xx >= dsm.width) continue;
      const float t = truth(x, y), d = dsm(xx, yy);
      if (std::isfinite(t) && std::isfinite(d)) dz.push_back(static_cast<double>(d) - t);
    }
  }
  if (dz.size() < 16) return std::numeric_limits<double>::infinity();
  if (squared) {
    double mean = 0;
    for (double v : dz) mean += v;
    mean /= static_cast<double>(dz.size());
    double sum = 0;
    for (double v : dz) sum += (v - mean) * (v - mean);
    return sum / static_cast<double>(dz.size());
  }
  std::vector<double> copy = dz;
  const double median = UpperMedianInPlace(&copy);
  double sum = 0;
  for (double v : dz) sum += std::abs(v - median);
  return sum / static_cast<double>(dz.size());
}

// Bilinear over the valid neighbours (weights renormalized), NaN when those hold less than half the
// weight: a sub-cell shift of a DSM with holes keeps its cells instead of eroding every hole's rim.
float Bilinear(ImageView<const float> image, double x, double y) {
  if (!(x >= 0 && y >= 0 && x <= image.width - 1 && y <= image.height - 1)) return kNan;
  if (image.width < 2 || image.height < 2) return image(0, 0);
  const int i = std::min(static_cast<int>(x), image.width - 2), j = std::min(static_cast<int>(y), image.height - 2);
  const double fx = x - i, fy = y - j;
  const double value[4] = {image(i, j), image(i + 1, j), image(i, j + 1), image(i + 1, j + 1)};
  const double weight[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
  double sum = 0, total = 0;
  for (int k = 0; k < 4; ++k) {
    if (!std::isfinite(value[k])) continue;
    sum += weight[k] * value[k];
    total += weight[k];
  }
  return total > 0.5 ? static_cast<float>(sum / total) : kNan;
}

}  // namespace

DsmRegistration RegisterDsm(ImageView<const float> dsm, ImageView<const float> truth, std::array<double, 2> cell_m,
                            double max_shift_m) {
  DsmRegistration r;
  const int rx = static_cast<int>(std::ceil(max_shift_m / cell_m[0])),
            ry = static_cast<int>(std::ceil(max_shift_m / cell_m[1]));
  // The integer search on a subsample (every 4th cell along each axis), then the neighbourhood of the
  // best shift on every cell for the quadratic refinement.
  const int stride = truth.width * static_cast<std::int64_t>(truth.height) > 250000 ? 4 : 1;
  double best = std::numeric_limits<double>::infinity();
  int bx = 0, by = 0;
  for (int sy = -ry; sy <= ry; ++sy) {
    for (int sx = -rx; sx <= rx; ++sx) {
      const double s = ShiftScore(dsm, truth, sx, sy, stride);
      if (s < best) best = s, bx = sx, by = sy;
    }
  }
  if (!std::isfinite(best)) return r;  // no overlap: not registered
  auto score = [&](int sx, int sy) { return ShiftScore(dsm, truth, sx, sy, 1, /*squared=*/true); };
  const double s0 = score(bx, by);
  // The vertex of the parabola through the three scores; none when it falls outside the neighbours
  // (the robust search and the squared score then disagree, e.g. on sparse DSMs with outliers, and a
  // clamped half-cell shift would only blur the DSM).
  auto refine = [&](double minus, double plus) {
    const double curvature = minus - 2 * s0 + plus;
    if (!std::isfinite(curvature) || !(curvature > 0)) return 0.0;
    const double offset = 0.5 * (minus - plus) / curvature;
    return std::abs(offset) < 0.5 ? offset : 0.0;
  };
  r.dx_px = bx + refine(score(bx - 1, by), score(bx + 1, by));
  r.dy_px = by + refine(score(bx, by - 1), score(bx, by + 1));
  r.dx_m = r.dx_px * cell_m[0];
  r.dy_m = -r.dy_px * cell_m[1];  // rows run south
  r.applied = true;
  // The vertical offset at the sub-cell shift.
  r.dz_m = 0;
  const Image<float> moved = ApplyRegistration(dsm, r);
  std::vector<double> dz;
  for (int y = 0; y < truth.height; ++y)
    for (int x = 0; x < truth.width; ++x)
      if (std::isfinite(truth(x, y)) && std::isfinite(moved(x, y)))
        dz.push_back(static_cast<double>(moved(x, y)) - truth(x, y));
  r.dz_m = UpperMedianInPlace(&dz);
  r.score_m = ShiftScore(dsm, truth, bx, by, 1);
  return r;
}

Image<float> ApplyRegistration(ImageView<const float> dsm, const DsmRegistration& r) {
  Image<float> out(dsm.width, dsm.height, kNan);
  for (int y = 0; y < dsm.height; ++y) {
    for (int x = 0; x < dsm.width; ++x) {
      const float v = Bilinear(dsm, x - r.dx_px, y - r.dy_px);
      out(x, y) = std::isfinite(v) ? static_cast<float>(v - r.dz_m) : kNan;
    }
  }
  return out;
}

}  // namespace satstereo
