// MatchStereo on constructed scenes with exact disparities, and its invariants: SIMD equals the
// reference kernels, any thread count gives the same bits, options are checked.

#include "satstereo/sgm/sgm.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <random>

#include "satstereo/core/error.h"
#include "satstereo/core/pixel_fate.h"
#include "stereo_scene.h"
#include "test_support.h"

namespace satstereo {
namespace {

using test::ExpectReferenceBitsOnAnyThreads;
using test::FractionCorrect;
using test::MakeScene;
using test::Scene;

// Integer-disparity scenes sampled without interpolation: the integer winner must be exact; the
// subpixel refinement of such costs moves it by less than half a pixel (the neighbouring census costs
// are not symmetric when the scene has no subpixel structure).
void ExpectPlaneRecovered(const Scene& s, SgmOptions o) {
  const DisparityMaps m = MatchStereo(s.left.view(), s.right.view(), o);
  std::printf("[ figures  ] %s\n", m.summary.BriefReport().c_str());
  EXPECT_GT(FractionCorrect(m.left, s.truth, 0.5, 10), 0.99);
  o.subpixel = SubpixelMethod::kNone;
  const DisparityMaps integer = MatchStereo(s.left.view(), s.right.view(), o);
  EXPECT_GT(FractionCorrect(integer.left, s.truth, 0.0, 10), 0.99);
}

TEST(Sgm, ConstantDisparityPlane) {
  SgmOptions o;
  o.min_disparity = 0;
  o.max_disparity = 20;
  ExpectPlaneRecovered(MakeScene(
                           97, 61, [](int, int) { return 7; }, 1),
                       o);
}

TEST(Sgm, NegativeDisparities) {
  const Scene s = MakeScene(
      120, 50, [](int, int) { return -23; }, 2);
  SgmOptions o;
  o.min_disparity = -40;
  o.max_disparity = -5;
  ExpectPlaneRecovered(s, o);
  // The right disparity agrees where the right pixel is seen.
  const DisparityMaps m = MatchStereo(s.left.view(), s.right.view(), o);
  EXPECT_EQ(m.right.view()(60, 25), -23.0f);
}

TEST(Sgm, MgmRecoversPlanesAndSteps) {
  SgmOptions o;
  o.aggregation = Aggregation::kMgm;
  o.paths = 4;
  o.min_disparity = -40;
  o.max_disparity = -5;
  ExpectPlaneRecovered(MakeScene(
                           120, 50, [](int, int) { return -23; }, 12),
                       o);
  const Scene s = MakeScene(
      160, 90, [](int x, int y) { return (x > 60 && x < 120 && y > 20 && y < 70) ? 12 : 4; }, 3);
  o.min_disparity = -8;
  o.max_disparity = 24;
  EXPECT_GT(FractionCorrect(MatchStereo(s.left.view(), s.right.view(), o).left, s.truth, 0.5, 10), 0.93);
  o.paths = 8;  // adds the diagonals, two of them in column sweeps
  EXPECT_GT(FractionCorrect(MatchStereo(s.left.view(), s.right.view(), o).left, s.truth, 0.5, 10), 0.93);
  o.paths = 16;
  EXPECT_THROW(MatchStereo(s.left.view(), s.right.view(), o), Error);  // MGM has 4 or 8 directions
}

TEST(Sgm, StepBetweenTwoPlanes) {
  // A raised block (disparity 12) on a ground plane (disparity 4), range across zero.
  const Scene s = MakeScene(
      160, 90, [](int x, int y) { return (x > 60 && x < 120 && y > 20 && y < 70) ? 12 : 4; }, 3);
  SgmOptions o;
  o.min_disparity = -8;
  o.max_disparity = 24;
  const DisparityMaps m = MatchStereo(s.left.view(), s.right.view(), o);
  std::printf("[ figures  ] step: %s\n", m.summary.BriefReport().c_str());
  EXPECT_GT(FractionCorrect(m.left, s.truth, 0.5, 10), 0.93);
}

TEST(Sgm, AdAndCensusPlusAdCosts) {
  // 11-bit pixels (bit depth found from the data): both costs recover a step scene.
  const Scene s = MakeScene(
      160, 90, [](int x, int y) { return (x > 60 && x < 120 && y > 20 && y < 70) ? 12 : 4; }, 31);
  for (MatchingCost cost : {MatchingCost::kAbsoluteDifference, MatchingCost::kCensus9x7PlusAd}) {
    SgmOptions o;
    o.min_disparity = -8;
    o.max_disparity = 24;
    o.cost = cost;
    o.p1 = 10;
    o.p2 = 60;
    const DisparityMaps m = MatchStereo(s.left.view(), s.right.view(), o);
    EXPECT_GT(FractionCorrect(m.left, s.truth, 0.5, 10), 0.93) << MaxMatchingCost(cost);
  }
  SgmOptions o;
  o.cost = MatchingCost::kCensus9x7PlusAd;
  o.p2 = 200;  // 93 + 200 > 255
  std::string why;
  EXPECT_FALSE(o.Check(&why));
}

TEST(Sgm, SlantedPlaneSubpixel) {
  // d = 3 + x / 16 rounded: integer steps every 16 pixels; the aggregate recovers the slope.
  const Scene s = MakeScene(
      200, 40, [](int x, int) { return 3 + x / 16; }, 4);
  SgmOptions o;
  o.max_disparity = 31;
  const DisparityMaps m = MatchStereo(s.left.view(), s.right.view(), o);
  EXPECT_GT(FractionCorrect(m.left, s.truth, 1.0, 10), 0.95);
}

TEST(Sgm, SimdEqualsReferenceAndThreadsDoNotChangeBits) {
  const Scene s = MakeScene(
      131, 83, [](int x, int y) { return (x + y) % 50 < 25 ? 5 : 9; }, 5);
  for (int paths : {4, 8, 16, -4, -8}) {  // negative: MGM with that many directions
    for (MatchingCost cost : {MatchingCost::kCensus5x5, MatchingCost::kCensus9x7, MatchingCost::kAbsoluteDifference,
                              MatchingCost::kCensus9x7PlusAd}) {
      SgmOptions o;
      o.aggregation = paths < 0 ? Aggregation::kMgm : Aggregation::kSgm;
      o.p2_gamma = cost == MatchingCost::kCensus5x5 ? 10.0 : 0.0;
      o.min_disparity = -3;
      o.max_disparity = 66;  // 70 disparities: padded to 128 lanes
      o.paths = std::abs(paths);
      o.cost = cost;
      o.p2 = cost == MatchingCost::kCensus5x5 ? 60 : 120;
      o.p2 = std::min(o.p2, 255 - MaxMatchingCost(cost));
      o.tile_rows = 32;  // several strips
      o.tile_overlap_rows = 8;
      ExpectReferenceBitsOnAnyThreads(s, o, "paths " + std::to_string(paths));
    }
  }
}

// Edge fattening: near a depth edge the census window straddles both surfaces and SGM's P2 resists
// the jump, so the foreground disparity spreads onto the background. Labels that follow the edge
// (building vs ground) let the jump happen there.
TEST(Sgm, SemanticPriorReducesEdgeFattening) {
  auto building = [](int x, int y) { return x >= 70 && x < 150 && y >= 30 && y < 110; };
  // A contrasted roof on weakly textured ground: the roof dominates the census windows at the edge.
  const Scene s = MakeScene(
      220, 140, [&](int x, int y) { return building(x, y) ? 16 : 4; }, 21, 2047,
      [&](int x, int y, int v) { return building(x, y) ? v : 1000 + v / 128; });
  Image<std::uint8_t> labels(220, 140);
  for (int y = 0; y < 140; ++y) {
    for (int x = 0; x < 220; ++x) labels.view()(x, y) = building(x, y) ? 6 : 2;
  }
  // Ground pixels within 8 px outside the building that took the building's disparity.
  auto fattened = [&](const Image<float>& d) {
    int count = 0;
    for (int y = 22; y < 118; ++y) {
      for (int x = 62; x < 158; ++x) {
        if (building(x, y)) continue;
        count += std::abs(d.view()(x, y) - 16.0f) <= 2.0f;
      }
    }
    return count;
  };
  SgmOptions o;
  o.max_disparity = 31;
  o.speckle_max_size = 0;
  const int without = fattened(MatchStereo(s.left.view(), s.right.view(), o).left);
  SemanticPrior prior;
  prior.labels = labels.view();
  const DisparityMaps with_prior = MatchStereo(s.left.view(), s.right.view(), o, {}, {}, {}, nullptr, &prior);
  const int with = fattened(with_prior.left);
  SemanticPrior relax_only = prior;
  relax_only.mask_census = false;
  const int relaxed = fattened(MatchStereo(s.left.view(), s.right.view(), o, {}, {}, {}, nullptr, &relax_only).left);
  std::printf(
      "[ figures  ] fattened ground pixels next to the building: %d without labels, %d with the prior "
      "(%d with the boundary P2 alone)\n",
      without, with, relaxed);
  EXPECT_GT(without, 50);  // the effect is there to remove
  EXPECT_LT(with, without / 2);
  EXPECT_EQ(with_prior.summary.water_pixels, 0);
}

TEST(Sgm, SemanticPriorMakesWaterInvalid) {
  const Scene s = MakeScene(
      100, 60, [](int, int) { return 5; }, 22);
  Image<std::uint8_t> labels(100, 60, 2);
  for (int y = 10; y < 30; ++y) {
    for (int x = 20; x < 50; ++x) labels.view()(x, y) = 9;  // water
  }
  SgmOptions o;
  o.max_disparity = 15;
  o.fill = true;
  SemanticPrior prior;
  prior.labels = labels.view();
  const DisparityMaps m = MatchStereo(s.left.view(), s.right.view(), o, {}, {}, {}, nullptr, &prior);
  EXPECT_EQ(m.summary.water_pixels, 30 * 20);
  for (int y = 10; y < 30; ++y) {
    for (int x = 20; x < 50; ++x) ASSERT_TRUE(std::isnan(m.left.view()(x, y))) << "water filled at " << x << "," << y;
  }
  EXPECT_TRUE(std::isfinite(m.left.view()(70, 45)));
  prior.water_invalid = false;
  const DisparityMaps measured = MatchStereo(s.left.view(), s.right.view(), o, {}, {}, {}, nullptr, &prior);
  EXPECT_TRUE(std::isfinite(measured.left.view()(30, 20)));  // switched off: matched like the rest
  Image<std::uint8_t> small(10, 10, 2);
  prior.labels = small.view();
  EXPECT_THROW(MatchStereo(s.left.view(), s.right.view(), o, {}, {}, {}, nullptr, &prior), Error);
}

TEST(Sgm, MemoryBudgetShortensStripsAndNeverDependsOnThreads) {
  const Scene s = MakeScene(
      150, 120, [](int x, int) { return 3 + x / 40; }, 23);
  SgmOptions o;
  o.max_disparity = 63;  // 64 lanes: about 3 * 64 + 24 + 16 = 232 bytes per pixel of a strip
  o.tile_overlap_rows = 8;
  // 1 MiB holds 1048576 / (150 * 232) = 30 rows, minus the overlaps: strips of 14 rows.
  o.memory_budget_mb = 1;
  omp_set_num_threads(1);
  const DisparityMaps one = MatchStereo(s.left.view(), s.right.view(), o);
  omp_set_num_threads(2);
  const DisparityMaps two = MatchStereo(s.left.view(), s.right.view(), o);
  SgmOptions explicit_rows = o;
  explicit_rows.memory_budget_mb = 0;
  explicit_rows.tile_rows = 14;
  const DisparityMaps reference = MatchStereo(s.left.view(), s.right.view(), explicit_rows);
  omp_set_num_threads(omp_get_num_procs());
  for (int y = 0; y < 120; ++y) {
    ASSERT_EQ(std::memcmp(one.left.view().row(y), two.left.view().row(y), 4 * 150), 0) << y;
    ASSERT_EQ(std::memcmp(one.left.view().row(y), reference.left.view().row(y), 4 * 150), 0) << y;
  }
  SgmOptions tiny = o;
  tiny.max_disparity = 1023;
  EXPECT_TRUE(
      test::ThrowsError([&] { MatchStereo(s.left.view(), s.right.view(), tiny); }, ErrorCategory::kOutOfMemoryBudget));
}

// strip_memory_mb shortens the strips as memory_budget_mb does, whatever the budget and the thread
// count, and never fails: a strip of 8 rows is the least.
TEST(Sgm, StripMemoryShortensStripsOnAnyThreadCount) {
  const Scene s = MakeScene(
      150, 120, [](int x, int) { return 3 + x / 40; }, 24);
  SgmOptions o;
  o.max_disparity = 63;
  o.tile_overlap_rows = 8;
  o.strip_memory_mb = 1;  // 30 rows of 150 px at 64 lanes, minus the overlaps: 14
  omp_set_num_threads(1);
  const DisparityMaps one = MatchStereo(s.left.view(), s.right.view(), o);
  omp_set_num_threads(2);
  o.memory_budget_mb = 4;  // room for both threads' strips
  const DisparityMaps two = MatchStereo(s.left.view(), s.right.view(), o);
  omp_set_num_threads(omp_get_num_procs());
  SgmOptions explicit_rows;
  explicit_rows.max_disparity = 63;
  explicit_rows.tile_overlap_rows = 8;
  explicit_rows.tile_rows = 14;
  const DisparityMaps reference = MatchStereo(s.left.view(), s.right.view(), explicit_rows);
  SgmOptions whole = explicit_rows;
  whole.tile_rows = 256;
  const DisparityMaps uncut = MatchStereo(s.left.view(), s.right.view(), whole);
  bool differs_from_uncut = false;
  for (int y = 0; y < 120; ++y) {
    ASSERT_EQ(std::memcmp(one.left.view().row(y), two.left.view().row(y), 4 * 150), 0) << y;
    ASSERT_EQ(std::memcmp(one.left.view().row(y), reference.left.view().row(y), 4 * 150), 0) << y;
    differs_from_uncut |= std::memcmp(one.left.view().row(y), uncut.left.view().row(y), 4 * 150) != 0;
  }
  EXPECT_TRUE(differs_from_uncut) << "the strips were not shortened";
  SgmOptions wide = o;
  wide.memory_budget_mb = 0;
  wide.max_disparity = 1023;  // one row alone is past 1 MiB: strips of 8 rows, no error
  EXPECT_NO_THROW(MatchStereo(s.left.view(), s.right.view(), wide));
}

// A left pixel whose whole range lands on masked right pixels has no match, though the paths carry a
// winner in from its neighbours; nor has a right pixel that is masked.
TEST(Sgm, NoMatchWhereTheRightCandidatesAreMasked) {
  const Scene s = MakeScene(
      90, 40, [](int, int) { return -8; }, 9);
  Image<std::uint8_t> right_valid(90, 40, 1);
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 30; ++x) right_valid.view()(x, y) = 0;
  }
  SgmOptions o;
  o.min_disparity = -12;
  o.max_disparity = -4;
  const DisparityMaps m = MatchStereo(s.left.view(), s.right.view(), o, {}, right_valid.view());
  std::int64_t matched_on_masked = 0, right_on_masked = 0, correct = 0;
  for (int y = 10; y < 30; ++y) {
    for (int x = 0; x < 90; ++x) {
      const float d = m.left.view()(x, y);
      if (std::isfinite(d) && x - std::lround(d) < 30) ++matched_on_masked;
      if (x < 30 && std::isfinite(m.right.view()(x, y))) ++right_on_masked;
      if (x >= 30 && x < 70 && std::abs(d + 8.0f) <= 0.5f) ++correct;
    }
  }
  EXPECT_EQ(matched_on_masked, 0);
  EXPECT_EQ(right_on_masked, 0);
  EXPECT_GT(correct, 20 * 40 * 95 / 100);
}

