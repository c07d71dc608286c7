// The matcher's Highway kernels against their scalar references, bit for bit, on random inputs with
// odd sizes and disparity counts that are not multiples of any lane count, on every SIMD target this
// CPU runs.

#include "satstereo/sgm/sgm_kernels.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "simd_targets.h"

namespace satstereo {
namespace {

namespace k = sgm_kernels;

TEST(SgmKernels, CensusRowEqualsReference) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> value(0, 2047);  // 11-bit, as WorldView
  for (const k::CensusShape shape : {k::CensusShape{5, 5}, k::CensusShape{9, 7}}) {
    for (int width : {1, 7, 31, 33, 65, 127, 301}) {
      // shape.height rows with 8 readable pixels before and 72 after the row.
      std::vector<std::vector<std::uint16_t>> rows(shape.height, std::vector<std::uint16_t>(width + 80));
      for (auto& r : rows) {
        for (auto& v : r) v = static_cast<std::uint16_t>(value(rng) / (width % 3 == 0 ? 512 : 1));  // ties too
      }
      std::vector<const std::uint16_t*> pointers;
      for (auto& r : rows) pointers.push_back(r.data() + 8);
      std::vector<std::uint64_t> expected(width);
      k::CensusRowReference(pointers.data(), width, shape, expected.data());
      test::ForEachSimdTarget([&](const std::string& target) {
        std::vector<std::uint64_t> got(width, ~0ull);
        k::CensusRow(pointers.data(), width, shape, got.data());
        ASSERT_EQ(got, expected) << target << " " << shape.width << "x" << shape.height << " width " << width;
      });
    }
  }
}

TEST(SgmKernels, CostRowEqualsReference) {
  std::mt19937_64 rng(2);
  for (int width : {1, 9, 37, 100}) {
    for (auto [dmin, count] : {std::pair{0, 1}, {-5, 13}, {-40, 71}, {3, 64}, {-130, 129}, {20, 7}}) {
      std::vector<std::uint64_t> left(width), right(width);
      std::vector<std::uint8_t> valid(width);
      for (int x = 0; x < width; ++x) {
        left[x] = rng() & 0x3FFFFFFFFFFFFFFFull;
        right[x] = rng() & 0x3FFFFFFFFFFFFFFFull;
        valid[x] = (rng() % 7) != 0;
      }
      std::vector<std::uint64_t> census_mask(width);
      for (auto& m : census_mask) m = rng();
      std::vector<std::uint16_t> left_pixels(width), right_pixels(width);
      for (int x = 0; x < width; ++x) {
        left_pixels[x] = static_cast<std::uint16_t>(rng() % 2048);
        right_pixels[x] = static_cast<std::uint16_t>(rng() % 2048);
      }
      // 0 plain, 1 right validity, 2 plus a census mask, 3 AD only, 4 census + AD.
      for (int masked = 0; masked < 5; ++masked) {
        k::CostRowArgs args;
        args.left_mask = masked == 2 ? census_mask.data() : nullptr;
        args.census = masked != 3;
        if (masked >= 3) {
          args.ad_shift = masked == 3 ? 5 : 6;
          args.ad_cap = masked == 3 ? 63 : 31;
          args.left_pixels = left_pixels.data();
          args.right_pixels_reversed = right_pixels.data();
        }
        args.left = left.data();
        args.right_reversed = right.data();
        args.right_valid_reversed = masked == 1 || masked == 2 ? valid.data() : nullptr;
        args.width = width;
        args.min_disparity = dmin;
        args.disparities = count;
        args.padded_d = k::PaddedDisparities(count);
        args.invalid_cost = 62;
        std::vector<std::uint8_t> expected(static_cast<std::size_t>(width) * args.padded_d);
        k::CostRowReference(args, expected.data());
        test::ForEachSimdTarget([&](const std::string& target) {
          std::vector<std::uint8_t> got(expected.size(), 7);
          k::CostRow(args, got.data());
          ASSERT_EQ(got, expected) << target << " width " << width << " dmin " << dmin << " D " << count;
        });
      }
    }
  }
}

TEST(SgmKernels, AggregatePixelEqualsReference) {
  std::mt19937 rng(3);
  for (int count : {1, 5, 64, 65, 131, 200}) {
    const int padded = k::PaddedDisparities(count);
    const int stride = k::PathStride(padded);
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<std::uint8_t> cost(padded, 255);
      for (int j = 0; j < count; ++j) cost[j] = static_cast<std::uint8_t>(rng() % 63);
      // Four previous path rows with guards, one of them absent (a path start) in some trials.
      std::vector<std::vector<std::uint8_t>> previous(4, std::vector<std::uint8_t>(stride, 255)), second(4);
      k::PixelPaths paths;
      paths.count = 1 + trial % 4;
      for (int r = 0; r < paths.count; ++r) {
        int minimum = 255;
        for (int j = 0; j < count; ++j) {
          previous[r][k::kPathGuard + j] = static_cast<std::uint8_t>(rng() % 180);
          minimum = std::min<int>(minimum, previous[r][k::kPathGuard + j]);
        }
        paths.previous[r] = (trial + r) % 5 == 0 ? nullptr : previous[r].data() + k::kPathGuard;
        paths.previous_min[r] = static_cast<std::uint8_t>(minimum);
        // MGM: a second previous pixel on some paths (the first row, shifted and perturbed).
        if (paths.previous[r] != nullptr && (trial + r) % 3 == 0) {
          second[r] = previous[r];
          int minimum2 = 255;
          for (int j = 0; j < count; ++j) {
            second[r][k::kPathGuard + j] = static_cast<std::uint8_t>((second[r][k::kPathGuard + j] + 37 * j) % 180);
            minimum2 = std::min<int>(minimum2, second[r][k::kPathGuard + j]);
          }
          paths.previous2[r] = second[r].data() + k::kPathGuard;
          paths.previous2_min[r] = static_cast<std::uint8_t>(minimum2);
        }
        paths.p2[r] = static_cast<std::uint8_t>(20 + rng() % 170);
      }
      std::vector<std::uint16_t> sum_in(padded);
      for (auto& v : sum_in) v = static_cast<std::uint16_t>(rng() % 1200);
      for (bool with_sum : {false, true}) {
        auto run = [&](k::AggregatePixelFn fn, std::vector<std::vector<std::uint8_t>>* out,
                       std::vector<std::uint8_t>* mins, std::vector<std::uint16_t>* sum) {
          out->assign(4, std::vector<std::uint8_t>(stride, 255));
          mins->assign(4, 0);
          sum->assign(padded, 0);
          k::PixelPaths p = paths;
          for (int r = 0; r < p.count; ++r) {
            p.out[r] = (*out)[r].data() + k::kPathGuard;
            p.out_min[r] = &(*mins)[r];
          }
          fn(cost.data(), p, 9, padded, with_sum ? sum_in.data() : nullptr, sum->data());
        };
        std::vector<std::vector<std::uint8_t>> out_ref, out_simd;
        std::vector<std::uint8_t> min_ref, min_simd;
        std::vector<std::uint16_t> sum_ref, sum_simd;
        run(&k::AggregatePixelReference, &out_ref, &min_ref, &sum_ref);
        test::ForEachSimdTarget([&](const std::string& target) {
          run(&k::AggregatePixel, &out_simd, &min_simd, &sum_simd);
          ASSERT_EQ(out_simd, out_ref) << target << " D " << count;
          ASSERT_EQ(min_simd, min_ref) << target << " D " << count;
          ASSERT_EQ(sum_simd, sum_ref) << target << " D " << count;
        });
      }
    }
  }
}

