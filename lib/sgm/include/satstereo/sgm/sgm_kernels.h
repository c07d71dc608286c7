#pragma once

// The SIMD kernels of the matcher (Google Highway, dispatched at run time to the best target of the
// CPU) and their plain scalar references, which give the same bits. Exposed for the tests and the
// benchmarks; applications call MatchStereo (sgm.h).
//
// Conventions shared by all kernels:
// - Disparity lanes: index j = d - min_disparity in [0, D); rows of a cost or path volume hold
//   padded_d = D rounded up to 64 lanes, the padding lanes hold 255 and never win.
// - Path cost rows: `path_stride` = padded_d + 64 bytes per pixel, the padded_d lanes at offset 32;
//   the bytes at offsets 31 and 32 + padded_d are guards equal to 255 (the d - 1 and d + 1
//   neighbours of the first and last lane).

#include <cstddef>
#include <cstdint>

namespace satstereo::sgm_kernels {

inline constexpr int kLaneAlign = 64;
inline constexpr int kPathGuard = 32;
inline constexpr int PaddedDisparities(int count) { return (count + kLaneAlign - 1) / kLaneAlign * kLaneAlign; }
inline constexpr int PathStride(int padded_d) { return padded_d + 2 * kPathGuard; }

// Census of `width` pixels of one row. `rows` points at the window_height rows centred on the output
// row, each with window_width / 2 readable pixels before x = 0 and after x = width - 1 (the caller
// pads the image by replication). Bit k is set when the k-th neighbour (row-major over the window,
// centre skipped) is darker than the centre.
struct CensusShape {
  int width = 9, height = 7;
};
using CensusRowFn = void (*)(const std::uint16_t* const* rows, int width, CensusShape shape, std::uint64_t* out);
void CensusRow(const std::uint16_t* const* rows, int width, CensusShape shape, std::uint64_t* out);
void CensusRowReference(const std::uint16_t* const* rows, int width, CensusShape shape, std::uint64_t* out);

// Matching costs of one row: cost[x * padded_d + j] = popcount(left[x] ^ right[x - d]) (and / or the
// AD term below), d = dmin + j,
// or `invalid_cost` where x - d falls outside [0, width) or the right pixel is masked
// (right_valid[x - d] == 0; right_valid may be null). Padding lanes get 255. `right_reversed` is the
// right census row reversed (right_reversed[k] = right[width - 1 - k]) so that the lanes read memory
// forwards.
struct CostRowArgs {
  const std::uint64_t* left = nullptr;
  const std::uint64_t* right_reversed = nullptr;
  const std::uint8_t* right_valid_reversed = nullptr;  // may be null: every right pixel is valid
  // Per left pixel, the census bits that count (null: all): the semantic prior keeps only the
  // neighbours with the centre's label, cost = popcount((left ^ right) & mask).
  const std::uint64_t* left_mask = nullptr;
  // Which costs: the census Hamming distance, and/or the absolute intensity difference
  // min(ad_cap, |left - right| >> ad_shift) added to it (ad_shift < 0: no AD term).
  bool census = true;
  int ad_shift = -1;
  int ad_cap = 0;
  const std::uint16_t* left_pixels = nullptr;            // the row's intensities (for AD)
  const std::uint16_t* right_pixels_reversed = nullptr;  // reversed like right_reversed
  int width = 0;
  int min_disparity = 0;
  int disparities = 0;
  int padded_d = 0;
  std::uint8_t invalid_cost = 0;
};
using CostRowFn = void (*)(const CostRowArgs& args, std::uint8_t* cost);
// The cost of lane j of pixel x, the definition both CostRow kernels follow (the SIMD one uses it for
// the lanes at the row ends).
std::uint8_t CostOfLane(const CostRowArgs& args, int x, int j);
void CostRow(const CostRowArgs& args, std::uint8_t* cost);
void CostRowReference(const CostRowArgs& args, std::uint8_t* cost);

// One pixel of up to four SGM paths (Hirschmüller 2008, eq. 13), 8-bit exact when
// max cost + p2 <= 255:
//   L(d) = C(d) + min(Lp(d), Lp(d-1) + P1, Lp(d+1) + P1, min Lp + P2) - min Lp
// with Lp the path's previous pixel (a path row with guards, or null at the path's start: L = C).
// Writes each path's row and its minimum, then the 16-bit sum of the paths, plus `sum_in` when given.
// MGM (Facciolo et al. 2015): a path with a second previous pixel takes the rounded-up average of
// the two min(...) - min Lp terms, (t1 + t2 + 1) / 2, which stays <= P2.
struct PixelPaths {
  int count = 0;
  const std::uint8_t* previous[4] = {};  // padded_d lanes of the previous pixel, or null
  std::uint8_t previous_min[4] = {};
  const std::uint8_t* previous2[4] = {};  // MGM's second previous pixel, or null (only with previous)
  std::uint8_t previous2_min[4] = {};
  std::uint8_t p2[4] = {};  // per path (intensity-adaptive P2), >= p1
  std::uint8_t* out[4] = {};
  std::uint8_t* out_min[4] = {};
};
using AggregatePixelFn = void (*)(const std::uint8_t* cost, const PixelPaths& paths, std::uint8_t p1, int padded_d,
                                  const std::uint16_t* sum_in, std::uint16_t* sum_out);
void AggregatePixel(const std::uint8_t* cost, const PixelPaths& paths, std::uint8_t p1, int padded_d,
                    const std::uint16_t* sum_in, std::uint16_t* sum_out);
void AggregatePixelReference(const std::uint8_t* cost, const PixelPaths& paths, std::uint8_t p1, int padded_d,
                             const std::uint16_t* sum_in, std::uint16_t* sum_out);

// Winner-take-all of one pixel over `disparities` lanes of `total`: the first lane of minimal cost,
// its cost, and the smallest cost outside lanes best-1 .. best+1 (0xFFFF when there is none).
struct WinnerResult {
  int best = 0;
  std::uint16_t best_cost = 0;
  std::uint16_t second_cost = 0;
};
WinnerResult WinnerReference(const std::uint16_t* total, int disparities, int padded_d);

// Right-image winner-take-all, fed one left pixel x at a time: lane j (j < disparities) offers right
// pixel xr = x - dmin - j its total; the right pixel keeps the smallest total and its lane (strictly
// smaller replaces, so the first pixel fed wins ties). The right arrays are indexed
// k = width - 1 - dmin - xr, so the lanes of pixel x are contiguous from k0 = width - 1 - x.
void RightWinnerReference(const std::uint16_t* total, int disparities, int padded_d, std::uint16_t* right_cost,
                          std::uint16_t* right_lane);

// Both winners for a row of totals ([x][padded_d]), x = 0 .. width - 1 in that order: winners[x], and
// the right arrays (width + padded_d entries, initialized to 0xFFFF by the caller).
using WinnersRowFn = void (*)(const std::uint16_t* total, int width, int disparities, int padded_d,
                              WinnerResult* winners, std::uint16_t* right_cost, std::uint16_t* right_lane);
void WinnersRow(const std::uint16_t* total, int width, int disparities, int padded_d, WinnerResult* winners,
                std::uint16_t* right_cost, std::uint16_t* right_lane);
void WinnersRowReference(const std::uint16_t* total, int width, int disparities, int padded_d, WinnerResult* winners,
                         std::uint16_t* right_cost, std::uint16_t* right_lane);

// The kernel set MatchStereo uses: the dispatched SIMD kernels, or the scalar references.
struct KernelSet {
  CensusRowFn census_row;
  CostRowFn cost_row;
  AggregatePixelFn aggregate_pixel;
  WinnersRowFn winners_row;
};
KernelSet SimdKernels();
KernelSet ReferenceKernels();

}  // namespace satstereo::sgm_kernels
