// The matcher over per-pixel ranges (search_ranges.h): each pixel's costs, path values and sums hold
// its own range only, padded to units of 16 lanes (range_kernels.h), so that the work and the memory
// of a strip follow what its pixels search rather than the widest range. The aggregation is the
// full-volume matcher's (the same sweeps, sweep_plan.h, and the same arithmetic); a path step between
// two pixels whose ranges differ reads the previous pixel's values at the current pixel's
// disparities, and 255 (no value) where the previous pixel has none, as in tSGM (Rothermel et al.
// 2012). With every pixel over the whole range it gives the full-volume matcher's bits.

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cassert>
#include <chrono>
#include <cstring>
#include <exception>
#include <limits>
#include <vector>

#include "large_buffer.h"
#include "left_winner.h"
#include "match_engines.h"
#include "path_penalties.h"
#include "satstereo/core/byte_count.h"
#include "satstereo/core/error.h"
#include "satstereo/sgm/range_kernels.h"
#include "strip_costs.h"
#include "strips.h"
#include "sweep_plan.h"

namespace satstereo::internal {

namespace k = sgm_kernels;
namespace rk = range_kernels;
using rk::kRangeUnit;
using rk::Span;

namespace {

using rk::kLineGuard;

// Where each pixel of a line keeps its path values over its range: [guard][lanes of the line's first
// pixel][guard][lanes of the next]... (range_kernels.h), made for each line from its pixels' spans;
// every path of a sweep lays its values out alike.
struct LineLayout {
  std::vector<std::uint32_t> slot;
  std::vector<std::uint16_t> span;
  std::vector<std::int32_t> lo;
  std::size_t bytes = 0;
  int widest = 0;
  // The line's left intensities and labels, for the adaptive P2 and the label boundaries.
  std::vector<int> intensity;
  std::vector<std::uint8_t> label;

