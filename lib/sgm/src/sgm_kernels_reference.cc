// Scalar references of the matcher's SIMD kernels (sgm_kernels.cc): the definitions, written plainly.

#include <algorithm>
#include <bit>
#include <cstdlib>

#include "satstereo/sgm/sgm_kernels.h"

namespace satstereo::sgm_kernels {

void CensusRowReference(const std::uint16_t* const* rows, int width, CensusShape shape, std::uint64_t* out) {
  const int rx = shape.width / 2, ry = shape.height / 2;
  for (int x = 0; x < width; ++x) {
    const std::uint16_t centre = rows[ry][x];
    std::uint64_t bits = 0;
    int k = 0;
    for (int dy = -ry; dy <= ry; ++dy) {
      for (int dx = -rx; dx <= rx; ++dx) {
        if (dy == 0 && dx == 0) continue;
        if (rows[ry + dy][x + dx] < centre) bits |= std::uint64_t{1} << k;
        ++k;
      }
    }
    out[x] = bits;
  }
}

std::uint8_t CostOfLane(const CostRowArgs& a, int x, int j) {
  const int xr = x - a.min_disparity - j;  // the right pixel, stored reversed at k
  const int k = a.width - 1 - xr;
  if (j >= a.disparities) return 255;
  if (xr < 0 || xr >= a.width || (a.right_valid_reversed != nullptr && a.right_valid_reversed[k] == 0)) {
    return a.invalid_cost;
  }
  const std::uint64_t mask = a.left_mask != nullptr ? a.left_mask[x] : ~std::uint64_t{0};
  int value = a.census ? std::popcount((a.left[x] ^ a.right_reversed[k]) & mask) : 0;
  if (a.ad_shift >= 0) {
    const int ad = std::abs(static_cast<int>(a.left_pixels[x]) - static_cast<int>(a.right_pixels_reversed[k]));
    value += std::min(a.ad_cap, ad >> a.ad_shift);
  }
  return static_cast<std::uint8_t>(value);
}

void CostRowReference(const CostRowArgs& a, std::uint8_t* cost) {
  for (int x = 0; x < a.width; ++x) {
    std::uint8_t* c = cost + static_cast<std::ptrdiff_t>(x) * a.padded_d;
    for (int j = 0; j < a.padded_d; ++j) c[j] = CostOfLane(a, x, j);
  }
}

void AggregatePixelReference(const std::uint8_t* cost, const PixelPaths& paths, std::uint8_t p1, int padded_d,
                             const std::uint16_t* sum_in, std::uint16_t* sum_out) {
  auto sat = [](int v) { return static_cast<std::uint8_t>(std::min(v, 255)); };
  for (int j = 0; j < padded_d; ++j) sum_out[j] = sum_in != nullptr ? sum_in[j] : 0;
  for (int r = 0; r < paths.count; ++r) {
    const std::uint8_t* lp = paths.previous[r];
    const std::uint8_t* lq = paths.previous2[r];
    std::uint8_t* out = paths.out[r];
    int minimum = 255;
    // Guards at l[-1] and l[padded_d] are 255: the end lanes have no outer neighbour.
    auto term = [&](const std::uint8_t* l, int m, int j) {
      const std::uint8_t best = std::min({l[j], sat(l[j - 1] + p1), sat(l[j + 1] + p1), sat(m + paths.p2[r])});
      return best - m;
    };
    for (int j = 0; j < padded_d; ++j) {
      std::uint8_t value = cost[j];
      if (lp != nullptr) {
        int t = term(lp, paths.previous_min[r], j);
        if (lq != nullptr) t = (t + term(lq, paths.previous2_min[r], j) + 1) / 2;
        value = sat(cost[j] + t);
      }
      out[j] = value;
      minimum = std::min<int>(minimum, value);
      sum_out[j] = static_cast<std::uint16_t>(sum_out[j] + value);
    }
    *paths.out_min[r] = static_cast<std::uint8_t>(minimum);
  }
}

WinnerResult WinnerReference(const std::uint16_t* total, int disparities, int /*padded_d*/) {
  WinnerResult w;
  w.best_cost = 0xFFFF;
  for (int j = 0; j < disparities; ++j) {
    if (total[j] < w.best_cost) {
      w.best_cost = total[j];
      w.best = j;
    }
  }
  w.second_cost = 0xFFFF;
  for (int j = 0; j < disparities; ++j) {
    if (j < w.best - 1 || j > w.best + 1) w.second_cost = std::min(w.second_cost, total[j]);
  }
  return w;
}

void RightWinnerReference(const std::uint16_t* total, int disparities, int /*padded_d*/, std::uint16_t* right_cost,
                          std::uint16_t* right_lane) {
  for (int j = 0; j < disparities; ++j) {
    if (total[j] < right_cost[j]) {
      right_cost[j] = total[j];
      right_lane[j] = static_cast<std::uint16_t>(j);
    }
  }
}

void WinnersRowReference(const std::uint16_t* total, int width, int disparities, int padded_d, WinnerResult* winners,
                         std::uint16_t* right_cost, std::uint16_t* right_lane) {
  for (int x = 0; x < width; ++x) {
    const std::uint16_t* t = total + static_cast<std::size_t>(x) * padded_d;
    winners[x] = WinnerReference(t, disparities, padded_d);
    const int k0 = width - 1 - x;
    RightWinnerReference(t, disparities, padded_d, right_cost + k0, right_lane + k0);
  }
}

KernelSet ReferenceKernels() {
  return KernelSet{&CensusRowReference, &CostRowReference, &AggregatePixelReference, &WinnersRowReference};
}

}  // namespace satstereo::sgm_kernels
