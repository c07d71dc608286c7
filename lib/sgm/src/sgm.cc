#include "satstereo/sgm/sgm.h"

#include <hwy/aligned_allocator.h>
#include <hwy/targets.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "large_buffer.h"
#include "satstereo/core/check.h"
#include "satstereo/core/error.h"
#include "satstereo/sgm/disparity_median.h"
#include "satstereo/sgm/sgm_kernels.h"

namespace satstereo {

namespace k = sgm_kernels;

namespace {

// The census window (also read, and ignored, by the AD cost).
k::CensusShape ShapeOf(MatchingCost cost) {
  return cost == MatchingCost::kCensus5x5 ? k::CensusShape{5, 5} : k::CensusShape{9, 7};
}

bool UsesCensus(MatchingCost cost) { return cost != MatchingCost::kAbsoluteDifference; }

// An image padded by replication on every side: `rx` columns and `ry` rows, plus slack after each
// row so that vector loads past the last pixel stay inside the buffer.
struct PaddedImage {
  int rx = 0, ry = 0, stride = 0;
  std::vector<std::uint16_t> pixels;
  const std::uint16_t* Row(int y) const { return pixels.data() + static_cast<std::size_t>(y + ry) * stride + rx; }
};

PaddedImage Pad(ImageView<const std::uint16_t> image, int rx, int ry) {
  PaddedImage p;
  p.rx = rx;
  p.ry = ry;
  p.stride = image.width + 2 * rx + 64;
  p.pixels.assign(static_cast<std::size_t>(image.height + 2 * ry) * p.stride, 0);
  for (int y = -ry; y < image.height + ry; ++y) {
    const std::uint16_t* src = image.row(std::clamp(y, 0, image.height - 1));
    std::uint16_t* dst = p.pixels.data() + static_cast<std::size_t>(y + ry) * p.stride;
    for (int x = -rx; x < image.width + 64; ++x) dst[x + rx] = src[std::clamp(x, 0, image.width - 1)];
  }
  return p;
}

// Path rows with guards: `pixels` entries of PathStride bytes, all 255 until written.
// The kernels write only the lanes, so the guards stay 255 from the first Reset on; a row is reused
// without clearing (a path's first pixel never reads its previous row).
struct PathRow {
  hwy::AlignedFreeUniquePtr<std::uint8_t[]> bytes;
  std::vector<std::uint8_t> minimum;
  int stride = 0;
  int pixels = 0;
  void Reset(int count, int padded_d) {
    if (count == pixels && stride == k::PathStride(padded_d)) return;
    stride = k::PathStride(padded_d);
    pixels = count;
    bytes = hwy::AllocateAligned<std::uint8_t>(static_cast<std::size_t>(count) * stride);
    std::memset(bytes.get(), 255, static_cast<std::size_t>(count) * stride);
    minimum.assign(count, 0);
  }
  std::uint8_t* Lanes(int x) { return bytes.get() + static_cast<std::size_t>(x) * stride + k::kPathGuard; }
};

struct StripResult {
  std::int64_t lr_rejected = 0;
  std::int64_t uniqueness_rejected = 0;
  std::int64_t range_end_rejected = 0;
  double seconds_costs = 0, seconds_forward = 0, seconds_backward = 0;  // census + costs, the two sweeps
};

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Subpixel offset in [-0.5, 0.5] from the costs at best - 1, best, best + 1.
double SubpixelOffset(SubpixelMethod method, double before, double at, double after) {
  if (method == SubpixelMethod::kParabola) {
    const double curvature = before - 2.0 * at + after;
    return curvature > 0.0 ? std::clamp((before - after) / (2.0 * curvature), -0.5, 0.5) : 0.0;
  }
  const double slope = std::max(before, after) - at;
  return slope > 0.0 ? std::clamp((before - after) / (2.0 * slope), -0.5, 0.5) : 0.0;
}

// What both sweeps share: the strip, the penalties, the cost volume and the kernels.
struct SweepContext {
  int width = 0, a = 0, b = 0, padded_d = 0;
  std::uint8_t p1 = 0, p2 = 0;
  const std::uint8_t* adaptive_p2 = nullptr;  // P2 by |intensity step|, or null for a constant P2
  const PaddedImage* image = nullptr;         // the left image, for the adaptive P2
  ImageView<const std::uint8_t> labels;       // the semantic prior's labels, or empty
  std::uint8_t boundary_p2 = 0;               // P2 across a label boundary
  const std::uint8_t* cost = nullptr;         // [y - a][x][padded_d]
  const k::KernelSet* kernels = nullptr;
};

// A path of a sweep and where its previous values come from: kAlong is the pixel before in the
// current row (x - x_direction), kRow(dx) the previous row at x + dx, kRowBeforeLast(dx) the row
// before it (16-path SGM's steep directions). An SGM path has one source; an MGM direction (Facciolo
// et al. 2015) has two and averages their terms.
struct PathSource {
  enum Kind { kNone, kAlong, kRow, kRowBeforeLast } kind = kNone;
  int dx = 0;
};
struct PathSpec {
  PathSource first, second;
};
struct SweepPlan {
  int y_direction = 1, x_direction = 1;
  // Lines are columns (x outer, y inner) instead of rows: kAlong is then the previous pixel of the
  // column and kRow(dx) the previous column at y + dx. MGM's anti-diagonal directions need it.
  bool column_order = false;
  std::vector<PathSpec> paths;  // at most kMaxSweepPaths
};

constexpr int kMaxSweepPaths = 8;

// Each path's rows: the one before last, the previous and the current.
struct SweepRows {
  PathRow before_last[kMaxSweepPaths], previous[kMaxSweepPaths], current[kMaxSweepPaths];
};

// One sweep over the strip in the plan's directions. Each pixel's path sum (plus sum_in's cell when
// given) goes to sum_out(y, x); row_done(y) runs after each row.
template <class SumOut, class LineDone>
void Sweep(const SweepContext& c, SweepRows& rows, const SweepPlan& plan, const std::uint16_t* sum_in, SumOut sum_out,
           LineDone line_done) {
  const int Dp = c.padded_d;
  const std::size_t cells = static_cast<std::size_t>(c.width) * Dp;
  const int count = static_cast<int>(plan.paths.size());
  // A line is a row (inner index x) or, in column order, a column of the strip (inner index y).
  const bool columns = plan.column_order;
  const int line_length = columns ? c.b - c.a : c.width;
  for (int i = 0; i < count; ++i) {
    rows.before_last[i].Reset(line_length, Dp);
    rows.previous[i].Reset(line_length, Dp);
    rows.current[i].Reset(line_length, Dp);
  }
  auto penalty = [&](int x, int y, int px, int py) -> std::uint8_t {
    std::uint8_t p2 = c.p2;
    if (c.adaptive_p2 != nullptr) {
      p2 = c.adaptive_p2[std::abs(static_cast<int>(c.image->Row(y)[x]) - static_cast<int>(c.image->Row(py)[px]))];
    }
    if (!c.labels.empty() && c.labels(x, y) != c.labels(px, py)) p2 = std::min(p2, c.boundary_p2);
    return p2;
  };
  // Outer index u walks the lines, inner index v along a line; (x, y) = rows ? (v, u) : (u, v).
  const int ud = columns ? plan.x_direction : plan.y_direction;
  const int vd = columns ? plan.y_direction : plan.x_direction;
  const int u_lo = columns ? 0 : c.a, u_hi = columns ? c.width : c.b;
  const int v_lo = columns ? c.a : 0, v_hi = columns ? c.b : c.width;
  const int u_first = ud > 0 ? u_lo : u_hi - 1, u_end = ud > 0 ? u_hi : u_lo - 1;
  const int v_first = vd > 0 ? v_lo : v_hi - 1, v_end = vd > 0 ? v_hi : v_lo - 1;
  for (int u = u_first; u != u_end; u += ud) {
    const int lines_done = (u - u_first) * ud;  // lines of this sweep before u
    for (int v = v_first; v != v_end; v += vd) {
      const int x = columns ? u : v, y = columns ? v : u;
      const std::size_t at = static_cast<std::size_t>(y - c.a) * cells + static_cast<std::size_t>(x) * Dp;
      // The kernel takes four paths at a time; a second group adds into the first one's sum.
      for (int group = 0; group < count; group += 4) {
        k::PixelPaths paths;
        paths.count = std::min(4, count - group);
        for (int g = 0; g < paths.count; ++g) {
          const int i = group + g;
          // Resolves a source to its path values, or nothing at the strip or image border.
          auto resolve = [&](const PathSource& s, const std::uint8_t** lanes, std::uint8_t* minimum, std::uint8_t* p2) {
            int sv = v, su = u;
            PathRow* row = nullptr;
            if (s.kind == PathSource::kAlong) {
              sv = v - vd;
              row = &rows.current[i];
            } else if (s.kind == PathSource::kRow && lines_done >= 1) {
              sv = v + s.dx;
              su = u - ud;
              row = &rows.previous[i];
            } else if (s.kind == PathSource::kRowBeforeLast && lines_done >= 2) {
              sv = v + s.dx;
              su = u - 2 * ud;
              row = &rows.before_last[i];
            }
            if (row == nullptr || sv < v_lo || sv >= v_hi) {
              *lanes = nullptr;
              *minimum = 0;
              return;
            }
            const int index = sv - v_lo;
            *lanes = row->Lanes(index);
            *minimum = row->minimum[index];
            const int sx = columns ? su : sv, sy = columns ? sv : su;
            *p2 = std::min(*p2, penalty(x, y, sx, sy));  // MGM: the smaller of its two steps' P2
          };
          std::uint8_t p2 = c.p2;
          resolve(plan.paths[i].first, &paths.previous[g], &paths.previous_min[g], &p2);
          resolve(plan.paths[i].second, &paths.previous2[g], &paths.previous2_min[g], &p2);
          if (paths.previous[g] == nullptr && paths.previous2[g] != nullptr) {  // keep the present one first
            std::swap(paths.previous[g], paths.previous2[g]);
            std::swap(paths.previous_min[g], paths.previous2_min[g]);
          }
          paths.p2[g] = p2;
          paths.out[g] = rows.current[i].Lanes(v - v_lo);
          paths.out_min[g] = &rows.current[i].minimum[v - v_lo];
        }
        std::uint16_t* out = sum_out(y, x);
        const std::uint16_t* in = group == 0 ? (sum_in != nullptr ? sum_in + at : nullptr) : out;
        c.kernels->aggregate_pixel(c.cost + at, paths, c.p1, Dp, in, out);
      }
    }
    for (int i = 0; i < count; ++i) {  // before_last <- previous <- current <- (reused)
      std::swap(rows.before_last[i], rows.previous[i]);
      std::swap(rows.previous[i], rows.current[i]);
    }
    line_done(u);
  }
}

// The sweeps of an aggregation: SGM's two fused sweeps of 2, 4 or 8 paths; MGM's four row sweeps
// (plus two column sweeps with 8 directions), as both sources of a direction must be computed before
// the pixel.
std::vector<SweepPlan> PlanSweeps(const SgmOptions& o) {
  using S = PathSource;
  std::vector<SweepPlan> plans;
  if (o.aggregation == Aggregation::kSgm) {
    for (int direction : {+1, -1}) {
      SweepPlan plan{direction, direction, false, {}};
      plan.paths.push_back({S{S::kAlong, 0}, S{}});
      plan.paths.push_back({S{S::kRow, 0}, S{}});
      if (o.paths >= 8) {
        plan.paths.push_back({S{S::kRow, -1}, S{}});
        plan.paths.push_back({S{S::kRow, +1}, S{}});
      }
      if (o.paths == 16) {  // the knight-move directions (2, 1) and (1, 2), both signs
        plan.paths.push_back({S{S::kRow, -2}, S{}});
        plan.paths.push_back({S{S::kRow, +2}, S{}});
        plan.paths.push_back({S{S::kRowBeforeLast, -1}, S{}});
        plan.paths.push_back({S{S::kRowBeforeLast, +1}, S{}});
      }
      plans.push_back(plan);
    }
  } else {
    // Directions r from the left (with the top), top (with the right), right (with the bottom) and
    // bottom (with the left): the neighbours p - r and p - r rotated by a quarter turn. With 8, the
    // diagonals: (1, 1) and (-1, -1) take both neighbours in the previous row, (1, -1) and (-1, 1)
    // both in the previous column (column sweeps). The last sweep is a row sweep (it decides rows).
    const bool eight = o.paths == 8;
    SweepPlan down_right{+1, +1, false, {{S{S::kAlong, 0}, S{S::kRow, 0}}}};
    if (eight) down_right.paths.push_back({S{S::kRow, -1}, S{S::kRow, +1}});
    SweepPlan down_left{+1, -1, false, {{S{S::kAlong, 0}, S{S::kRow, 0}}}};
    SweepPlan up_left{-1, -1, false, {{S{S::kAlong, 0}, S{S::kRow, 0}}}};
    if (eight) up_left.paths.push_back({S{S::kRow, +1}, S{S::kRow, -1}});
    SweepPlan up_right{-1, +1, false, {{S{S::kAlong, 0}, S{S::kRow, 0}}}};
    plans = {down_right, down_left};
    if (eight) {
      plans.push_back(SweepPlan{+1, +1, true, {{S{S::kRow, +1}, S{S::kRow, -1}}}});  // from x - 1, y -+ 1
      plans.push_back(SweepPlan{+1, -1, true, {{S{S::kRow, -1}, S{S::kRow, +1}}}});  // from x + 1, y -+ 1
    }
    plans.push_back(up_left);
    plans.push_back(up_right);
  }
  return plans;
}

// Winner-take-all of one row of totals: left disparity with uniqueness, left-right check and
// subpixel refinement, the right disparity, and the confidence. A right pixel that is masked has no
// disparity, and a left winner that lands on one (or outside the right image) is no match: where a
// left pixel's whole range falls outside the right image's valid pixels, the paths still carry a
// winner in from the neighbours, which the left-right check would otherwise accept.
class RowWinners {
 public:
  RowWinners(int width, int padded_d)
      : width_(width),
        padded_d_(padded_d),
        right_cost_(width + padded_d),
        right_lane_(width + padded_d),
        winners_(width) {}

