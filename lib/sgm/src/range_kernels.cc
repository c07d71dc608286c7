// Highway kernels of matching over per-pixel ranges. Compiled once per x86 target (foreach_target.h
// re-includes this file) and dispatched at run time; range_kernels_reference.cc holds the scalar
// definitions they match bit for bit. The unit of work is kRangeUnit lanes: 16 bytes of costs or path
// values, 32 bytes of 16-bit sums.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "range_kernels.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "cost_lanes-inl.h"
#include "path_term-inl.h"

#include <algorithm>
#include <cstdlib>

#include "range_line_sources.h"
#include "satstereo/sgm/range_kernels.h"

HWY_BEFORE_NAMESPACE();
namespace satstereo::range_kernels::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;
namespace k = sgm_kernels;

// ---------------------------------------------------------------- costs
void CostRangeRowKernel(const k::CostRowArgs& a, const std::int32_t* lo, const std::uint16_t* count,
                        const std::uint32_t* offset, std::uint8_t* cost) {
  const hn::ScalableTag<std::uint64_t> d64;
  const int lanes = static_cast<int>(hn::Lanes(d64));
  k::CostRowArgs pixel = a;  // the definition, for the lanes at the row ends, masks and padding
  for (int x = 0; x < a.width; ++x) {
    const int n = count[x];
    if (n == 0) continue;
    const int span = Span(n);
    std::uint8_t* c = cost + offset[x];
    const auto left = hn::Set(d64, a.left[x]);
    const auto mask = hn::Set(d64, a.left_mask != nullptr ? a.left_mask[x] : ~std::uint64_t{0});
    // Lane j reads right pixel xr = x - lo - j, stored reversed at k = width - 1 - xr = k0 + j.
    const int k0 = a.width - 1 - x + lo[x];
    const int j_first = std::max(0, -k0);         // lanes in [j_first, j_end) have their right pixel
    const int j_end = std::min(n, a.width - k0);  // inside the row
    pixel.min_disparity = lo[x];
    pixel.disparities = n;
    for (int j = 0; j < span; j += lanes) {
      if (k::HWY_NAMESPACE::WholeLanes(d64, a, k0, j, j_first, j_end)) {
        k::HWY_NAMESPACE::StoreWholeLanes(d64, a, x, left, mask, k0 + j, c + j);
        continue;
      }
      for (int i = j; i < std::min(j + lanes, span); ++i) c[i] = k::CostOfLane(pixel, x, i);
    }
  }
}

// ---------------------------------------------------------------- horizontal minima
// The smallest lane of a unit. x86 (SSE4 and up) has PHMINPOSUW for eight 16-bit lanes: a unit's
// sixteen 16-bit lanes are halved first, sixteen bytes paired into eight 16-bit lanes; elsewhere
// Highway's reduction. The path kernel waits on this for the next pixel's along-the-line source.
template <class D16>
HWY_INLINE std::uint16_t MinOfUnit16(D16 d16, hn::Vec<D16> v) {
#if HWY_TARGET <= HWY_SSE4
  if constexpr (hn::MaxLanes(d16) == 16) {
    const hn::Full128<std::uint16_t> d128;
    const hn::Half<D16> half;
    const auto low = hn::LowerHalf(half, v), high = hn::UpperHalf(half, v);
    return hn::GetLane(hn::MinOfLanes(d128, hn::Min(low, high)));
  }
#endif
  return hn::GetLane(hn::MinOfLanes(d16, v));
}
template <class D8, class D16>
HWY_INLINE std::uint8_t MinOfUnit8(D8 d8, D16 d16, hn::Vec<D8> v) {
#if HWY_TARGET <= HWY_SSE4
  if constexpr (hn::MaxLanes(d8) == 16) {
    const hn::Full128<std::uint16_t> d128;
    const auto pairs = hn::BitCast(d128, v);
    const auto m = hn::Min(hn::And(pairs, hn::Set(d128, 0x00FF)), hn::ShiftRight<8>(pairs));
    return static_cast<std::uint8_t>(hn::GetLane(hn::MinOfLanes(d128, m)));
  }
#endif
  (void)d8;
  return static_cast<std::uint8_t>(MinOfUnit16(d16, hn::PromoteTo(d16, v)));
}

