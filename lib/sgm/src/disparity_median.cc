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
#pragma omp parallel reduction(+ : changed)
  {
    std::vector<float> window;
    window.reserve(static_cast<std::size_t>((2 * radius + 1) * (2 * radius + 1)));
#pragma omp for schedule(static)
    for (int y = 0; y < h; ++y) {
      const int y0 = std::max(0, y - radius), y1 = std::min(h - 1, y + radius);
      float* out = disparity.row(y);
      for (int x = 0; x < w; ++x) {
        if (!std::isfinite(source(x, y))) continue;
        const int x0 = std::max(0, x - radius), x1 = std::min(w - 1, x + radius);
        window.clear();
        for (int yy = y0; yy <= y1; ++yy) {
          const float* row = source.view().row(yy);
          for (int xx = x0; xx <= x1; ++xx) {
            if (std::isfinite(row[xx])) window.push_back(row[xx]);
          }
        }
        const auto middle = window.begin() + static_cast<std::ptrdiff_t>(window.size() / 2);
        std::nth_element(window.begin(), middle, window.end());
        if (*middle != out[x]) {
          out[x] = *middle;
          ++changed;
        }
      }
    }
  }
  return changed;
}

}  // namespace satstereo