  void Decide(const std::uint16_t* total, int y, const SgmOptions& o, const k::KernelSet& kernels,
              ImageView<const std::uint8_t> left_valid, ImageView<const std::uint8_t> right_valid, DisparityMaps* maps,
              StripResult* result) {
    const int D = o.disparities(), Dp = padded_d_, width = width_;
    std::fill(right_cost_.begin(), right_cost_.end(), std::uint16_t{0xFFFF});
    std::fill(right_lane_.begin(), right_lane_.end(), std::uint16_t{0xFFFF});
    kernels.winners_row(total, width, D, Dp, winners_.data(), right_cost_.data(), right_lane_.data());
    float* out_left = maps->left.view().row(y);
    float* out_right = maps->right.view().row(y);
    float* out_confidence = maps->confidence.view().row(y);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int xr = 0; xr < width; ++xr) {
      const int kk = width - 1 - o.min_disparity - xr;
      const bool has =
          kk >= 0 && kk < width + Dp && right_lane_[kk] != 0xFFFF && (right_valid.empty() || right_valid(xr, y) != 0);
      out_right[xr] = has ? static_cast<float>(o.min_disparity + right_lane_[kk]) : nan;
    }
    for (int x = 0; x < width; ++x) {
      const k::WinnerResult& w = winners_[x];
      out_left[x] = nan;
      out_confidence[x] = 0.0f;
      if (!left_valid.empty() && left_valid(x, y) == 0) continue;
      const int d = o.min_disparity + w.best;
      const int xr = x - d;
      if (xr < 0 || xr >= width || (!right_valid.empty() && right_valid(xr, y) == 0)) {
        ++result->lr_rejected;
        continue;
      }
      // A winner at either end of the range is where the cost was still falling: the minimum may lie
      // outside it.
      if (o.reject_range_ends && D > 2 && (w.best == 0 || w.best == D - 1)) {
        ++result->range_end_rejected;
        continue;
      }
      // Uniqueness: the second best (outside +-1) must exceed the best by uniqueness_percent.
      if (o.uniqueness_percent > 0 && w.second_cost != 0xFFFF &&
          static_cast<std::int64_t>(w.second_cost) * 100 <
              static_cast<std::int64_t>(w.best_cost) * (100 + o.uniqueness_percent)) {
        ++result->uniqueness_rejected;
        continue;
      }
      if (o.lr_max_difference_px >= 0.0) {
        const float dr = out_right[xr];
        if (!(std::abs(dr - static_cast<float>(d)) <= o.lr_max_difference_px)) {
          ++result->lr_rejected;
          continue;
        }
      }
      double value = d;
      if (o.subpixel != SubpixelMethod::kNone && w.best > 0 && w.best < D - 1) {
        const std::uint16_t* t = total + static_cast<std::size_t>(x) * Dp;
        value += SubpixelOffset(o.subpixel, t[w.best - 1], t[w.best], t[w.best + 1]);
      }
      out_left[x] = static_cast<float>(value);
      out_confidence[x] = w.second_cost == 0xFFFF ? 1.0f
                                                  : static_cast<float>(w.second_cost - w.best_cost) /
                                                        static_cast<float>(std::max<int>(w.second_cost, 1));
    }
  }