// A scene beyond the range: the winners pile up at its end and are invalid, unless asked for.
// Each pixel's fate says what the summary counts: as many left-right, uniqueness and range-end
// rejections, speckles and matches, a match exactly where a disparity is, nothing matched under the
// mask; full volume and coarse to fine alike.
TEST(Sgm, EveryPixelsFateIsWhatTheSummaryCounts) {
  const Scene s = MakeScene(
      200, 120, [](int x, int y) { return (x > 60 && x < 130 && y > 20 && y < 90) ? 22 : 4; }, 7);
  Image<std::uint8_t> mask(200, 120, 1);
  for (int y = 100; y < 120; ++y)
    for (int x = 0; x < 50; ++x) mask(x, y) = 0;
  for (const SearchMode mode : {SearchMode::kFull, SearchMode::kCoarseToFine}) {
    SgmOptions o;
    o.min_disparity = -96;  // wide enough for coarser levels
    o.max_disparity = 15;   // the block (22) is past the end: range ends and left-right failures
    o.search = mode;
    o.speckle_max_size = 40;
    o.median_radius = 1;
    o.uniqueness_percent = 10;
    const DisparityMaps m = MatchStereo(s.left.view(), s.right.view(), o, mask.view());
    ASSERT_EQ(m.fate.width(), 200);
    std::int64_t count[kPixelFates] = {};
    for (int y = 0; y < 120; ++y) {
      for (int x = 0; x < 200; ++x) {
        const int f = m.fate(x, y);
        ASSERT_LT(f, static_cast<int>(PixelFate::kTriangulation));
        ++count[f];
        ASSERT_EQ(f == static_cast<int>(PixelFate::kMatched), std::isfinite(m.left(x, y))) << x << " " << y;
        if (mask(x, y) == 0) {
          ASSERT_EQ(f, static_cast<int>(PixelFate::kNotMatched));
        }
      }
    }
    const MatchSummary& r = m.summary;
    std::printf("[ figures  ] %s\n", r.BriefReport().c_str());
    EXPECT_EQ(count[static_cast<int>(PixelFate::kMatched)], r.valid_pixels);
    EXPECT_EQ(count[static_cast<int>(PixelFate::kLeftRight)], r.lr_rejected);
    EXPECT_EQ(count[static_cast<int>(PixelFate::kNotUnique)], r.uniqueness_rejected);
    EXPECT_EQ(count[static_cast<int>(PixelFate::kRangeEnd)], r.range_end_rejected);
    EXPECT_EQ(count[static_cast<int>(PixelFate::kSpeckle)], r.speckle_rejected);
    EXPECT_GE(count[static_cast<int>(PixelFate::kNotMatched)], r.masked_pixels);
    EXPECT_GT(r.range_end_rejected + r.lr_rejected, 0);
    EXPECT_GT(r.speckle_rejected, 0);
    if (mode == SearchMode::kCoarseToFine) {
      EXPECT_GT(r.pyramid_levels, 0);
    }
  }
}

