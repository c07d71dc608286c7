// Highway kernels of the matcher. Compiled once per x86 target (foreach_target.h re-includes this
// file) and dispatched at run time; sgm_kernels_reference.cc holds the scalar definitions they match
// bit for bit.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sgm_kernels.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "cost_lanes-inl.h"
#include "path_term-inl.h"

#include <algorithm>
#include <cstdlib>

#include "satstereo/sgm/sgm_kernels.h"

HWY_BEFORE_NAMESPACE();
namespace satstereo::sgm_kernels::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// ---------------------------------------------------------------- census
void CensusRowKernel(const std::uint16_t* const* rows, int width, CensusShape shape, std::uint64_t* out) {
  const hn::ScalableTag<std::uint16_t> d16;
  const int lanes = static_cast<int>(hn::Lanes(d16));
  const int rx = shape.width / 2, ry = shape.height / 2;
  HWY_ALIGN std::uint16_t planes[4][HWY_MAX_BYTES / sizeof(std::uint16_t)];
  int x = 0;
  for (; x + lanes <= width; x += lanes) {
    const auto centre = hn::LoadU(d16, rows[ry] + x);
    hn::Vec<decltype(d16)> acc[4] = {hn::Zero(d16), hn::Zero(d16), hn::Zero(d16), hn::Zero(d16)};
    int k = 0;
    for (int dy = -ry; dy <= ry; ++dy) {
      for (int dx = -rx; dx <= rx; ++dx) {
        if (dy == 0 && dx == 0) continue;
        const auto neighbour = hn::LoadU(d16, rows[ry + dy] + x + dx);
        const auto bit = hn::Set(d16, static_cast<std::uint16_t>(1u << (k & 15)));
        acc[k >> 4] = hn::Or(acc[k >> 4], hn::IfThenElseZero(hn::Lt(neighbour, centre), bit));
        ++k;
      }
    }
    for (int p = 0; p < 4; ++p) hn::Store(acc[p], d16, planes[p]);
    for (int i = 0; i < lanes; ++i) {
      out[x + i] = std::uint64_t{planes[0][i]} | std::uint64_t{planes[1][i]} << 16 | std::uint64_t{planes[2][i]} << 32 |
                   std::uint64_t{planes[3][i]} << 48;
    }
  }
  if (x < width) {
    // The tail: shift the row pointers so that the reference computes pixels x .. width - 1.
    const std::uint16_t* shifted[16];
    for (int r = 0; r < shape.height; ++r) shifted[r] = rows[r] + x;
    CensusRowReference(shifted, width - x, shape, out + x);
  }
}

// ---------------------------------------------------------------- costs
void CostRowKernel(const CostRowArgs& a, std::uint8_t* cost) {
  const hn::ScalableTag<std::uint64_t> d64;
  const int lanes = static_cast<int>(hn::Lanes(d64));
  for (int x = 0; x < a.width; ++x) {
    std::uint8_t* c = cost + static_cast<std::ptrdiff_t>(x) * a.padded_d;
    const auto left = hn::Set(d64, a.left[x]);
    const std::uint64_t mask_bits = a.left_mask != nullptr ? a.left_mask[x] : ~std::uint64_t{0};
    const auto mask = hn::Set(d64, mask_bits);
    // Lane j reads right pixel xr = x - dmin - j, stored reversed at k = width - 1 - xr = k0 + j.
    const int k0 = a.width - 1 - x + a.min_disparity;
    // Lanes in [j_first, j_end) have their right pixel inside the row.
    const int j_first = std::max(0, -k0);
    const int j_end = std::min(a.disparities, a.width - k0);
    for (int j = 0; j < a.padded_d; j += lanes) {
      if (WholeLanes(d64, a, k0, j, j_first, j_end)) {
        StoreWholeLanes(d64, a, x, left, mask, k0 + j, c + j);
        continue;
      }
      for (int i = j; i < j + lanes; ++i) c[i] = CostOfLane(a, x, i);  // row ends, masks, padding
    }
  }
}