 private:
  int width_, padded_d_;
  std::vector<std::uint16_t> right_cost_, right_lane_;
  std::vector<k::WinnerResult> winners_;
};

// One thread's volumes, grown as needed and kept.
struct StripBuffers {
  internal::LargeBuffer<std::uint8_t> cost;
  internal::LargeBuffer<std::uint16_t> sum;
  internal::LargeBuffer<std::uint16_t> total;  // one row of totals
  internal::LargeBuffer<std::uint64_t> left_census, right_reversed;
  std::vector<std::uint64_t> right_row;
  SweepRows rows;
};

// Census, costs, the sweeps and winner-take-all for output rows [y0, y1), computed on rows [a, b)
// (the strip and its overlap). Writes rows [y0, y1) of the outputs.
StripResult MatchStrip(StripBuffers& buffers, const SemanticPrior* prior, int bit_depth, const PaddedImage& left,
                       const PaddedImage& right, ImageView<const std::uint8_t> left_valid,
                       ImageView<const std::uint8_t> right_valid, int width, int a, int b, int y0, int y1,
                       const SgmOptions& o, const k::KernelSet& kernels, DisparityMaps* maps) {
  const k::CensusShape shape = ShapeOf(o.cost);
  const int D = o.disparities();
  const int Dp = k::PaddedDisparities(D);
  const int rows = b - a;
  const std::size_t cells = static_cast<std::size_t>(width) * Dp;

  const auto start = std::chrono::steady_clock::now();
  // Census of the strip's rows; the right rows reversed for the cost kernel.
  buffers.left_census.Reset(static_cast<std::size_t>(rows) * width);
  buffers.right_reversed.Reset(static_cast<std::size_t>(rows) * width);
  buffers.right_row.resize(width);
  std::uint64_t* left_census = buffers.left_census.get();
  std::uint64_t* right_reversed = buffers.right_reversed.get();
  std::vector<std::uint64_t>& right_row = buffers.right_row;
  std::vector<const std::uint16_t*> window(shape.height);
  for (int y = a; y < b && UsesCensus(o.cost); ++y) {
    for (int r = 0; r < shape.height; ++r) window[r] = left.Row(y - shape.height / 2 + r);
    kernels.census_row(window.data(), width, shape, left_census + static_cast<std::size_t>(y - a) * width);
    for (int r = 0; r < shape.height; ++r) window[r] = right.Row(y - shape.height / 2 + r);
    kernels.census_row(window.data(), width, shape, right_row.data());
    std::reverse_copy(right_row.begin(), right_row.end(), right_reversed + static_cast<std::size_t>(y - a) * width);
  }

  // The semantic prior's census masks: bit k where neighbour k has the centre's label.
  std::vector<std::uint64_t> masks;
  if (prior != nullptr && prior->mask_census) {
    masks.resize(static_cast<std::size_t>(rows) * width);
    const ImageView<const std::uint8_t> labels = prior->labels;
    const int rx = shape.width / 2, ry = shape.height / 2, h = labels.height;
    for (int y = a; y < b; ++y) {
      for (int x = 0; x < width; ++x) {
        const std::uint8_t centre = labels(x, y);
        std::uint64_t bits = 0;
        int bit = 0;
        for (int dy = -ry; dy <= ry; ++dy) {
          for (int dx = -rx; dx <= rx; ++dx) {
            if (dy == 0 && dx == 0) continue;
            const int nx = std::clamp(x + dx, 0, width - 1), ny = std::clamp(y + dy, 0, h - 1);
            if (labels(nx, ny) == centre) bits |= std::uint64_t{1} << bit;
            ++bit;
          }
        }
        masks[static_cast<std::size_t>(y - a) * width + x] = bits;
      }
    }
  }

  // AD scaling: (bits - 6) brings the native range to 0 - 63 (AD alone), one more bit to 0 - 31 (mix).
  const bool uses_ad = o.cost == MatchingCost::kAbsoluteDifference || o.cost == MatchingCost::kCensus9x7PlusAd;
  const int ad_shift = uses_ad ? std::max(0, bit_depth - 6) : -1;
  std::vector<std::uint16_t> right_pixels_reversed(uses_ad ? width : 0);

  // Cost volume [y][x][d] of the strip, 8 bits.
  internal::LargeBuffer<std::uint8_t>& cost = buffers.cost;
  cost.Reset(static_cast<std::size_t>(rows) * cells);
  std::vector<std::uint8_t> valid_reversed(right_valid.empty() ? 0 : width);
  for (int y = a; y < b; ++y) {
    k::CostRowArgs args;
    args.left = left_census + static_cast<std::size_t>(y - a) * width;
    args.right_reversed = right_reversed + static_cast<std::size_t>(y - a) * width;
    if (!masks.empty()) args.left_mask = masks.data() + static_cast<std::size_t>(y - a) * width;
    args.census = UsesCensus(o.cost);
    if (ad_shift >= 0) {
      args.ad_shift = o.cost == MatchingCost::kAbsoluteDifference ? ad_shift : ad_shift + 1;
      args.ad_cap = o.cost == MatchingCost::kAbsoluteDifference ? 63 : 31;
      args.left_pixels = left.Row(y);
      const std::uint16_t* r = right.Row(y);
      std::reverse_copy(r, r + width, right_pixels_reversed.begin());
      args.right_pixels_reversed = right_pixels_reversed.data();
    }
    if (!right_valid.empty()) {
      const std::uint8_t* v = right_valid.row(y);
      std::reverse_copy(v, v + width, valid_reversed.begin());
      args.right_valid_reversed = valid_reversed.data();
    }
    args.width = width;
    args.min_disparity = o.min_disparity;
    args.disparities = D;
    args.padded_d = Dp;
    args.invalid_cost = static_cast<std::uint8_t>(MaxMatchingCost(o.cost));
    kernels.cost_row(args, cost.get() + static_cast<std::size_t>(y - a) * cells);
  }

  // P2 of the step from (px, py) to (x, y): constant, or lowered across intensity edges.
  std::vector<std::uint8_t> adaptive(o.p2_gamma > 0.0 ? 65536 : 0);
  for (std::size_t i = 0; i < adaptive.size(); ++i) {
    const double value = o.p2 / (1.0 + static_cast<double>(i) / o.p2_gamma);
    adaptive[i] = static_cast<std::uint8_t>(std::clamp<long>(std::lround(value), o.p1, o.p2));
  }
  SweepContext sweep;
  sweep.width = width;
  sweep.a = a;
  sweep.b = b;
  sweep.padded_d = Dp;
  sweep.p1 = static_cast<std::uint8_t>(o.p1);
  sweep.p2 = static_cast<std::uint8_t>(o.p2);
  sweep.adaptive_p2 = adaptive.empty() ? nullptr : adaptive.data();
  if (prior != nullptr && prior->relax_across_boundaries) {
    sweep.labels = prior->labels;
    sweep.boundary_p2 =
        static_cast<std::uint8_t>(std::clamp(prior->boundary_p2 < 0 ? o.p1 + 1 : prior->boundary_p2, o.p1, o.p2));
  }
  sweep.image = &left;
  sweep.cost = cost.get();
  sweep.kernels = &kernels;

  const double seconds_costs = SecondsSince(start);
  const auto forward_start = std::chrono::steady_clock::now();
  // Every sweep but the last adds its paths into the stored sum; the last adds the stored sum into
  // one row of totals and decides that row: the total volume is never stored.
  const std::vector<SweepPlan> plans = PlanSweeps(o);
  internal::LargeBuffer<std::uint16_t>& sum = buffers.sum;
  sum.Reset(static_cast<std::size_t>(rows) * cells);
  auto cell = [&](int y, int x) { return sum.get() + static_cast<std::size_t>(y - a) * cells + x * Dp; };
  for (std::size_t i = 0; i + 1 < plans.size(); ++i) {
    Sweep(sweep, buffers.rows, plans[i], i == 0 ? nullptr : sum.get(), cell, [](int) {});
  }
  const double seconds_forward = SecondsSince(forward_start);
  const auto backward_start = std::chrono::steady_clock::now();
  internal::LargeBuffer<std::uint16_t>& total = buffers.total;
  total.Reset(cells);
  RowWinners winners(width, Dp);
  StripResult result;
  result.seconds_costs = seconds_costs;
  result.seconds_forward = seconds_forward;
  Sweep(
      sweep, buffers.rows, plans.back(), sum.get(),
      [&](int, int x) { return total.get() + static_cast<std::size_t>(x) * Dp; },
      [&](int y) {
        if (y >= y0 && y < y1) winners.Decide(total.get(), y, o, kernels, left_valid, right_valid, maps, &result);
      });
  result.seconds_backward = SecondsSince(backward_start);
  return result;
}

// cv::filterSpeckles on the disparity in 1/16 px, then NaN where it removed a region.
std::int64_t RemoveSpeckles(const SgmOptions& o, Image<float>* disparity, Image<float>* confidence) {
  const int w = disparity->width(), h = disparity->height();
  cv::Mat fixed(h, w, CV_16S);
  const std::int16_t invalid = std::numeric_limits<std::int16_t>::min();
  for (int y = 0; y < h; ++y) {
    const float* d = disparity->view().row(y);
    auto* f = fixed.ptr<std::int16_t>(y);
    for (int x = 0; x < w; ++x)
      f[x] = std::isfinite(d[x]) ? static_cast<std::int16_t>(std::lround(d[x] * 16.0f)) : invalid;
  }
  cv::filterSpeckles(fixed, invalid, o.speckle_max_size, o.speckle_max_difference_px * 16.0);
  std::int64_t removed = 0;
  for (int y = 0; y < h; ++y) {
    float* d = disparity->view().row(y);
    float* c = confidence->view().row(y);
    const auto* f = fixed.ptr<std::int16_t>(y);
    for (int x = 0; x < w; ++x) {
      if (f[x] == invalid && std::isfinite(d[x])) {
        d[x] = std::numeric_limits<float>::quiet_NaN();
        c[x] = 0.0f;
        ++removed;
      }
    }
  }
  return removed;
}

// Background filling along rows: an invalid run takes the background disparity of its valid ends.
std::int64_t FillHoles(ImageView<const std::uint8_t> left_valid, bool background_is_smaller, Image<float>* disparity,
                       Image<float>* confidence) {
  std::int64_t filled = 0;
  const int w = disparity->width();
  for (int y = 0; y < disparity->height(); ++y) {
    float* d = disparity->view().row(y);
    float* c = confidence->view().row(y);
    auto fillable = [&](int x) { return !std::isfinite(d[x]) && (left_valid.empty() || left_valid(x, y) != 0); };
    for (int x = 0; x < w;) {
      if (!fillable(x)) {
        ++x;
        continue;
      }
      int end = x;
      while (end < w && fillable(end)) ++end;
      const float before = x > 0 ? d[x - 1] : std::numeric_limits<float>::quiet_NaN();
      const float after = end < w ? d[end] : std::numeric_limits<float>::quiet_NaN();
      // fmin / fmax return the finite one when only one is.
      const float value = background_is_smaller ? std::fmin(before, after) : std::fmax(before, after);
      if (std::isfinite(value)) {
        for (int i = x; i < end; ++i) {
          d[i] = value;
          c[i] = -1.0f;
        }
        filled += end - x;
      }
      x = end;
    }
  }
  return filled;
}

}  // namespace