TEST(SgmKernels, WinnersRowEqualsReference) {
  std::mt19937 rng(4);
  for (int count : {1, 2, 3, 17, 64, 100, 255}) {
    const int padded = k::PaddedDisparities(count);
    for (int width : {1, 7, 40}) {
      for (int trial = 0; trial < 10; ++trial) {
        std::vector<std::uint16_t> total(static_cast<std::size_t>(width) * padded, 2040);
        for (int x = 0; x < width; ++x) {
          for (int j = 0; j < count; ++j) {
            total[static_cast<std::size_t>(x) * padded + j] =
                static_cast<std::uint16_t>(300 + rng() % (trial % 2 ? 5 : 900));
          }
        }
        std::vector<k::WinnerResult> expected(width);
        std::vector<std::uint16_t> cost_ref(width + padded, 0xFFFF), lane_ref(width + padded, 0xFFFF);
        k::WinnersRowReference(total.data(), width, count, padded, expected.data(), cost_ref.data(), lane_ref.data());
        test::ForEachSimdTarget([&](const std::string& target) {
          std::vector<k::WinnerResult> got(width);
          std::vector<std::uint16_t> cost(width + padded, 0xFFFF), lane(width + padded, 0xFFFF);
          k::WinnersRow(total.data(), width, count, padded, got.data(), cost.data(), lane.data());
          for (int x = 0; x < width; ++x) {
            ASSERT_EQ(got[x].best, expected[x].best) << target << " x " << x << " D " << count;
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