// ---------------------------------------------------------------- aggregation
void AggregatePixelKernel(const std::uint8_t* cost, const PixelPaths& paths, std::uint8_t p1, int padded_d,
                          const std::uint16_t* sum_in, std::uint16_t* sum_out) {
  const hn::ScalableTag<std::uint8_t> d8;
  const hn::ScalableTag<std::uint16_t> d16;
  [[maybe_unused]] const hn::Rebind<std::uint8_t, decltype(d16)> d8_16;  // half-width u8 vectors promoted to u16
  using V8 = hn::Vec<decltype(d8)>;
  const int lanes8 = static_cast<int>(hn::Lanes(d8));
  const int lanes16 = static_cast<int>(hn::Lanes(d16));
  const int count = paths.count;
  const auto vp1 = hn::Set(d8, p1);
  V8 m[4], jump[4], m2[4], jump2[4], minimum[4];
  for (int r = 0; r < count; ++r) {
    m[r] = hn::Set(d8, paths.previous_min[r]);
    jump[r] = hn::SaturatedAdd(m[r], hn::Set(d8, paths.p2[r]));
    m2[r] = hn::Set(d8, paths.previous2_min[r]);
    jump2[r] = hn::SaturatedAdd(m2[r], hn::Set(d8, paths.p2[r]));
    minimum[r] = hn::Set(d8, 255);
  }
  // One pass over the lanes: every path's new costs, their minima, and the 16-bit sum.
#if HWY_TARGET == HWY_SCALAR
  HWY_ALIGN std::uint8_t values[4][HWY_MAX_BYTES];
#endif
#if HWY_TARGET != HWY_SCALAR
  const hn::Half<decltype(d8)> half;
#endif
  for (int j = 0; j < padded_d; j += lanes8) {
    const V8 c = hn::LoadU(d8, cost + j);
#if HWY_TARGET != HWY_SCALAR
    auto sum_low = sum_in != nullptr ? hn::LoadU(d16, sum_in + j) : hn::Zero(d16);
    auto sum_high = sum_in != nullptr ? hn::LoadU(d16, sum_in + j + lanes16) : hn::Zero(d16);
#endif
    for (int r = 0; r < count; ++r) {
      const std::uint8_t* lp = paths.previous[r];
      V8 value = c;
      if (lp != nullptr) {
        V8 t = PathTerm(d8, lp, j, vp1, m[r], jump[r]);
        if (paths.previous2[r] != nullptr) {
          t = hn::AverageRound(t, PathTerm(d8, paths.previous2[r], j, vp1, m2[r], jump2[r]));
        }
        value = hn::SaturatedAdd(c, t);
      }
      hn::StoreU(value, d8, paths.out[r] + j);
      minimum[r] = hn::Min(minimum[r], value);
#if HWY_TARGET == HWY_SCALAR
      hn::Store(value, d8, values[r]);
#else
      sum_low = hn::Add(sum_low, hn::PromoteTo(d16, hn::LowerHalf(value)));
      sum_high = hn::Add(sum_high, hn::PromoteTo(d16, hn::UpperHalf(half, value)));
#endif
    }
#if HWY_TARGET == HWY_SCALAR
    for (int i = 0; i < lanes8; i += lanes16) {
      auto sum = sum_in != nullptr ? hn::LoadU(d16, sum_in + j + i) : hn::Zero(d16);
      for (int r = 0; r < count; ++r) sum = hn::Add(sum, hn::PromoteTo(d16, hn::Load(d8_16, values[r] + i)));
      hn::StoreU(sum, d16, sum_out + j + i);
    }
#else
    hn::StoreU(sum_low, d16, sum_out + j);
    hn::StoreU(sum_high, d16, sum_out + j + lanes16);
#endif
  }
  // Horizontal minima. x86 has no 8-bit MinOfLanes: the minimum of each byte pair in 16-bit lanes.
  for (int r = 0; r < count; ++r) {
#if HWY_TARGET == HWY_SCALAR
    HWY_ALIGN std::uint8_t lanes_min[HWY_MAX_BYTES];
    hn::Store(minimum[r], d8, lanes_min);
    auto min16 = hn::Set(d16, 255);
    for (int i = 0; i < lanes8; i += lanes16) {
      min16 = hn::Min(min16, hn::PromoteTo(d16, hn::Load(d8_16, lanes_min + i)));
    }
#else
    const auto pairs = hn::BitCast(d16, minimum[r]);
    const auto min16 = hn::Min(hn::And(pairs, hn::Set(d16, 0x00FF)), hn::ShiftRight<8>(pairs));
#endif
    *paths.out_min[r] = static_cast<std::uint8_t>(hn::GetLane(hn::MinOfLanes(d16, min16)));
  }
}

