// The range matcher's Highway kernels against their scalar references, bit for bit, on random inputs
// with odd widths, ranges of every length around the 16-lane unit, and ranges that run off both ends
// of the row, on every SIMD target this CPU runs.

#include "satstereo/sgm/range_kernels.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "simd_targets.h"

namespace satstereo {
namespace {

namespace k = sgm_kernels;
namespace rk = range_kernels;

// Per-pixel ranges of `width` pixels: random first disparities in [dmin, dmin + spread), counts in
// [0, max_count], and the offsets of their spans one after the other.
struct RowRanges {
  std::vector<std::int32_t> lo;
  std::vector<std::uint16_t> count;
  std::vector<std::uint32_t> offset;
  std::uint32_t lanes = 0;
};
RowRanges RandomRanges(std::mt19937& rng, int width, int dmin, int spread, int max_count) {
  RowRanges r;
  for (int x = 0; x < width; ++x) {
    r.lo.push_back(dmin + static_cast<int>(rng() % static_cast<unsigned>(spread)));
    r.count.push_back(static_cast<std::uint16_t>(x % 11 == 3 ? 0 : rng() % (max_count + 1)));
    r.offset.push_back(r.lanes);
    r.lanes += static_cast<std::uint32_t>(rk::Span(r.count.back()));
  }
  return r;
}

TEST(RangeKernels, Spans) {
  EXPECT_EQ(rk::Span(0), 0);
  EXPECT_EQ(rk::Span(1), 16);
  EXPECT_EQ(rk::Span(16), 16);
  EXPECT_EQ(rk::Span(17), 32);
  EXPECT_EQ(rk::Span(1024), 1024);
}

TEST(RangeKernels, CostRangeRowEqualsReference) {
  std::mt19937_64 rng(21);
  std::mt19937 small(22);
  for (int width : {1, 9, 37, 100}) {
    for (auto [dmin, spread, max_count] : {std::tuple{0, 1, 1}, {-5, 9, 13}, {-40, 60, 71}, {-130, 200, 129}}) {
      std::vector<std::uint64_t> left(width), right(width), census_mask(width);
      std::vector<std::uint8_t> valid(width);
      std::vector<std::uint16_t> left_pixels(width), right_pixels(width);
      for (int x = 0; x < width; ++x) {
        left[x] = rng() & 0xFFFFFFull;
        right[x] = rng() & 0xFFFFFFull;
        census_mask[x] = rng();
        valid[x] = (rng() % 7) != 0;
        left_pixels[x] = static_cast<std::uint16_t>(rng() % 2048);
        right_pixels[x] = static_cast<std::uint16_t>(rng() % 2048);
      }
      const RowRanges r = RandomRanges(small, width, dmin, spread, max_count);
      // 0 plain, 1 right validity, 2 plus a census mask, 3 AD only, 4 census + AD.
      for (int variant = 0; variant < 5; ++variant) {
        k::CostRowArgs args;
        args.left = left.data();
        args.right_reversed = right.data();
        args.right_valid_reversed = variant == 1 || variant == 2 ? valid.data() : nullptr;
        args.left_mask = variant == 2 ? census_mask.data() : nullptr;
        args.census = variant != 3;
        if (variant >= 3) {
          args.ad_shift = variant == 3 ? 5 : 6;
          args.ad_cap = variant == 3 ? 63 : 31;
          args.left_pixels = left_pixels.data();
          args.right_pixels_reversed = right_pixels.data();
        }
        args.width = width;
        args.invalid_cost = 24;
        std::vector<std::uint8_t> expected(r.lanes + 1, 7);
        rk::CostRangeRowReference(args, r.lo.data(), r.count.data(), r.offset.data(), expected.data());
        test::ForEachSimdTarget([&](const std::string& target) {
          std::vector<std::uint8_t> got(r.lanes + 1, 7);
          rk::CostRangeRow(args, r.lo.data(), r.count.data(), r.offset.data(), got.data());
          ASSERT_EQ(got, expected) << target << " width " << width << " dmin " << dmin << " variant " << variant;
        });
      }
    }
  }
}

// Random lines of per-pixel ranges: spans of 0 - 6 units (a whole AVX-512 vector and more), first disparities that move
// by up to 40 from pixel to pixel (past the guards, which the kernels then copy), path values in place.
struct TestLine {
  std::vector<std::uint32_t> slot;
  std::vector<std::uint16_t> span;
  std::vector<std::int32_t> lo;
  std::vector<std::vector<std::uint8_t>> bytes;  // per path
  std::vector<std::vector<std::uint8_t>> minimum;
  rk::RangeLineLayout Layout() const { return {slot.data(), span.data(), lo.data()}; }
};
TestLine RandomLine(std::mt19937& rng, int length, int paths) {
  TestLine t;
  std::uint32_t running = rk::kLineGuard;
  int lo = 100;
  for (int i = 0; i < length; ++i) {
    t.slot.push_back(running);
    t.span.push_back(static_cast<std::uint16_t>(rk::kRangeUnit * (i % 13 == 5 ? 0 : 1 + rng() % 6)));
    lo += rng() % 4 == 0 ? static_cast<int>(rng() % 81) - 40 : static_cast<int>(rng() % 5) - 2;
    t.lo.push_back(lo);
    running += t.span.back() + rk::kLineGuard;
  }
  t.bytes.assign(paths, std::vector<std::uint8_t>(running, 255));
  t.minimum.assign(paths, std::vector<std::uint8_t>(length, 0));
  for (int p = 0; p < paths; ++p) {
    for (int i = 0; i < length; ++i) {
      int m = 255;
      for (int j = 0; j < t.span[i]; ++j) {
        const std::uint8_t v = static_cast<std::uint8_t>(j % 7 == 6 ? 255 : rng() % 170);
        t.bytes[p][t.slot[i] + j] = v;
        m = std::min<int>(m, v);
      }
      t.minimum[p][i] = static_cast<std::uint8_t>(m);
    }
  }
  return t;
}

// Two lines of a sweep after an earlier one, each path with a source along its line and one or two in
// the line before (MGM, SGM), interleaved by the SIMD kernel and one after the other by the reference.
TEST(RangeKernels, AggregateRangeLinesEqualsReference) {
  std::mt19937 rng(23);
  for (int length : {1, 3, 17, 64}) {
    for (int paths : {1, 2, 3, 4, 8}) {
      for (bool reverse : {false, true}) {
        const TestLine earlier = RandomLine(rng, length, paths);
        TestLine lines[2] = {RandomLine(rng, length, paths), RandomLine(rng, length, paths)};
        std::vector<std::size_t> cell[2];
        std::size_t cells = 0;
        for (int k = 0; k < 2; ++k) {
          for (int i = 0; i < length; ++i) {
            cell[k].push_back(cells);
            cells += lines[k].span[i];
          }
        }
        std::vector<std::uint8_t> cost(cells + 1);
        for (auto& c : cost) c = static_cast<std::uint8_t>(rng() % 25);
        std::vector<std::uint16_t> sum_in(cells + 1);
        for (auto& s : sum_in) s = static_cast<std::uint16_t>(rng() % 3000);
        std::vector<std::uint8_t> p2(length);
        for (auto& v : p2) v = static_cast<std::uint8_t>(9 + rng() % 60);
        auto run = [&](rk::AggregateRangeLinesFn fn, TestLine out[2], std::vector<std::uint16_t>* sum) {
          out[0] = lines[0];
          out[1] = lines[1];
          sum->assign(cells + 1, 0);
          std::vector<std::uint8_t> scratch[2];
          rk::RangeLineArgs args[2];
          for (int k = 0; k < 2; ++k) {
            scratch[k].assign(16 * (6 * rk::kRangeUnit + 2), 0);
            rk::RangeLineArgs& a = args[k];
            a.length = length;
            a.reverse = reverse;
            a.layout = out[k].Layout();
            a.cost = cost.data();
            a.sum_in = k == 0 ? sum_in.data() : nullptr;
            a.sum_out = sum->data();
            a.cell = cell[k].data();
            a.out_cell = cell[k].data();
            a.p1 = 7;
            a.p2 = 40;
            a.paths = paths;
            a.scratch = scratch[k].data();
            a.scratch_stride = 6 * rk::kRangeUnit + 2;
            const TestLine& before = k == 0 ? earlier : out[0];
            for (int p = 0; p < paths; ++p) {
              rk::RangeLinePath& path = a.path[p];
              path.bytes = out[k].bytes[p].data();
              path.minimum = out[k].minimum[p].data();
              path.p2 = p % 2 == 0 ? p2.data() : nullptr;
              path.source[0] = {true, out[k].Layout(), out[k].bytes[p].data(), out[k].minimum[p].data(),
                                reverse ? 1 : -1};
              path.source[1] = {p % 3 != 2, before.Layout(), before.bytes[p].data(), before.minimum[p].data(),
                                p % 2 == 0 ? 0 : 1};
            }
          }
          fn(args, 2, 2);
        };
        TestLine expected[2], got[2];
        std::vector<std::uint16_t> sum_expected, sum_got;
        run(&rk::AggregateRangeLinesReference, expected, &sum_expected);
        test::ForEachSimdTarget([&](const std::string& target) {
          run(&rk::AggregateRangeLines, got, &sum_got);
          for (int k = 0; k < 2; ++k) {
            ASSERT_EQ(got[k].bytes, expected[k].bytes) << target << " line " << k << " length " << length;
            ASSERT_EQ(got[k].minimum, expected[k].minimum) << target << " line " << k;
          }
          ASSERT_EQ(sum_got, sum_expected) << target << " length " << length << " paths " << paths;
        });
      }
    }
  }
}

TEST(RangeKernels, RangeWinnersRowEqualsReference) {
  std::mt19937 rng(24);
  for (int width : {1, 7, 40, 133}) {
    for (auto [dmin, spread, max_count] : {std::tuple{0, 1, 3}, {-20, 30, 17}, {5, 60, 100}}) {
      for (int trial = 0; trial < 6; ++trial) {
        const RowRanges r = RandomRanges(rng, width, dmin, spread, max_count);
        std::vector<std::uint16_t> total(r.lanes + 1, 0);
        for (auto& t : total) t = static_cast<std::uint16_t>(300 + rng() % (trial % 2 ? 4 : 900));
        const int max_disparity = dmin + spread + max_count;
        const std::size_t right_size = width + (max_disparity - dmin + 1) + rk::kRangeUnit;
        std::vector<k::WinnerResult> expected(width);
        std::vector<std::uint16_t> cost_ref(right_size, 0xFFFF), lane_ref(right_size, 0xFFFF);
        rk::RangeWinnersRowReference(total.data(), width, r.lo.data(), r.count.data(), r.offset.data(), dmin,
                                     expected.data(), cost_ref.data(), lane_ref.data());
        test::ForEachSimdTarget([&](const std::string& target) {
          std::vector<k::WinnerResult> got(width);
          std::vector<std::uint16_t> cost(right_size, 0xFFFF), lane(right_size, 0xFFFF);
          rk::RangeWinnersRow(total.data(), width, r.lo.data(), r.count.data(), r.offset.data(), dmin, got.data(),
                              cost.data(), lane.data());
          for (int x = 0; x < width; ++x) {
            if (r.count[x] == 0) continue;
            ASSERT_EQ(got[x].best, expected[x].best) << target << " x " << x;
            ASSERT_EQ(got[x].best_cost, expected[x].best_cost) << target;
            ASSERT_EQ(got[x].second_cost, expected[x].second_cost) << target;
          }
          ASSERT_EQ(cost, cost_ref) << target;
          ASSERT_EQ(lane, lane_ref) << target;
        });
      }
    }
  }
}

}  // namespace
}  // namespace satstereo
