#include "satstereo/sgm/disparity_median.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace satstereo {

std::int64_t MedianFilterDisparity(ImageView<float> disparity, int radius) {
  const int w = disparity.width, h = disparity.height;
  if (radius <= 0 || w == 0 || h == 0) return 0;
  Image<float> source(w, h);
  for (int y = 0; y < h; ++y) std::copy_n(disparity.row(y), w, source.view().row(y));
  std::int64_t changed = 0;
  // Each row slides a sorted window along x: one column of 2 r + 1 values leaves and one enters per
  // pixel, instead of gathering and selecting (2 r + 1)^2 values. The median is
  // the same element: the (size / 2)-th of the sorted valid values.
#pragma omp parallel reduction(+ : changed)
  {
    std::vector<float> sorted;
    sorted.reserve(static_cast<std::size_t>((2 * radius + 1) * (2 * radius + 1)));
#pragma omp for schedule(static)
    for (int y = 0; y < h; ++y) {
      const int y0 = std::max(0, y - radius), y1 = std::min(h - 1, y + radius);
      const auto add = [&](int xx) {
        for (int yy = y0; yy <= y1; ++yy) {
          const float v = source(xx, yy);
          if (std::isfinite(v)) sorted.insert(std::upper_bound(sorted.begin(), sorted.end(), v), v);
        }
      };
      const auto remove = [&](int xx) {
        for (int yy = y0; yy <= y1; ++yy) {
          const float v = source(xx, yy);
          if (std::isfinite(v)) sorted.erase(std::lower_bound(sorted.begin(), sorted.end(), v));
        }
      };
      sorted.clear();
      for (int xx = 0; xx <= std::min(w - 1, radius); ++xx) add(xx);
      float* out = disparity.row(y);
      for (int x = 0; x < w; ++x) {
        if (x > 0) {
          if (x + radius < w) add(x + radius);
          if (x - radius - 1 >= 0) remove(x - radius - 1);
        }
        if (!std::isfinite(source(x, y))) continue;
        const float median = sorted[sorted.size() / 2];
        if (median != out[x]) {
          out[x] = median;
          ++changed;
        }
      }
    }
  }
  return changed;
}

}  // namespace satstereo