TEST(Sgm, WinnersAtTheEndsOfTheRangeAreInvalid) {
  const Scene s = MakeScene(
      90, 40, [](int x, int) { return x < 45 ? 6 : 14; }, 10);
  SgmOptions o;
  o.min_disparity = 0;
  o.max_disparity = 10;  // the right half (14) is past the end
  o.speckle_max_size = 0;
  const DisparityMaps m = MatchStereo(s.left.view(), s.right.view(), o);
  std::int64_t at_end = 0, good = 0;
  for (int y = 5; y < 35; ++y) {
    for (int x = 15; x < 85; ++x) {
      const float d = m.left.view()(x, y);
      at_end += d == 0.0f || d == 10.0f;
      good += x < 40 && std::abs(d - 6.0f) <= 0.5f;
    }
  }
  EXPECT_EQ(at_end, 0);
  EXPECT_GT(good, 25 * 30 * 9 / 10);
  EXPECT_GT(m.summary.range_end_rejected, 0);
  o.reject_range_ends = false;
  const DisparityMaps kept = MatchStereo(s.left.view(), s.right.view(), o);
  EXPECT_EQ(kept.summary.range_end_rejected, 0);
  std::int64_t kept_at_end = 0;
  for (int y = 5; y < 35; ++y) {
    for (int x = 50; x < 85; ++x)
      kept_at_end += std::isfinite(kept.left.view()(x, y)) && kept.left.view()(x, y) >= 9.5f;
  }
  EXPECT_GT(kept_at_end, 0);
}

