// The full-volume matcher: every pixel searches [min_disparity, max_disparity], in strips of rows
// that run in parallel (the strips do not depend on the thread count, so neither does the result).

#include <hwy/aligned_allocator.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <exception>
#include <limits>
#include <vector>

#include "large_buffer.h"
#include "left_winner.h"
#include "match_engines.h"
#include "path_penalties.h"
#include "satstereo/core/error.h"
#include "strip_costs.h"
#include "strips.h"
#include "sweep_plan.h"

namespace satstereo::internal {

namespace k = sgm_kernels;

namespace {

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

// What the sweeps share: the strip, the penalties, the cost volume and the kernels.
struct SweepContext {
  int width = 0, a = 0, b = 0, padded_d = 0;
  const PathPenalties* penalties = nullptr;
  const std::uint8_t* cost = nullptr;  // [y - a][x][padded_d]
  const k::KernelSet* kernels = nullptr;
};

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
            *p2 = std::min(*p2, c.penalties->P2(x, y, sx, sy));  // MGM: the smaller of its two steps' P2
          };
          std::uint8_t p2 = c.penalties->p2();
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
        c.kernels->aggregate_pixel(c.cost + at, paths, c.penalties->p1(), Dp, in, out);
      }
    }
    for (int i = 0; i < count; ++i) {  // before_last <- previous <- current <- (reused)
      std::swap(rows.before_last[i], rows.previous[i]);
      std::swap(rows.previous[i], rows.current[i]);
    }
    line_done(u);
  }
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
    std::uint8_t* out_fate = maps->fate.empty() ? nullptr : maps->fate.view().row(y);
    for (int x = 0; x < width; ++x) {
      const k::WinnerResult& w = winners_[x];
      out_left[x] = nan;
      out_confidence[x] = 0.0f;
      if (out_fate != nullptr) out_fate[x] = static_cast<std::uint8_t>(PixelFate::kNotMatched);
      if (!left_valid.empty() && left_valid(x, y) == 0) continue;
      const int xr = x - (o.min_disparity + w.best);
      const bool right_pixel = xr >= 0 && xr < width && (right_valid.empty() || right_valid(xr, y) != 0);
      const WinnerCheck check =
          CheckLeftWinner(o, w, o.min_disparity, D, total + static_cast<std::size_t>(x) * Dp, right_pixel,
                          right_pixel ? out_right[xr] : nan, &out_left[x], &out_confidence[x]);
      if (out_fate != nullptr) out_fate[x] = FateOf(check);
      result->lr_rejected += check == WinnerCheck::kNoRightPixel || check == WinnerCheck::kLeftRight;
      result->range_end_rejected += check == WinnerCheck::kRangeEnd;
      result->uniqueness_rejected += check == WinnerCheck::kNotUnique;
    }
  }

 private:
  int width_, padded_d_;
  std::vector<std::uint16_t> right_cost_, right_lane_;
  std::vector<k::WinnerResult> winners_;
};

}  // namespace

// One thread's volumes, grown as needed and kept.
struct FullVolumeBuffers {
  StripCosts costs;
  LargeBuffer<std::uint8_t> cost;
  LargeBuffer<std::uint16_t> sum;
  LargeBuffer<std::uint16_t> total;  // one row of totals
  SweepRows rows;
};
void FullVolumeBuffersDeleter::operator()(FullVolumeBuffers* buffers) const { delete buffers; }