// Bytes of scratch per row of a strip: cost (1 per disparity lane) and path sum (2) volumes, census
// rows and masks (24), and the path rows (8 x (lanes + 64) per pixel of a row, amortized over the
// strip's rows, counted here for a 64-row strip).
namespace {
std::int64_t StripBytesPerRow(int width, const SgmOptions& o) {
  const std::int64_t Dp = k::PaddedDisparities(o.disparities());
  return static_cast<std::int64_t>(width) * (3 * Dp + 24 + (8 * (Dp + 64)) / 64);
}
}  // namespace

struct MatchWorkspace::Impl {
  std::vector<std::unique_ptr<StripBuffers>> threads;
};
MatchWorkspace::MatchWorkspace() : impl_(std::make_unique<Impl>()) {}
MatchWorkspace::~MatchWorkspace() = default;

int MaxMatchingCost(MatchingCost cost) {
  switch (cost) {
    case MatchingCost::kCensus5x5: return 24;
    case MatchingCost::kCensus9x7: return 62;
    case MatchingCost::kAbsoluteDifference: return 63;
    case MatchingCost::kCensus9x7PlusAd: return 62 + 31;
  }
  return 62;
}

SgmOptions SgmOptions::Satellite() {
  SgmOptions o;
  o.aggregation = Aggregation::kMgm;
  o.cost = MatchingCost::kCensus5x5;
  o.median_radius = 4;
  o.uniqueness_percent = 20;
  o.strip_memory_mb = 256;
  return o;
}

