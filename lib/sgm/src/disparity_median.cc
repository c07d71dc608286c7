#include "satstereo/sgm/disparity_median.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

namespace satstereo {

namespace {

// The finite values of one column of the window, sorted; equal values keep their row order.
void SortColumn(ImageView<const float> source, int x, int y0, int y1, float* out, int* count) {
  int n = 0;
  for (int y = y0; y <= y1; ++y) {
    const float v = source(x, y);
    if (!std::isfinite(v)) continue;
    int i = n++;
    for (; i > 0 && v < out[i - 1]; --i) out[i] = out[i - 1];
    out[i] = v;
  }
  *count = n;
}

// One step of the sliding window: takes the sorted `leaving` values out of the sorted window (each the
// first equal element, as std::lower_bound finds it) and merges the sorted `entering` values in (each
// after the equal elements, as std::upper_bound places it), in one pass. Inserting first and then
// removing gives the same elements in the same order: the leaving values are in the window, and an
// equal entering value lands behind them.
void Slide(const float* leaving, int n_leaving, const float* entering, int n_entering, std::vector<float>* window,
           std::vector<float>* scratch) {
  const std::vector<float>& w = *window;
  scratch->resize(w.size() + static_cast<std::size_t>(n_entering) - static_cast<std::size_t>(n_leaving));
  float* out = scratch->data();
  std::size_t k = 0;
  int j = 0, e = 0;
  for (const float v : w) {
    if (j < n_leaving && v == leaving[j]) {
      ++j;
      continue;
    }
    while (e < n_entering && entering[e] < v) out[k++] = entering[e++];
    out[k++] = v;
  }
  while (e < n_entering) out[k++] = entering[e++];
  window->swap(*scratch);
}

}  // namespace

std::int64_t MedianFilterDisparity(ImageView<float> disparity, int radius) {
  const int w = disparity.width, h = disparity.height;
  if (radius <= 0 || w == 0 || h == 0) return 0;
  Image<float> copy(w, h);
  for (int y = 0; y < h; ++y) std::copy_n(disparity.row(y), w, copy.view().row(y));
  const ImageView<const float> source = std::as_const(copy).view();
  const int side = 2 * radius + 1;
  std::int64_t changed = 0;
  // Each row slides a sorted window along x. Per pixel, one linear pass takes a sorted column of
  // 2 r + 1 values out and merges one in: the columns are sorted once per row, instead of inserting and
  // erasing 2 (2 r + 1) values one by one. The window holds the same elements in the same order.
#pragma omp parallel reduction(+ : changed)
  {
    std::vector<float> window, scratch, columns(static_cast<std::size_t>(w) * side);
    std::vector<int> counts(static_cast<std::size_t>(w));
    window.reserve(static_cast<std::size_t>(side) * side);
    scratch.reserve(static_cast<std::size_t>(side) * side);
#pragma omp for schedule(static)
    for (int y = 0; y < h; ++y) {
      const int y0 = std::max(0, y - radius), y1 = std::min(h - 1, y + radius);
      for (int x = 0; x < w; ++x)
        SortColumn(source, x, y0, y1, &columns[static_cast<std::size_t>(x) * side], &counts[x]);
      const auto column = [&](int x) { return &columns[static_cast<std::size_t>(x) * side]; };
      window.clear();
      for (int x = 0; x <= std::min(w - 1, radius); ++x) Slide(nullptr, 0, column(x), counts[x], &window, &scratch);
      float* out = disparity.row(y);
      for (int x = 0; x < w; ++x) {
        if (x > 0) {
          const int in = x + radius, out_x = x - radius - 1;
          Slide(out_x >= 0 ? column(out_x) : nullptr, out_x >= 0 ? counts[out_x] : 0, in < w ? column(in) : nullptr,
                in < w ? counts[in] : 0, &window, &scratch);
        }
        if (!std::isfinite(source(x, y))) continue;
        const float median = window[window.size() / 2];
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