TEST(Sgm, MasksAndBadOptions) {
  const Scene s = MakeScene(
      64, 40, [](int, int) { return 6; }, 6);
  Image<std::uint8_t> mask(64, 40, 1);
  for (int y = 0; y < 40; ++y) mask.view()(30, y) = 0;
  SgmOptions o;
  o.max_disparity = 15;
  const DisparityMaps m = MatchStereo(s.left.view(), s.right.view(), o, mask.view());
  EXPECT_TRUE(std::isnan(m.left.view()(30, 20)));
  EXPECT_EQ(m.summary.masked_pixels, 40);

  SgmOptions bad = o;
  bad.max_disparity = -1;
  EXPECT_TRUE(test::ThrowsError([&] { MatchStereo(s.left.view(), s.right.view(), bad); }, ErrorCategory::kInvalidInput,
                                {"empty disparity range"}));
  bad = o;
  bad.p2 = 250;
  EXPECT_THROW(MatchStereo(s.left.view(), s.right.view(), bad), Error);
  Image<std::uint16_t> other(63, 40, 0);
  EXPECT_THROW(MatchStereo(s.left.view(), other.view(), o), Error);
}

}  // namespace
}  // namespace satstereo

namespace satstereo {
namespace {

TEST(MatchingCostNames, EveryNameAndNothingElse) {
  MatchingCost c = MatchingCost::kAbsoluteDifference;
  ASSERT_TRUE(EnumFromName("census5x5", &c));
  EXPECT_EQ(c, MatchingCost::kCensus5x5);
  ASSERT_TRUE(EnumFromName("census9x7", &c));
  EXPECT_EQ(c, MatchingCost::kCensus9x7);
  ASSERT_TRUE(EnumFromName("ad", &c));
  EXPECT_EQ(c, MatchingCost::kAbsoluteDifference);
  ASSERT_TRUE(EnumFromName("census9x7+ad", &c));
  EXPECT_EQ(c, MatchingCost::kCensus9x7PlusAd);
  EXPECT_FALSE(EnumFromName("census7x7", &c));
  EXPECT_FALSE(EnumFromName("", &c));
  EXPECT_EQ(c, MatchingCost::kCensus9x7PlusAd);  // untouched on failure
  for (const MatchingCost cost : {MatchingCost::kCensus5x5, MatchingCost::kCensus9x7, MatchingCost::kAbsoluteDifference,
                                  MatchingCost::kCensus9x7PlusAd}) {
    MatchingCost back = MatchingCost::kCensus5x5;
    ASSERT_TRUE(EnumFromName(EnumName(cost), &back)) << EnumName(cost);
    EXPECT_EQ(back, cost);
  }
  EXPECT_EQ(EnumNameList<MatchingCost>(), "census5x5, census9x7, ad or census9x7+ad");
}

}  // namespace
}  // namespace satstereo
