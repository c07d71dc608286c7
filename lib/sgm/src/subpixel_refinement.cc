#include "satstereo/sgm/subpixel_refinement.h"

#include <cmath>

namespace satstereo {

std::int64_t RefineSubpixel(ImageView<const std::uint16_t> left, ImageView<const std::uint16_t> right,
                            const SubpixelRefinementOptions& o, ImageView<float> disparity) {
  const int r = o.radius, w = left.width, h = left.height;
  std::int64_t refined = 0;
#pragma omp parallel for schedule(static) reduction(+ : refined)
  for (int y = r; y < h - r; ++y) {
    for (int x = r; x < w - r; ++x) {
      const float start = disparity(x, y);
      if (!std::isfinite(start)) continue;
      double d = start;
      bool ok = true;
      for (int iteration = 0; iteration < o.iterations && ok; ++iteration) {
        // Right samples x + dx - d for dx in [-r, r], and their linear interpolation.
        const double first = x - r - d;
        const int x0 = static_cast<int>(std::floor(first));
        if (x0 < 0 || x0 + 2 * r + 1 >= w) {
          ok = false;
          break;
        }
        const double t = first - x0;
        double e_g = 0.0, g_g = 0.0;
        for (int dy = -r; dy <= r; ++dy) {
          const std::uint16_t* l = left.row(y + dy) + x - r;
          const std::uint16_t* rr = right.row(y + dy) + x0;
          for (int i = 0; i <= 2 * r; ++i) {
            const double b0 = rr[i], b1 = rr[i + 1];
            const double g = b1 - b0;  // d right / d x
            const double e = l[i] - (b0 + t * g);
            e_g += e * g;  // d e / d d = +g
            g_g += g * g;
          }
        }
        if (!(g_g > 0.0)) {
          ok = false;
          break;
        }
        const double step = -e_g / g_g;
        d += step;
        if (std::abs(d - start) > o.max_move_px) ok = false;
        if (std::abs(step) < o.tolerance_px) break;
      }
      if (ok) {
        disparity(x, y) = static_cast<float>(d);
        ++refined;
      }
    }
  }
  return refined;
}

}  // namespace satstereo