bool SgmOptions::Check(std::string* why) const {
  if (max_disparity < min_disparity) {
    return CheckFailed(
        why, "empty disparity range [" + std::to_string(min_disparity) + ", " + std::to_string(max_disparity) + "]");
  }
  if (std::abs(min_disparity) > 100000 || std::abs(max_disparity) > 100000) {
    return CheckFailed(why, "absurd disparity bound");
  }
  if (disparities() > 1024)
    return CheckFailed(why, "more than 1024 disparities (" + std::to_string(disparities()) + ")");
  if (paths != 4 && paths != 8 && paths != 16) {
    return CheckFailed(why, "paths must be 4, 8 or 16, not " + std::to_string(paths));
  }
  if (aggregation == Aggregation::kMgm && paths != 4 && paths != 8)
    return CheckFailed(why, "MGM runs 4 or 8 directions");
  if (p1 < 0 || p2 < p1) return CheckFailed(why, "penalties must satisfy 0 <= P1 <= P2");
  if (MaxMatchingCost(cost) + p2 > 255) {
    return CheckFailed(why, "P2 = " + std::to_string(p2) + " too large for 8-bit path costs (max cost " +
                                std::to_string(MaxMatchingCost(cost)) + " + P2 must be <= 255)");
  }
  return CheckFieldRanges(*this, why);
}