// ---------------------------------------------------------------- aggregation
// ---------------------------------------------------------------- a line of a sweep
// sgm_kernels' path arithmetic (AggregatePixel) over units of 16 lanes for the n-th pixel of a line (in
// the line's order), with the sources resolved here.
// kMax paths at most (the sweep's count, rounded up), so that their constants stay in registers.
template <int kMax>
HWY_INLINE void AggregateLinePixel(const RangeLineArgs& a, int n) {
  const hn::CappedTag<std::uint16_t, kRangeUnit> d16;
  const hn::Rebind<std::uint8_t, decltype(d16)> d8;
  using V8 = hn::Vec<decltype(d8)>;
  using V16 = hn::Vec<decltype(d16)>;
  const int lanes = static_cast<int>(hn::Lanes(d16));
  const V8 vp1 = hn::Set(d8, a.p1);
  const int paths = a.paths;
  {
    const int i = a.reverse ? a.length - 1 - n : n;
    internal::WriteGuards(a, i);
    const int span = a.layout.span[i];
    if (span == 0) return;
    const std::uint8_t* first[kMax] = {};
    const std::uint8_t* second[kMax] = {};
    std::uint8_t* out[kMax] = {};
    std::uint8_t min1[kMax] = {}, min2[kMax] = {}, step_p2[kMax] = {};
    V8 m1[kMax], jump1[kMax], m2[kMax], jump2[kMax], minimum[kMax];
    for (int r = 0; r < kMax; ++r) {
      m1[r] = jump1[r] = m2[r] = jump2[r] = minimum[r] = hn::Set(d8, 255);
      if (r >= paths) continue;
      const RangeLinePath& path = a.path[r];
      std::uint8_t* scratch = a.scratch + static_cast<std::size_t>(2 * r) * a.scratch_stride;
      first[r] = internal::SourceLanes(a, path.source[0], i, scratch, &min1[r]);
      second[r] = internal::SourceLanes(a, path.source[1], i, scratch + a.scratch_stride, &min2[r]);
      if (first[r] == nullptr) {  // the present one first
        first[r] = second[r];
        second[r] = nullptr;
        min1[r] = min2[r];
      }
      step_p2[r] = path.p2 != nullptr ? path.p2[i] : a.p2;
      const V8 p2 = hn::Set(d8, step_p2[r]);
      m1[r] = hn::Set(d8, min1[r]);
      jump1[r] = hn::SaturatedAdd(m1[r], p2);
      m2[r] = hn::Set(d8, min2[r]);
      jump2[r] = hn::SaturatedAdd(m2[r], p2);
      out[r] = path.bytes + a.layout.slot[i];
    }
    const std::uint8_t* cost = a.cost + a.cell[i];
    const std::uint16_t* sum_in = a.sum_in != nullptr ? a.sum_in + a.cell[i] : nullptr;
    std::uint16_t* sum_out = a.sum_out + a.out_cell[i];
    int j = 0;
    std::uint8_t wide_minimum[kMax];
    for (int r = 0; r < kMax; ++r) wide_minimum[r] = 255;
#if HWY_TARGET != HWY_SCALAR
    // Wide ranges a whole vector at a time (64 lanes with AVX-512): the same arithmetic.
    const hn::ScalableTag<std::uint8_t> dw;
    using VW = hn::Vec<decltype(dw)>;
    const int wide = static_cast<int>(hn::Lanes(dw));
    if (wide >= 2 * lanes && span >= wide) {
      const hn::Repartition<std::uint16_t, decltype(dw)> dw16;
      const hn::Half<decltype(dw)> dwh;
      const VW wp1 = hn::Set(dw, a.p1);
      VW wm1[kMax], wj1[kMax], wm2[kMax], wj2[kMax], wmin[kMax];
      for (int r = 0; r < kMax; ++r) {
        const VW p2 = hn::Set(dw, step_p2[r]);
        wm1[r] = hn::Set(dw, min1[r]);
        wj1[r] = hn::SaturatedAdd(wm1[r], p2);
        wm2[r] = hn::Set(dw, min2[r]);
        wj2[r] = hn::SaturatedAdd(wm2[r], p2);
        wmin[r] = hn::Set(dw, 255);
      }
      const int half = wide / 2;
      for (; j + wide <= span; j += wide) {
        const VW c = hn::LoadU(dw, cost + j);
        auto low = sum_in != nullptr ? hn::LoadU(dw16, sum_in + j) : hn::Zero(dw16);
        auto high = sum_in != nullptr ? hn::LoadU(dw16, sum_in + j + half) : hn::Zero(dw16);
        for (int r = 0; r < kMax; ++r) {
          if (r >= paths) break;
          VW value = c;
          if (first[r] != nullptr) {
            VW t = k::HWY_NAMESPACE::PathTerm(dw, first[r], j, wp1, wm1[r], wj1[r]);
            if (second[r] != nullptr)
              t = hn::AverageRound(t, k::HWY_NAMESPACE::PathTerm(dw, second[r], j, wp1, wm2[r], wj2[r]));
            value = hn::SaturatedAdd(c, t);
          }
          hn::StoreU(value, dw, out[r] + j);
          wmin[r] = hn::Min(wmin[r], value);
          low = hn::Add(low, hn::PromoteTo(dw16, hn::LowerHalf(dwh, value)));
          high = hn::Add(high, hn::PromoteTo(dw16, hn::UpperHalf(dwh, value)));
        }
        hn::StoreU(low, dw16, sum_out + j);
        hn::StoreU(high, dw16, sum_out + j + half);
      }
      for (int r = 0; r < kMax; ++r) {
        if (r >= paths) break;
        // x86 has no 8-bit MinOfLanes: the minimum of each byte pair in 16-bit lanes.
        const auto pairs = hn::BitCast(dw16, wmin[r]);
        const auto m16 = hn::Min(hn::And(pairs, hn::Set(dw16, 0x00FF)), hn::ShiftRight<8>(pairs));
        wide_minimum[r] = static_cast<std::uint8_t>(hn::GetLane(hn::MinOfLanes(dw16, m16)));
      }
    }
#endif
    for (; j < span; j += lanes) {
      const V8 c = hn::LoadU(d8, cost + j);
      V16 sum = sum_in != nullptr ? hn::LoadU(d16, sum_in + j) : hn::Zero(d16);
      for (int r = 0; r < kMax; ++r) {
        if (r >= paths) break;
        V8 value = c;
        if (first[r] != nullptr) {
          V8 t = k::HWY_NAMESPACE::PathTerm(d8, first[r], j, vp1, m1[r], jump1[r]);
          if (second[r] != nullptr) {
            t = hn::AverageRound(t, k::HWY_NAMESPACE::PathTerm(d8, second[r], j, vp1, m2[r], jump2[r]));
          }
          value = hn::SaturatedAdd(c, t);
        }
        hn::StoreU(value, d8, out[r] + j);
        minimum[r] = hn::Min(minimum[r], value);
        sum = hn::Add(sum, hn::PromoteTo(d16, value));
      }
      hn::StoreU(sum, d16, sum_out + j);
    }
    for (int r = 0; r < kMax; ++r) {
      if (r >= paths) break;
      a.path[r].minimum[i] = std::min(wide_minimum[r], MinOfUnit8(d8, d16, minimum[r]));
    }
  }
}