  template <class RangeOf>
  void Make(int length, RangeOf range_of) {
    slot.resize(length);
    span.resize(length);
    lo.resize(length);
    std::size_t running = kLineGuard;
    widest = 0;
    for (int i = 0; i < length; ++i) {
      std::int32_t first = 0;
      int count = 0;
      range_of(i, &first, &count);
      slot[i] = static_cast<std::uint32_t>(running);
      span[i] = static_cast<std::uint16_t>(Span(count));
      lo[i] = first;
      widest = std::max(widest, static_cast<int>(span[i]));
      running += span[i] + kLineGuard;
    }
    bytes = running;
  }
  rk::RangeLineLayout View() const { return {slot.data(), span.data(), lo.data()}; }
};

// One path's values over a line, in its layout, and each pixel's minimum.
struct PathLine {
  std::vector<std::uint8_t> bytes;
  std::vector<std::uint8_t> minimum;
  void Fit(const LineLayout& layout) {
    if (bytes.size() < layout.bytes) bytes.resize(layout.bytes);
    minimum.resize(layout.slot.size());
  }
};

}  // namespace

// One thread's volumes and lines, grown as needed and kept.
struct RangeBuffers {
  StripCosts costs;
  LargeBuffer<std::uint8_t> cost;
  LargeBuffer<std::uint16_t> sum;
  std::vector<std::uint16_t> total;      // one row of totals
  std::vector<std::uint32_t> row_start;  // per row of the strip: its first lane in the volumes
  std::vector<std::uint32_t> offset;     // per pixel of the strip: its first lane after its row's start
  LineLayout layouts[4];                 // the two lines before and the pair being swept
  PathLine lines[4][kMaxSweepPaths];
  std::vector<std::size_t> cell[2], out_cell[2];  // per pixel of each line of the pair
  std::vector<std::uint8_t> step_p2[2][kMaxSweepPaths];
  std::vector<std::uint8_t> scratch[2];
  std::vector<std::uint16_t> right_cost, right_lane;
  std::vector<k::WinnerResult> winners;
};
void RangeBuffersDeleter::operator()(RangeBuffers* buffers) const { delete buffers; }

namespace {

// What a strip's sweeps share.
struct RangeSweepContext {
  int width = 0, a = 0, b = 0;
  const DisparitySearchRanges* ranges = nullptr;
  const PathPenalties* penalties = nullptr;
  const std::uint8_t* cost = nullptr;
  const std::uint32_t* row_start = nullptr;
  const std::uint32_t* offset = nullptr;
  const rk::RangeKernelSet* kernels = nullptr;
};

// The shape of a sweep's lines: outer index u walks the lines, inner index v along a line;
// (x, y) = columns ? (u, v) : (v, u).
struct SweepLines {
  bool columns = false;
  int v_lo = 0, length = 0, vd = 0;  // along a line: its first index, its length, its direction
  bool adaptive = false;             // P2 adapts to the intensities (and labels)
};

// The kernel's arguments for line u, the k-th of its pair, in slot `current` of the four lines
// (prev and prev2 its earlier ones): its layout of the pixels' ranges, its cells, its paths and
// their sources with each step's P2.
template <class OutCell>
void PrepareLine(const RangeSweepContext& c, RangeBuffers& buffers, const SweepPlan& plan, const SweepLines& g, int u,
                 int k, int lines_done, int current, int prev, int prev2, const std::uint16_t* sum_in,
                 std::uint16_t* sum_out, OutCell& out_cell, rk::RangeLineArgs* line) {
  const int count = static_cast<int>(plan.paths.size());
  const int width = c.width, length = g.length, v_lo = g.v_lo, vd = g.vd;
  const bool columns = g.columns, adaptive = g.adaptive;
  const std::int32_t* range_lo = c.ranges->lo.data();
  const std::uint16_t* range_count = c.ranges->count.data();
  LineLayout& layout = buffers.layouts[current];
  const auto pixel = [&](int i) {
    const int v = v_lo + i;
    return columns ? static_cast<std::size_t>(v) * width + u : static_cast<std::size_t>(u) * width + v;
  };
  layout.Make(length, [&](int i, std::int32_t* first, int* n) {
    *first = range_lo[pixel(i)];
    *n = range_count[pixel(i)];
  });
  if (adaptive) {
    layout.intensity.resize(length);
    layout.label.assign(length, 0);
    const PaddedImage& image = *c.penalties->image();
    const ImageView<const std::uint8_t> labels = c.penalties->labels();
    for (int i = 0; i < length; ++i) {
      const int v = v_lo + i;
      const int x = columns ? u : v, y = columns ? v : u;
      layout.intensity[i] = image.Row(y)[x];
      if (!labels.empty()) layout.label[i] = labels(x, y);
    }
  }
  std::size_t* cell = buffers.cell[k].data();
  std::size_t* to = buffers.out_cell[k].data();
  for (int i = 0; i < length; ++i) {
    const int v = v_lo + i;
    const int x = columns ? u : v, y = columns ? v : u;
    cell[i] = static_cast<std::size_t>(c.row_start[y - c.a]) + c.offset[static_cast<std::size_t>(y - c.a) * width + x];
    to[i] = out_cell(y, cell[i], k);
  }
  rk::RangeLineArgs& a = *line;
  a.length = length;
  a.reverse = vd < 0;
  a.layout = layout.View();
  a.cost = c.cost;
  a.sum_in = sum_in;
  a.sum_out = sum_out;
  a.cell = cell;
  a.out_cell = to;
  a.p1 = c.penalties->p1();
  a.p2 = c.penalties->p2();
  a.paths = count;
  for (int i = 0; i < count; ++i) {
    PathLine& values = buffers.lines[current][i];
    values.Fit(layout);
    rk::RangeLinePath& path = a.path[i];
    path.bytes = values.bytes.data();
    path.minimum = values.minimum.data();
    std::uint8_t* p2 = adaptive ? buffers.step_p2[k][i].data() : nullptr;
    if (adaptive) std::fill_n(p2, length, c.penalties->p2());
    for (int side = 0; side < 2; ++side) {
      const PathSource& s = side == 0 ? plan.paths[i].first : plan.paths[i].second;
      rk::RangeLineSource& source = path.source[side];
      int from_line = -1;
      if (s.kind == PathSource::kAlong) {
        from_line = current;
        source.dv = -vd;
      } else if (s.kind == PathSource::kRow && lines_done >= 1) {
        from_line = prev;
        source.dv = s.dx;
      } else if (s.kind == PathSource::kRowBeforeLast && lines_done >= 2) {
        from_line = prev2;
        source.dv = s.dx;
      }
      if (from_line < 0) continue;
      source.present = true;
      source.layout = buffers.layouts[from_line].View();
      source.bytes = buffers.lines[from_line][i].bytes.data();
      source.minimum = buffers.lines[from_line][i].minimum.data();
      if (!adaptive) continue;
      // The step's P2 at each pixel that has this source: MGM takes the smaller of its two steps'.
      const LineLayout& from = buffers.layouts[from_line];
      const int first = std::max(0, -source.dv), end = std::min(length, length - source.dv);
      for (int iv = first; iv < end; ++iv) {
        const int j = iv + source.dv;
        if (layout.span[iv] == 0 || from.span[j] == 0) continue;
        p2[iv] = std::min(p2[iv],
                          c.penalties->P2Of(layout.intensity[iv], from.intensity[j], layout.label[iv], from.label[j]));
      }
    }
    path.p2 = p2;
  }
  buffers.scratch[k].resize(static_cast<std::size_t>(2 * kMaxSweepPaths) * (layout.widest + 2));
  a.scratch = buffers.scratch[k].data();
  a.scratch_stride = layout.widest + 2;
}

// One sweep over the strip in the plan's directions, two lines at a time (range_kernels.h): each
// pixel's path sum (plus sum_in's lanes when given) goes to sum_out + out_cell(y, its cell, k), k the
// line's place in its pair; line_done(u, k) runs after each pair, for each of its lines.
template <class OutCell, class LineDone>
void SweepRanges(const RangeSweepContext& c, RangeBuffers& buffers, const SweepPlan& plan, const std::uint16_t* sum_in,
                 std::uint16_t* sum_out, OutCell out_cell, LineDone line_done) {
  const int count = static_cast<int>(plan.paths.size());
  SweepLines g;
  g.columns = plan.column_order;
  const int ud = g.columns ? plan.x_direction : plan.y_direction;
  g.vd = g.columns ? plan.y_direction : plan.x_direction;
  const int u_lo = g.columns ? 0 : c.a, u_hi = g.columns ? c.width : c.b;
  g.v_lo = g.columns ? c.a : 0;
  g.length = (g.columns ? c.b : c.width) - g.v_lo;
  const int u_first = ud > 0 ? u_lo : u_hi - 1, u_end = ud > 0 ? u_hi : u_lo - 1;
  g.adaptive = !c.penalties->constant();
  // The second line of a pair runs behind the first by more than its sources reach into it.
  int lag = 1;
  for (const PathSpec& p : plan.paths) {
    for (const PathSource& s : {p.first, p.second}) {
      if (s.kind == PathSource::kRow) lag = std::max(lag, std::abs(s.dx) + 1);
    }
  }
  for (int k = 0; k < 2; ++k) {
    buffers.cell[k].resize(g.length);
    buffers.out_cell[k].resize(g.length);
    for (int i = 0; i < count; ++i) buffers.step_p2[k][i].resize(g.adaptive ? g.length : 0);
  }
  int before_last = 0, previous = 1, spare[2] = {2, 3};  // which of the four lines is which
  for (int u0 = u_first; u0 != u_end;) {
    const int pair = u0 + ud != u_end ? 2 : 1;
    rk::RangeLineArgs args[2];
    int slot_of[2];
    for (int k = 0; k < pair; ++k) {
      const int u = u0 + k * ud;
      slot_of[k] = spare[k];
      // This line's earlier lines: for the second of a pair, the first is the previous one.
      PrepareLine(c, buffers, plan, g, u, k, (u - u_first) * ud, spare[k], k == 0 ? previous : spare[0],
                  k == 0 ? before_last : previous, sum_in, sum_out, out_cell, &args[k]);
    }
    c.kernels->aggregate_lines(args, pair, lag);
    // The pair's lines become the previous ones; the two they replace are free.
    const int freed[2] = {before_last, previous};
    if (pair == 2) {
      before_last = slot_of[0];
      previous = slot_of[1];
      spare[0] = freed[0];
      spare[1] = freed[1];
    } else {
      before_last = previous;
      previous = slot_of[0];
      spare[0] = freed[0];
    }
    for (int k = 0; k < pair; ++k) line_done(u0 + k * ud, k);
    u0 += pair * ud;
  }
}

// Winner-take-all of one row of totals over the pixels' ranges: as the full-volume matcher's
// (full_volume_matcher.cc), with each pixel's own first disparity.
void DecideRow(RangeBuffers& buffers, const std::uint16_t* total, int y, const DisparitySearchRanges& ranges,
               const SgmOptions& o, const rk::RangeKernelSet& kernels, const MatchInputs& in,
               const std::uint32_t* row_offset, DisparityMaps* maps, StripResult* result) {
  const int width = ranges.width;
  const int dmin = ranges.min_disparity;
  const std::size_t right_size = static_cast<std::size_t>(width) + (ranges.max_disparity - dmin + 1) + kRangeUnit;
  buffers.right_cost.assign(right_size, 0xFFFF);
  buffers.right_lane.assign(right_size, 0xFFFF);
  buffers.winners.resize(width);
  const std::int32_t* lo = ranges.lo.data() + ranges.index(0, y);
  const std::uint16_t* count = ranges.count.data() + ranges.index(0, y);
  kernels.winners_row(total, width, lo, count, row_offset, dmin, buffers.winners.data(), buffers.right_cost.data(),
                      buffers.right_lane.data());
  float* out_left = maps->left.view().row(y);
  float* out_right = maps->right.view().row(y);
  float* out_confidence = maps->confidence.view().row(y);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const ImageView<const std::uint8_t> left_valid = in.left_valid, right_valid = in.right_valid;
  for (int xr = 0; xr < width; ++xr) {
    const std::int64_t kk = static_cast<std::int64_t>(width) - 1 - dmin - xr;
    const bool has = kk >= 0 && kk < static_cast<std::int64_t>(right_size) && buffers.right_lane[kk] != 0xFFFF &&
                     (right_valid.empty() || right_valid(xr, y) != 0);
    out_right[xr] = has ? static_cast<float>(dmin + buffers.right_lane[kk]) : nan;
  }
  std::uint8_t* out_fate = maps->fate.empty() ? nullptr : maps->fate.view().row(y);
  for (int x = 0; x < width; ++x) {
    out_left[x] = nan;
    out_confidence[x] = 0.0f;
    const bool masked = !left_valid.empty() && left_valid(x, y) == 0;
    if (out_fate != nullptr) {
      out_fate[x] = static_cast<std::uint8_t>(masked || count[x] != 0 ? PixelFate::kNotMatched : PixelFate::kNoRange);
    }
    if (count[x] == 0 || masked) continue;
    const k::WinnerResult& w = buffers.winners[x];
    const int xr = x - (lo[x] + w.best);
    const bool right_pixel = xr >= 0 && xr < width && (right_valid.empty() || right_valid(xr, y) != 0);
    const WinnerCheck check = CheckLeftWinner(o, w, lo[x], count[x], total + row_offset[x], right_pixel,
                                              right_pixel ? out_right[xr] : nan, &out_left[x], &out_confidence[x]);
    if (out_fate != nullptr) out_fate[x] = FateOf(check);
    result->lr_rejected += check == WinnerCheck::kNoRightPixel || check == WinnerCheck::kLeftRight;
    result->range_end_rejected += check == WinnerCheck::kRangeEnd;
    result->uniqueness_rejected += check == WinnerCheck::kNotUnique;
  }
}

// Census, costs, the sweeps and winner-take-all for output rows [y0, y1), computed on rows [a, b).
StripResult MatchRangeStrip(RangeBuffers& buffers, const MatchInputs& in, const DisparitySearchRanges& ranges,
                            const PathPenalties& penalties, const rk::RangeKernelSet& kernels, int a, int b, int y0,
                            int y1, const SgmOptions& o, DisparityMaps* maps) {
  const int width = ranges.width;
  const int rows = b - a;
  const auto start = std::chrono::steady_clock::now();
  // Where each pixel's lanes are: rows one after the other, each pixel's span after the one before.
  buffers.row_start.resize(rows + 1);
  buffers.offset.resize(static_cast<std::size_t>(rows) * width);
  std::size_t lanes = 0;
  std::size_t widest_row = 0;
  for (int y = a; y < b; ++y) {
    buffers.row_start[y - a] = static_cast<std::uint32_t>(lanes);
    std::uint32_t in_row = 0;
    const std::uint16_t* count = ranges.count.data() + ranges.index(0, y);
    std::uint32_t* offset = buffers.offset.data() + static_cast<std::size_t>(y - a) * width;
    for (int x = 0; x < width; ++x) {
      offset[x] = in_row;
      in_row += static_cast<std::uint32_t>(Span(count[x]));
    }
    lanes += in_row;
    widest_row = std::max<std::size_t>(widest_row, in_row);
  }
  buffers.row_start[rows] = static_cast<std::uint32_t>(lanes);

  buffers.costs.Prepare(*in.left_padded, *in.right_padded, in.prior, width, a, b, o.cost, in.bit_depth, *in.kernels);
  buffers.cost.Reset(std::max<std::size_t>(lanes, 1));
  for (int y = a; y < b; ++y) {
    const k::CostRowArgs args = buffers.costs.RowArgs(y, *in.left_padded, *in.right_padded, in.right_valid);
    kernels.cost_row(args, ranges.lo.data() + ranges.index(0, y), ranges.count.data() + ranges.index(0, y),
                     buffers.offset.data() + static_cast<std::size_t>(y - a) * width,
                     buffers.cost.get() + buffers.row_start[y - a]);
  }

  RangeSweepContext sweep;
  sweep.width = width;
  sweep.a = a;
  sweep.b = b;
  sweep.ranges = &ranges;
  sweep.penalties = &penalties;
  sweep.cost = buffers.cost.get();
  sweep.row_start = buffers.row_start.data();
  sweep.offset = buffers.offset.data();
  sweep.kernels = &kernels;

  StripResult result;
  result.seconds_costs = SecondsSince(start);
  const auto forward_start = std::chrono::steady_clock::now();
  const std::vector<SweepPlan> plans = PlanSweeps(o);
  buffers.sum.Reset(std::max<std::size_t>(lanes, 1));
  std::uint16_t* sum = buffers.sum.get();
  for (std::size_t i = 0; i + 1 < plans.size(); ++i) {
    SweepRanges(
        sweep, buffers, plans[i], i == 0 ? nullptr : sum, sum, [](int, std::size_t cell, int) { return cell; },
        [](int, int) {});
  }
  result.seconds_forward = SecondsSince(forward_start);
  const auto backward_start = std::chrono::steady_clock::now();
  // Two rows of totals, one for each line of a pair.
  const std::size_t total_row = std::max<std::size_t>(widest_row, 1);
  buffers.total.resize(2 * total_row);
  std::uint16_t* total = buffers.total.data();
  SweepRanges(
      sweep, buffers, plans.back(), sum, total,
      [&](int y, std::size_t cell, int k) { return cell - buffers.row_start[y - a] + k * total_row; },
      [&](int y, int k) {
        if (y >= y0 && y < y1) {
          DecideRow(buffers, total + k * total_row, y, ranges, o, kernels, in,
                    buffers.offset.data() + static_cast<std::size_t>(y - a) * width, maps, &result);
        }
      });
  result.seconds_backward = SecondsSince(backward_start);
  return result;
}

}  // namespace

void MatchOverRanges(const MatchInputs& in, const DisparitySearchRanges& ranges, const SgmOptions& options,
                     const Progress& progress, WorkspaceThreads& threads, DisparityMaps* maps) {
  const int width = in.left.width, height = in.left.height;
  assert(ranges.width == width && ranges.height == height);
  const PathPenalties penalties(options, in.left_padded, in.prior);
  const rk::RangeKernelSet kernels =
      options.use_reference_kernels ? rk::ReferenceRangeKernels() : rk::SimdRangeKernels();
  // Bytes of each row: 3 per lane (costs and sums), 28 per pixel (census, masks, offsets).
  std::vector<std::int64_t> row_bytes(height + 1, 0);  // prefix sums
  for (int y = 0; y < height; ++y) {
    std::int64_t lanes = 0;
    for (int x = 0; x < width; ++x) lanes += Span(ranges.count[ranges.index(x, y)]);
    row_bytes[y + 1] = row_bytes[y] + 3 * lanes + 28 * static_cast<std::int64_t>(width);
  }
  const auto largest_strip = [&](int tile_rows) {
    std::int64_t largest = 0;
    for (int y0 = 0; y0 < height; y0 += tile_rows) {
      const int a = std::max(0, y0 - options.tile_overlap_rows);
      const int b = std::min(height, y0 + tile_rows + options.tile_overlap_rows);
      largest = std::max(largest, row_bytes[b] - row_bytes[a]);
    }
    return largest;
  };
  // The memory limits shorten the strips (which changes the result, as any tiling does), then the
  // budget limits how many run at once (which does not): results never depend on the thread count.
  int tile_rows = options.tile_rows;
  std::int64_t limit = std::numeric_limits<std::int64_t>::max();
  if (options.strip_memory_mb > 0) limit = static_cast<std::int64_t>(options.strip_memory_mb) << 20;
  if (options.memory_budget_mb > 0) limit = std::min(limit, static_cast<std::int64_t>(options.memory_budget_mb) << 20);
  while (tile_rows > 8 && largest_strip(tile_rows) > limit) tile_rows = std::max(8, tile_rows * 3 / 4);
  int concurrent = omp_get_max_threads();
  if (options.memory_budget_mb > 0) {
    const std::int64_t budget = static_cast<std::int64_t>(options.memory_budget_mb) << 20;
    const std::int64_t strip = largest_strip(tile_rows);
    if (strip > budget) {
      throw Error(ErrorCategory::kOutOfMemoryBudget,
                  "stereo matching: " + std::to_string(options.memory_budget_mb) + " MiB cannot hold one strip of " +
                      std::to_string(width) + " x " + std::to_string(8 + 2 * options.tile_overlap_rows) +
                      " pixels over their ranges (" + ByteCount(static_cast<std::uint64_t>(strip)) +
                      "); tile the image or raise the budget");
    }
    concurrent = static_cast<int>(std::clamp<std::int64_t>(budget / std::max<std::int64_t>(strip, 1), 1, concurrent));
  }
  MatchStrips(
      height, tile_rows, options.tile_overlap_rows, concurrent, progress,
      [&](int a, int b, int y0, int y1) {
        ThreadBuffers& buffers = *threads[omp_get_thread_num()];
        if (!buffers.ranges) buffers.ranges.reset(new RangeBuffers);
        return MatchRangeStrip(*buffers.ranges, in, ranges, penalties, kernels, a, b, y0, y1, options, maps);
      },
      &maps->summary);
  maps->summary.searched_cells += ranges.Cells();
}

}  // namespace satstereo::internal