// ---------------------------------------------------------------- winner-take-all
// One pass for the minimum and its first lane (per-lane running minimum and index), one more for the
// best cost outside best - 1 .. best + 1.
HWY_INLINE WinnerResult WinnerOfPixel(const std::uint16_t* total, int disparities, int padded_d) {
  const hn::ScalableTag<std::uint16_t> d16;
  const hn::RebindToSigned<decltype(d16)> di16;
  const int lanes = static_cast<int>(hn::Lanes(d16));
  const auto count = hn::Set(di16, static_cast<std::int16_t>(disparities));
  const auto none = hn::Set(d16, 0xFFFF);
  auto minimum = none;
  auto index = none;
  for (int j = 0; j < padded_d; j += lanes) {
    const auto jv = hn::Iota(di16, j);
    const auto t = hn::IfThenElse(hn::RebindMask(d16, hn::Lt(jv, count)), hn::LoadU(d16, total + j), none);
    const auto better = hn::Lt(t, minimum);  // strict: each lane keeps its first minimum
    minimum = hn::IfThenElse(better, t, minimum);
    index = hn::IfThenElse(better, hn::BitCast(d16, jv), index);
  }
  WinnerResult w;
  const auto best_cost = hn::MinOfLanes(d16, minimum);
  w.best_cost = hn::GetLane(best_cost);
  // The smallest index among the lanes holding the minimum: the first minimal lane overall.
  w.best = hn::GetLane(hn::MinOfLanes(d16, hn::IfThenElse(hn::Eq(minimum, best_cost), index, none)));
  if (w.best_cost == 0xFFFF) w.best = 0;
  auto second = none;
  const auto lo = hn::Set(di16, static_cast<std::int16_t>(w.best - 1));
  const auto hi = hn::Set(di16, static_cast<std::int16_t>(w.best + 1));
  for (int j = 0; j < padded_d; j += lanes) {
    const auto jv = hn::Iota(di16, j);
    const auto outside = hn::RebindMask(d16, hn::And(hn::Lt(jv, count), hn::Or(hn::Lt(jv, lo), hn::Gt(jv, hi))));
    second = hn::Min(second, hn::IfThenElse(outside, hn::LoadU(d16, total + j), none));
  }
  w.second_cost = hn::GetLane(hn::MinOfLanes(d16, second));
  return w;
}

HWY_INLINE void RightWinnerOfPixel(const std::uint16_t* total, int disparities, int padded_d, std::uint16_t* right_cost,
                                   std::uint16_t* right_lane) {
  const hn::ScalableTag<std::uint16_t> d16;
  const hn::RebindToSigned<decltype(d16)> di16;
  const int lanes = static_cast<int>(hn::Lanes(d16));
  const auto count = hn::Set(di16, static_cast<std::int16_t>(disparities));
  for (int j = 0; j < padded_d; j += lanes) {
    const auto t = hn::LoadU(d16, total + j);
    const auto current = hn::LoadU(d16, right_cost + j);
    const auto jv = hn::Iota(di16, j);
    const auto better = hn::And(hn::RebindMask(d16, hn::Lt(jv, count)), hn::Lt(t, current));
    hn::StoreU(hn::IfThenElse(better, t, current), d16, right_cost + j);
    hn::StoreU(hn::IfThenElse(better, hn::BitCast(d16, jv), hn::LoadU(d16, right_lane + j)), d16, right_lane + j);
  }
}

void WinnersRowKernel(const std::uint16_t* total, int width, int disparities, int padded_d, WinnerResult* winners,
                      std::uint16_t* right_cost, std::uint16_t* right_lane) {
  for (int x = 0; x < width; ++x) {
    const std::uint16_t* t = total + static_cast<std::size_t>(x) * padded_d;
    winners[x] = WinnerOfPixel(t, disparities, padded_d);
    const int k0 = width - 1 - x;
    RightWinnerOfPixel(t, disparities, padded_d, right_cost + k0, right_lane + k0);
  }
}

}  // namespace satstereo::sgm_kernels::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace satstereo::sgm_kernels {

HWY_EXPORT(CensusRowKernel);
HWY_EXPORT(CostRowKernel);
HWY_EXPORT(AggregatePixelKernel);
HWY_EXPORT(WinnersRowKernel);

void CensusRow(const std::uint16_t* const* rows, int width, CensusShape shape, std::uint64_t* out) {
  HWY_DYNAMIC_DISPATCH(CensusRowKernel)(rows, width, shape, out);
}
void CostRow(const CostRowArgs& args, std::uint8_t* cost) { HWY_DYNAMIC_DISPATCH(CostRowKernel)(args, cost); }
void AggregatePixel(const std::uint8_t* cost, const PixelPaths& paths, std::uint8_t p1, int padded_d,
                    const std::uint16_t* sum_in, std::uint16_t* sum_out) {
  HWY_DYNAMIC_DISPATCH(AggregatePixelKernel)(cost, paths, p1, padded_d, sum_in, sum_out);
}
void WinnersRow(const std::uint16_t* total, int width, int disparities, int padded_d, WinnerResult* winners,
                std::uint16_t* right_cost, std::uint16_t* right_lane) {
  HWY_DYNAMIC_DISPATCH(WinnersRowKernel)(total, width, disparities, padded_d, winners, right_cost, right_lane);
}

KernelSet SimdKernels() { return KernelSet{&CensusRow, &CostRow, &AggregatePixel, &WinnersRow}; }

}  // namespace satstereo::sgm_kernels
#endif  // HWY_ONCE