// Two lines at once, the second `lag` pixels behind the first: each pixel along a line waits for the
// one before it (its path values' minimum), so one line alone leaves the core idle; the other line's
// pixel fills the wait.
template <int kMax>
HWY_INLINE void AggregateLines(const RangeLineArgs* lines, int count, int lag) {
  if (count == 1) {
    for (int n = 0; n < lines[0].length; ++n) AggregateLinePixel<kMax>(lines[0], n);
    return;
  }
  const int length = lines[0].length;
  for (int t = 0; t < length + lag; ++t) {
    if (t < length) AggregateLinePixel<kMax>(lines[0], t);
    if (t >= lag) AggregateLinePixel<kMax>(lines[1], t - lag);
  }
}

void AggregateRangeLinesKernel(const RangeLineArgs* lines, int count, int lag) {
  const int paths = lines[0].paths;
  if (paths <= 1) return AggregateLines<1>(lines, count, lag);
  if (paths == 2) return AggregateLines<2>(lines, count, lag);
  if (paths <= 4) return AggregateLines<4>(lines, count, lag);
  return AggregateLines<8>(lines, count, lag);
}

// ---------------------------------------------------------------- winner-take-all
// As sgm_kernels.cc's: one pass for the minimum and its first lane, one for the best cost outside
// best - 1 .. best + 1.
// The smallest of a vector's 16-bit lanes, halving wider vectors down to a unit.
template <class D>
HWY_INLINE std::uint16_t MinLanes16(D d, hn::Vec<D> v) {
#if HWY_TARGET == HWY_SCALAR
  (void)d;
  return hn::GetLane(v);  // one lane
#else
  if constexpr (hn::MaxLanes(d) > kRangeUnit) {
    const hn::Half<D> h;
    return MinLanes16(h, hn::Min(hn::LowerHalf(h, v), hn::UpperHalf(h, v)));
  } else {
    return MinOfUnit16(d, v);
  }
#endif
}