namespace {

// Census, costs, the sweeps and winner-take-all for output rows [y0, y1), computed on rows [a, b)
// (the strip and its overlap). Writes rows [y0, y1) of the outputs.
StripResult MatchStrip(FullVolumeBuffers& buffers, const MatchInputs& in, const PathPenalties& penalties, int a, int b,
                       int y0, int y1, const SgmOptions& o, DisparityMaps* maps) {
  const int width = in.left.width;
  const int D = o.disparities();
  const int Dp = k::PaddedDisparities(D);
  const int rows = b - a;
  const std::size_t cells = static_cast<std::size_t>(width) * Dp;
  const k::KernelSet& kernels = *in.kernels;

  const auto start = std::chrono::steady_clock::now();
  buffers.costs.Prepare(*in.left_padded, *in.right_padded, in.prior, width, a, b, o.cost, in.bit_depth, kernels);
  // Cost volume [y][x][d] of the strip, 8 bits.
  LargeBuffer<std::uint8_t>& cost = buffers.cost;
  cost.Reset(static_cast<std::size_t>(rows) * cells);
  for (int y = a; y < b; ++y) {
    k::CostRowArgs args = buffers.costs.RowArgs(y, *in.left_padded, *in.right_padded, in.right_valid);
    args.min_disparity = o.min_disparity;
    args.disparities = D;
    args.padded_d = Dp;
    kernels.cost_row(args, cost.get() + static_cast<std::size_t>(y - a) * cells);
  }

  SweepContext sweep;
  sweep.width = width;
  sweep.a = a;
  sweep.b = b;
  sweep.padded_d = Dp;
  sweep.penalties = &penalties;
  sweep.cost = cost.get();
  sweep.kernels = &kernels;

  const double seconds_costs = SecondsSince(start);
  const auto forward_start = std::chrono::steady_clock::now();
  // Every sweep but the last adds its paths into the stored sum; the last adds the stored sum into
  // one row of totals and decides that row: the total volume is never stored.
  const std::vector<SweepPlan> plans = PlanSweeps(o);
  LargeBuffer<std::uint16_t>& sum = buffers.sum;
  sum.Reset(static_cast<std::size_t>(rows) * cells);
  auto cell = [&](int y, int x) { return sum.get() + static_cast<std::size_t>(y - a) * cells + x * Dp; };
  for (std::size_t i = 0; i + 1 < plans.size(); ++i) {
    Sweep(sweep, buffers.rows, plans[i], i == 0 ? nullptr : sum.get(), cell, [](int) {});
  }
  const double seconds_forward = SecondsSince(forward_start);
  const auto backward_start = std::chrono::steady_clock::now();
  LargeBuffer<std::uint16_t>& total = buffers.total;
  total.Reset(cells);
  RowWinners winners(width, Dp);
  StripResult result;
  result.seconds_costs = seconds_costs;
  result.seconds_forward = seconds_forward;
  Sweep(
      sweep, buffers.rows, plans.back(), sum.get(),
      [&](int, int x) { return total.get() + static_cast<std::size_t>(x) * Dp; },
      [&](int y) {
        if (y >= y0 && y < y1) winners.Decide(total.get(), y, o, kernels, in.left_valid, in.right_valid, maps, &result);
      });
  result.seconds_backward = SecondsSince(backward_start);
  return result;
}

// Bytes of scratch per row of a strip: cost (1 per disparity lane) and path sum (2) volumes, census
// rows and masks (24), and the path rows (8 x (lanes + 64) per pixel of a row, amortized over the
// strip's rows, counted here for a 64-row strip).
std::int64_t StripBytesPerRow(int width, const SgmOptions& o) {
  const std::int64_t Dp = k::PaddedDisparities(o.disparities());
  return static_cast<std::int64_t>(width) * (3 * Dp + 24 + (8 * (Dp + 64)) / 64);
}

}  // namespace

void MatchFullVolume(const MatchInputs& in, const SgmOptions& options, const Progress& progress,
                     WorkspaceThreads& threads, DisparityMaps* maps) {
  const int width = in.left.width, height = in.left.height;
  const PathPenalties penalties(options, in.left_padded, in.prior);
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
  MatchStrips(
      height, tile_rows, options.tile_overlap_rows, concurrent, progress,
      [&](int a, int b, int y0, int y1) {
        ThreadBuffers& buffers = *threads[omp_get_thread_num()];
        if (!buffers.full) buffers.full.reset(new FullVolumeBuffers);
        return MatchStrip(*buffers.full, in, penalties, a, b, y0, y1, options, maps);
      },
      &maps->summary);
  maps->summary.searched_cells += static_cast<std::int64_t>(width) * height * options.disparities();
}

}  // namespace satstereo::internal
