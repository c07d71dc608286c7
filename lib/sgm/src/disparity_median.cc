#include "satstereo/sgm/disparity_median.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "satstereo/core/loop_failure.h"

namespace satstereo {

namespace {

// A sliding histogram median that is exact (Huang, Yang and Tang 1979's running histogram, two
// levels as Perreault and Hébert 2007): the values are binned at 1/1024 px (fewer bins a pixel when the
// map's range is wide), the window's histogram is kept as it slides along a row, and the median's bin is
// found by moving from the last one. The median itself is then one of the values in that bin: the
// only one (its bits are the XOR of the bin's values, which adding and removing keep exactly), else
// found among the window's values of that bin. Every pixel costs the 2 (2 r + 1) values that enter
// and leave the window and a few bin steps, instead of the window's (2 r + 1)^2 values.
constexpr int kBlock = 32;                        // fine bins per coarse bin
constexpr std::uint16_t kNoBin = 0xFFFF;          // an invalid (not finite) value
constexpr std::size_t kMaxBins = 65536 - kBlock;  // below kNoBin, whole blocks

class SlidingMedian {
 public:
  explicit SlidingMedian(std::size_t bins) : count_(bins, 0), block_(bins / kBlock + 1, 0), bits_(bins, 0) {}

  void Add(std::uint16_t bin, float value) { Change(bin, value, +1); }
  void Remove(std::uint16_t bin, float value) { Change(bin, value, -1); }
  int size() const { return n_; }

  // Moves to the bin of the (n / 2)-th smallest value; returns the rank of that value among the
  // values of its bin (0: the bin's smallest).
  int Seek() {
    const int k = n_ / 2;
    std::size_t m = median_bin_;
    int below = below_;
    while (below > k) {  // down
      if (m % kBlock == 0 && m >= kBlock && below - block_[m / kBlock - 1] > k) {
        m -= kBlock;
        below -= block_[m / kBlock];
      } else {
        --m;
        below -= count_[m];
      }
    }
    while (below + count_[m] <= k) {  // up
      if (m % kBlock == 0 && below + block_[m / kBlock] <= k) {
        below += block_[m / kBlock];
        m += kBlock;
      } else {
        below += count_[m];
        ++m;
      }
    }
    median_bin_ = m;
    below_ = below;
    return k - below;
  }
  std::size_t median_bin() const { return median_bin_; }
  int median_bin_count() const { return count_[median_bin_]; }
  float median_bin_single_value() const { return std::bit_cast<float>(bits_[median_bin_]); }

 private:
  void Change(std::uint16_t bin, float value, int step) {
    count_[bin] = static_cast<std::uint16_t>(count_[bin] + step);
    block_[bin / kBlock] = static_cast<std::uint16_t>(block_[bin / kBlock] + step);
    bits_[bin] ^= std::bit_cast<std::uint32_t>(value);
    n_ += step;
    if (bin < median_bin_) below_ += step;
  }
  std::vector<std::uint16_t> count_;  // a window holds at most 31 x 31 values
  std::vector<std::uint16_t> block_;
  std::vector<std::uint32_t> bits_;
  int n_ = 0;
  std::size_t median_bin_ = 0;
  int below_ = 0;
};

}  // namespace

std::int64_t MedianFilterDisparity(ImageView<float> disparity, int radius) {
  const int w = disparity.width, h = disparity.height;
  if (radius <= 0 || w == 0 || h == 0) return 0;
  Image<float> copy(w, h);
  float lowest = std::numeric_limits<float>::infinity(), highest = -lowest;
#pragma omp parallel for schedule(static) reduction(min : lowest) reduction(max : highest)
  for (int y = 0; y < h; ++y) {
    std::copy_n(disparity.row(y), w, copy.view().row(y));
    for (const float v : std::span(copy.view().row(y), static_cast<std::size_t>(w))) {
      if (!std::isfinite(v)) continue;
      lowest = std::min(lowest, v);
      highest = std::max(highest, v);
    }
  }
  if (!(lowest <= highest)) return 0;  // nothing valid
  const ImageView<const float> source = std::as_const(copy).view();
  // Bins: 1024 a pixel, fewer when the range would need more than kMaxBins. Binning is monotonic, so the
  // median's bin holds the median; v - lowest >= 0, so truncation is the floor.
  const double range = static_cast<double>(highest) - lowest;
  const double per_px = std::min(1024.0, static_cast<double>(kMaxBins - 1) / std::max(range, 1e-30));
  Image<std::uint16_t> bins(w, h);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < h; ++y) {
    const float* v = source.row(y);
    std::uint16_t* b = bins.view().row(y);
    for (int x = 0; x < w; ++x) {
      const double t = (static_cast<double>(v[x]) - lowest) * per_px;
      b[x] = std::isfinite(v[x]) ? static_cast<std::uint16_t>(std::min(t, static_cast<double>(kMaxBins - 1))) : kNoBin;
    }
  }
  const std::size_t bin_count = (static_cast<std::size_t>(std::floor(range * per_px)) + 1 + kBlock) / kBlock * kBlock;
  std::int64_t changed = 0;
  LoopFailure failure;  // a thread's window that cannot be allocated: thrown after the region
#pragma omp parallel reduction(+ : changed)
  {
    std::optional<SlidingMedian> histogram;
    std::vector<float> in_bin;
    failure.Run([&] {
      histogram.emplace(bin_count);
      in_bin.reserve(static_cast<std::size_t>(2 * radius + 1) * static_cast<std::size_t>(2 * radius + 1));
    });
#pragma omp for schedule(static)
    for (int y = 0; y < h; ++y) {
      if (!histogram) continue;
      SlidingMedian& window = *histogram;
      const int y0 = std::max(0, y - radius), y1 = std::min(h - 1, y + radius);
      const auto column = [&](int x, bool add) {
        for (int yy = y0; yy <= y1; ++yy) {
          const std::uint16_t b = bins(x, yy);
          if (b == kNoBin) continue;
          if (add) {
            window.Add(b, source(x, yy));
          } else {
            window.Remove(b, source(x, yy));
          }
        }
      };
      for (int x = 0; x <= std::min(w - 1, radius); ++x) column(x, true);
      float* out = disparity.row(y);
      for (int x = 0; x < w; ++x) {
        if (x > 0) {
          if (x + radius < w) column(x + radius, true);
          if (x - radius - 1 >= 0) column(x - radius - 1, false);
        }
        if (!std::isfinite(source(x, y))) continue;
        const int rank = window.Seek();
        float median;
        if (window.median_bin_count() == 1) {
          median = window.median_bin_single_value();
        } else {
          const std::uint16_t m = static_cast<std::uint16_t>(window.median_bin());
          in_bin.clear();
          for (int yy = y0; yy <= y1; ++yy) {
            for (int xx = std::max(0, x - radius); xx <= std::min(w - 1, x + radius); ++xx) {
              if (bins(xx, yy) == m) in_bin.push_back(source(xx, yy));
            }
          }
          std::nth_element(in_bin.begin(), in_bin.begin() + rank, in_bin.end());
          median = in_bin[static_cast<std::size_t>(rank)];
        }
        if (median != out[x]) {
          out[x] = median;
          ++changed;
        }
      }
      // Empty the window for the next row (cheaper than clearing every bin).
      for (int x = std::max(0, w - 1 - radius); x < w; ++x) column(x, false);
    }
  }
  failure.Rethrow();
  return changed;
}

}  // namespace satstereo