// Lanes [j0, j1) of a pixel's n (n counted, the rest padding) with vectors of d16: folds the first
// smallest total into (*best_cost, *best) (strictly smaller replaces: earlier lanes win ties).
template <class D>
HWY_INLINE void FoldFirstMinimum(D d16, const std::uint16_t* total, int n, int j0, int j1, std::uint16_t* best_cost,
                                 int* best) {
  if (j0 >= j1) return;
  const hn::RebindToSigned<D> di16;
  const int lanes = static_cast<int>(hn::Lanes(d16));
  const auto count = hn::Set(di16, static_cast<std::int16_t>(n));
  const auto none = hn::Set(d16, 0xFFFF);
  auto minimum = none;
  auto index = none;
  for (int j = j0; j < j1; j += lanes) {
    const auto jv = hn::Iota(di16, j);
    const auto t = hn::IfThenElse(hn::RebindMask(d16, hn::Lt(jv, count)), hn::LoadU(d16, total + j), none);
    const auto better = hn::Lt(t, minimum);  // strict: each lane keeps its first minimum
    minimum = hn::IfThenElse(better, t, minimum);
    index = hn::IfThenElse(better, hn::BitCast(d16, jv), index);
  }
  const std::uint16_t cost = MinLanes16(d16, minimum);
  if (cost < *best_cost) {
    *best_cost = cost;
    *best = MinLanes16(d16, hn::IfThenElse(hn::Eq(minimum, hn::Set(d16, cost)), index, none));
  }
}

// The smallest total of lanes [j0, j1) outside best - 1 .. best + 1.
template <class D>
HWY_INLINE std::uint16_t SecondOutside(D d16, const std::uint16_t* total, int n, int j0, int j1, int best) {
  if (j0 >= j1) return 0xFFFF;
  const hn::RebindToSigned<D> di16;
  const int lanes = static_cast<int>(hn::Lanes(d16));
  const auto count = hn::Set(di16, static_cast<std::int16_t>(n));
  const auto none = hn::Set(d16, 0xFFFF);
  const auto lo = hn::Set(di16, static_cast<std::int16_t>(best - 1));
  const auto hi = hn::Set(di16, static_cast<std::int16_t>(best + 1));
  auto second = none;
  for (int j = j0; j < j1; j += lanes) {
    const auto jv = hn::Iota(di16, j);
    const auto outside = hn::RebindMask(d16, hn::And(hn::Lt(jv, count), hn::Or(hn::Lt(jv, lo), hn::Gt(jv, hi))));
    second = hn::Min(second, hn::IfThenElse(outside, hn::LoadU(d16, total + j), none));
  }
  return MinLanes16(d16, second);
}

// Lanes [j0, j1) offered to the right pixels (right_winner kernels of range_kernels.h).
template <class D>
HWY_INLINE void OfferToTheRight(D d16, const std::uint16_t* t, int n, int j0, int j1, int lane0, std::uint16_t* rc,
                                std::uint16_t* rl) {
  const hn::RebindToSigned<D> di16;
  const int lanes = static_cast<int>(hn::Lanes(d16));
  const auto vn = hn::Set(di16, static_cast<std::int16_t>(n));
  for (int j = j0; j < j1; j += lanes) {
    const auto jv = hn::Iota(di16, j);
    const auto tv = hn::LoadU(d16, t + j);
    const auto current = hn::LoadU(d16, rc + j);
    const auto better = hn::And(hn::RebindMask(d16, hn::Lt(jv, vn)), hn::Lt(tv, current));
    hn::StoreU(hn::IfThenElse(better, tv, current), d16, rc + j);
    const auto lane = hn::Add(hn::BitCast(d16, jv), hn::Set(d16, static_cast<std::uint16_t>(lane0)));
    hn::StoreU(hn::IfThenElse(better, lane, hn::LoadU(d16, rl + j)), d16, rl + j);
  }
}