std::string MatchSummary::BriefReport() const {
  char text[256];
  const double total = static_cast<double>(width) * height;
  std::snprintf(
      text, sizeof(text),
      "%dx%d, %d disparities: %.1f%% valid (LR rejected %.1f%%, not unique %.1f%%, at the range's ends %.1f%%, "
      "speckles %.1f%%), "
      "%.3f s, %s",
      width, height, disparities, 100.0 * valid_pixels / std::max(total, 1.0),
      100.0 * lr_rejected / std::max(total, 1.0), 100.0 * uniqueness_rejected / std::max(total, 1.0),
      100.0 * range_end_rejected / std::max(total, 1.0), 100.0 * speckle_rejected / std::max(total, 1.0), seconds,
      simd_target.c_str());
  return text;
}

DisparityMaps MatchStereo(ImageView<const std::uint16_t> left, ImageView<const std::uint16_t> right,
                          const SgmOptions& options, ImageView<const std::uint8_t> left_valid,
                          ImageView<const std::uint8_t> right_valid, const Progress& progress,
                          MatchWorkspace* workspace, const SemanticPrior* prior) {
  const auto start = std::chrono::steady_clock::now();
  MatchWorkspace local;
  MatchWorkspace::Impl& ws = (workspace != nullptr ? workspace : &local)->impl();
  while (static_cast<int>(ws.threads.size()) < omp_get_max_threads()) {
    ws.threads.push_back(std::make_unique<StripBuffers>());
  }
  std::string why;
  if (!options.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "stereo matching: " + why);
  if (left.empty() || right.empty()) throw Error(ErrorCategory::kInvalidInput, "stereo matching: empty image");
  if (left.width != right.width || left.height != right.height) {
    throw Error(ErrorCategory::kInvalidInput, "stereo matching: left " + std::to_string(left.width) + "x" +
                                                  std::to_string(left.height) + " and right " +
                                                  std::to_string(right.width) + "x" + std::to_string(right.height) +
                                                  " differ in size (rectified pairs have one size)");
  }
  auto check_mask = [&](ImageView<const std::uint8_t> mask, const char* name) {
    if (!mask.empty() && (mask.width != left.width || mask.height != left.height)) {
      throw Error(ErrorCategory::kInvalidInput, std::string("stereo matching: ") + name + " mask size differs");
    }
  };
  check_mask(left_valid, "left");
  check_mask(right_valid, "right");
  if (prior != nullptr) {
    if (prior->labels.width != left.width || prior->labels.height != left.height) {
      throw Error(ErrorCategory::kInvalidInput, "stereo matching: the label image is not the left image's size");
    }
    if (prior->boundary_p2 > options.p2) {
      throw Error(ErrorCategory::kInvalidInput, "stereo matching: boundary_p2 above P2 would stiffen boundaries");
    }
  }
  // Water is unmeasurable: it joins the left mask, so it is neither matched nor filled.
  Image<std::uint8_t> valid_with_water;
  std::int64_t water_pixels = 0;
  if (prior != nullptr && prior->water_invalid && !prior->water_labels.empty()) {
    valid_with_water = Image<std::uint8_t>(left.width, left.height, 1);
    for (int y = 0; y < left.height; ++y) {
      for (int x = 0; x < left.width; ++x) {
        const std::uint8_t label = prior->labels(x, y);
        const bool water =
            std::find(prior->water_labels.begin(), prior->water_labels.end(), label) != prior->water_labels.end();
        water_pixels += water;
        valid_with_water.view()(x, y) = (left_valid.empty() || left_valid(x, y) != 0) && !water;
      }
    }
    left_valid = valid_with_water.view();
  }

  const int width = left.width, height = left.height;
  const k::CensusShape shape = ShapeOf(options.cost);
  int bit_depth = options.bit_depth;
  if (bit_depth == 0) {  // the highest bit set in either image
    std::uint16_t all = 0;
    for (auto view : {left, right}) {
      for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) all |= view(x, y);
      }
    }
    bit_depth = std::max(1, static_cast<int>(std::bit_width(all)));
  }
  const PaddedImage left_padded = Pad(left, shape.width / 2 + 1, shape.height / 2);
  const PaddedImage right_padded = Pad(right, shape.width / 2 + 1, shape.height / 2);
  const k::KernelSet kernels = options.use_reference_kernels ? k::ReferenceKernels() : k::SimdKernels();

  DisparityMaps maps;
  maps.left.Reset(width, height);
  maps.right.Reset(width, height);
  maps.confidence.Reset(width, height);
  // The memory budget first shortens the strips (which changes the result, as any tiling does), then
  // limits how many run at once (which does not): results never depend on the thread count.
  const std::int64_t row_bytes = StripBytesPerRow(width, options);
  int tile_rows = options.tile_rows;
  int concurrent = omp_get_max_threads();
  // The rows of a strip that `mb` MiB hold besides the strip's overlaps above and below.
  const auto rows_in = [&](int mb) {
    return (static_cast<std::int64_t>(mb) << 20) / row_bytes - 2 * options.tile_overlap_rows;
  };
  if (options.strip_memory_mb > 0) {
    tile_rows = static_cast<int>(std::clamp<std::int64_t>(rows_in(options.strip_memory_mb), 8, tile_rows));
  }
  if (options.memory_budget_mb > 0) {
    const std::int64_t budget = static_cast<std::int64_t>(options.memory_budget_mb) << 20;
    const std::int64_t fitting_rows = rows_in(options.memory_budget_mb);
    if (fitting_rows < 8) {
      throw Error(ErrorCategory::kOutOfMemoryBudget,
                  "stereo matching: " + std::to_string(options.memory_budget_mb) + " MiB cannot hold one strip of " +
                      std::to_string(width) + " x " + std::to_string(8 + 2 * options.tile_overlap_rows) +
                      " pixels at " + std::to_string(k::PaddedDisparities(options.disparities())) +
                      " padded disparities; tile the image or raise the budget");
    }
    tile_rows = static_cast<int>(std::min<std::int64_t>(tile_rows, fitting_rows));
    const std::int64_t strip_bytes = row_bytes * (tile_rows + 2 * options.tile_overlap_rows);
    concurrent = static_cast<int>(std::clamp<std::int64_t>(budget / strip_bytes, 1, concurrent));
  }
  const int strips = (height + tile_rows - 1) / tile_rows;
  std::vector<StripResult> results(strips);
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  std::atomic<int> done{0};
#pragma omp parallel for schedule(dynamic, 1) num_threads(concurrent)
  for (int s = 0; s < strips; ++s) {
    if (stop.load()) continue;
    try {
      const int y0 = s * tile_rows, y1 = std::min(height, y0 + tile_rows);
      const int a = std::max(0, y0 - options.tile_overlap_rows), b = std::min(height, y1 + options.tile_overlap_rows);
      results[s] = MatchStrip(*ws.threads[omp_get_thread_num()], prior, bit_depth, left_padded, right_padded,
                              left_valid, right_valid, width, a, b, y0, y1, options, kernels, &maps);
      const int finished = ++done;
      if (omp_get_thread_num() == 0) progress.Report(static_cast<double>(finished) / strips, "matching");
    } catch (...) {
#pragma omp critical(satstereo_sgm_failure)
      if (!failure) failure = std::current_exception();
      stop = true;
    }
  }
  if (failure) std::rethrow_exception(failure);

  MatchSummary& summary = maps.summary;
  summary.width = width;
  summary.height = height;
  summary.disparities = options.disparities();
  summary.water_pixels = water_pixels;
  for (const StripResult& r : results) {
    summary.lr_rejected += r.lr_rejected;
    summary.uniqueness_rejected += r.uniqueness_rejected;
    summary.range_end_rejected += r.range_end_rejected;
    summary.thread_seconds_costs += r.seconds_costs;
    summary.thread_seconds_forward += r.seconds_forward;
    summary.thread_seconds_backward += r.seconds_backward;
  }
  const auto post_start = std::chrono::steady_clock::now();
  if (options.refine_radius > 0) {
    SubpixelRefinementOptions refine;
    refine.radius = options.refine_radius;
    summary.refined_pixels = RefineSubpixel(left, right, refine, maps.left.view());
  }
  if (options.speckle_max_size > 0) summary.speckle_rejected = RemoveSpeckles(options, &maps.left, &maps.confidence);
  if (options.median_radius > 0)
    summary.median_changed = MedianFilterDisparity(maps.left.view(), options.median_radius);
  if (options.fill)
    summary.filled_pixels = FillHoles(left_valid, options.fill_background_is_smaller, &maps.left, &maps.confidence);
  for (int y = 0; y < height; ++y) {
    const float* d = maps.left.view().row(y);
    for (int x = 0; x < width; ++x) {
      summary.valid_pixels += std::isfinite(d[x]) ? 1 : 0;
      if (!left_valid.empty() && left_valid(x, y) == 0) ++summary.masked_pixels;
    }
  }
  summary.seconds_post = SecondsSince(post_start);
  summary.simd_target =
      options.use_reference_kernels ? "reference" : hwy::TargetName(hwy::SupportedAndGeneratedTargets().front());
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  progress.Report(1.0, "matching");
  return maps;
}

DisparityMaps MatchStereo(ImageView<const std::uint8_t> left, ImageView<const std::uint8_t> right,
                          const SgmOptions& options, ImageView<const std::uint8_t> left_valid,
                          ImageView<const std::uint8_t> right_valid, const Progress& progress,
                          MatchWorkspace* workspace, const SemanticPrior* prior) {
  // Widening to 16 bits is exact: the census compares the same values.
  auto widen = [](ImageView<const std::uint8_t> image) {
    Image<std::uint16_t> wide(std::max(image.width, 0), std::max(image.height, 0));
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) wide.view()(x, y) = image(x, y);
    }
    return wide;
  };
  if (left.empty() || right.empty()) throw Error(ErrorCategory::kInvalidInput, "stereo matching: empty image");
  const Image<std::uint16_t> l = widen(left), r = widen(right);
  return MatchStereo(l.view(), r.view(), options, left_valid, right_valid, progress, workspace, prior);
}

}  // namespace satstereo