// Both winners over units; a range wider than a whole vector (32 lanes with AVX-512) takes its bulk a
// whole vector at a time.
void RangeWinnersRowKernel(const std::uint16_t* total, int width, const std::int32_t* lo, const std::uint16_t* count,
                           const std::uint32_t* offset, int min_disparity, k::WinnerResult* winners,
                           std::uint16_t* right_cost, std::uint16_t* right_lane) {
  const hn::CappedTag<std::uint16_t, kRangeUnit> d16;
  const hn::ScalableTag<std::uint16_t> dw;
  const int wide = static_cast<int>(hn::Lanes(dw));
  const bool use_wide = wide > static_cast<int>(hn::Lanes(d16));
  for (int x = 0; x < width; ++x) {
    winners[x] = k::WinnerResult{};
    const int n = count[x];
    if (n == 0) continue;
    const int span = Span(n);
    const int bulk = use_wide ? span / wide * wide : 0;
    const std::uint16_t* t = total + offset[x];
    k::WinnerResult& w = winners[x];
    w.best_cost = 0xFFFF;
    w.best = 0;
    if (use_wide) FoldFirstMinimum(dw, t, n, 0, bulk, &w.best_cost, &w.best);
    FoldFirstMinimum(d16, t, n, bulk, span, &w.best_cost, &w.best);
    if (w.best_cost == 0xFFFF) w.best = 0;
    w.second_cost = std::min(use_wide ? SecondOutside(dw, t, n, 0, bulk, w.best) : std::uint16_t{0xFFFF},
                             SecondOutside(d16, t, n, bulk, span, w.best));
    const int lane0 = lo[x] - min_disparity;
    std::uint16_t* rc = right_cost + (width - 1 - x + lane0);
    std::uint16_t* rl = right_lane + (width - 1 - x + lane0);
    if (use_wide) OfferToTheRight(dw, t, n, 0, bulk, lane0, rc, rl);
    OfferToTheRight(d16, t, n, bulk, span, lane0, rc, rl);
  }
}

}  // namespace satstereo::range_kernels::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace satstereo::range_kernels {

namespace k = sgm_kernels;

HWY_EXPORT(CostRangeRowKernel);
HWY_EXPORT(AggregateRangeLinesKernel);
HWY_EXPORT(RangeWinnersRowKernel);

void CostRangeRow(const k::CostRowArgs& args, const std::int32_t* lo, const std::uint16_t* count,
                  const std::uint32_t* offset, std::uint8_t* cost) {
  HWY_DYNAMIC_DISPATCH(CostRangeRowKernel)(args, lo, count, offset, cost);
}
void AggregateRangeLines(const RangeLineArgs* lines, int count, int lag) {
  HWY_DYNAMIC_DISPATCH(AggregateRangeLinesKernel)(lines, count, lag);
}
void RangeWinnersRow(const std::uint16_t* total, int width, const std::int32_t* lo, const std::uint16_t* count,
                     const std::uint32_t* offset, int min_disparity, k::WinnerResult* winners,
                     std::uint16_t* right_cost, std::uint16_t* right_lane) {
  HWY_DYNAMIC_DISPATCH(RangeWinnersRowKernel)
  (total, width, lo, count, offset, min_disparity, winners, right_cost, right_lane);
}

// The chosen target's kernels themselves, not the dispatching wrappers.
RangeKernelSet SimdRangeKernels() {
  hwy::ChosenTarget& chosen = hwy::GetChosenTarget();
  if (!chosen.IsInitialized()) chosen.Update(hwy::SupportedTargets());
  return RangeKernelSet{&HWY_DYNAMIC_DISPATCH(CostRangeRowKernel), &HWY_DYNAMIC_DISPATCH(AggregateRangeLinesKernel),
                        &HWY_DYNAMIC_DISPATCH(RangeWinnersRowKernel)};
}

}  // namespace satstereo::range_kernels
#endif  // HWY_ONCE
