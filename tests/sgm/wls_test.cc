// WLS filtering (OpenCV ximgproc) of our disparities on Middlebury Cones, and on the mirrored pair,
// whose disparities are all negative: same quality both ways; no disparity invented unless asked.

#include "satstereo/sgm/wls_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "satstereo/core/error.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/sgm/sgm.h"
#include "test_support.h"

namespace satstereo {
namespace {

template <typename T>
Image<T> Mirrored(const Image<T>& in) {
  Image<T> out(in.width(), in.height());
  for (int y = 0; y < in.height(); ++y) {
    for (int x = 0; x < in.width(); ++x) out.view()(x, y) = in.view()(in.width() - 1 - x, y);
  }
  return out;
}

struct Pair {
  Image<std::uint16_t> left, right;
  Image<float> truth;
  Image<std::uint8_t> non_occluded;
  int dmin = 0, dmax = 63;
};

Pair Load(const std::string& dir, bool mirror) {
  const Image<std::uint8_t> l8 = RasterDataset(dir + "/Cones_LEFT.tif").Read<std::uint8_t>(1);
  const Image<std::uint8_t> r8 = RasterDataset(dir + "/Cones_RIGHT.tif").Read<std::uint8_t>(1);
  Pair p;
  p.left.Reset(l8.width(), l8.height());
  p.right.Reset(l8.width(), l8.height());
  for (int y = 0; y < l8.height(); ++y) {
    for (int x = 0; x < l8.width(); ++x) {
      p.left.view()(x, y) = l8.view()(x, y);
      p.right.view()(x, y) = r8.view()(x, y);
    }
  }
  p.truth = RasterDataset(dir + "/Cones_LEFT_GT.tif").Read<float>(1);
  p.non_occluded = RasterDataset(dir + "/Occlusion_LEFT.png").Read<std::uint8_t>(1);
  if (mirror) {
    // Mirroring both views keeps left and right and negates every disparity.
    p.left = Mirrored(p.left);
    p.right = Mirrored(p.right);
    p.non_occluded = Mirrored(p.non_occluded);
    p.truth = Mirrored(p.truth);
    for (int y = 0; y < p.truth.height(); ++y) {
      for (int x = 0; x < p.truth.width(); ++x) p.truth.view()(x, y) = -p.truth.view()(x, y);
    }
    p.dmin = -63;
    p.dmax = 0;
  }
  return p;
}

double BadPercent(const Image<float>& d, const Pair& p) {
  std::int64_t n = 0, bad = 0;
  for (int y = 0; y < d.height(); ++y) {
    for (int x = 0; x < d.width(); ++x) {
      if (p.non_occluded.view()(x, y) != 1) continue;
      ++n;
      bad += !(std::abs(d.view()(x, y) - p.truth.view()(x, y)) <= 1.0f);
    }
  }
  return 100.0 * bad / n;
}

DisparityMaps Match(const Pair& p) {
  SgmOptions o;
  o.min_disparity = p.dmin;
  o.max_disparity = p.dmax;
  o.aggregation = Aggregation::kMgm;
  o.paths = 4;
  o.cost = MatchingCost::kCensus5x5;
  o.p2 = 32;
  o.p2_gamma = 16;
  o.speckle_max_size = 50;
  return MatchStereo(p.left.view(), p.right.view(), o);
}

TEST(Wls, SameQualityWithNegativeDisparitiesAndNothingInvented) {
  SATSTEREO_DATA_OR_SKIP(dir, "middlebury_cones_pandora");
  double bad[2][2] = {};
  for (bool mirror : {false, true}) {
    const Pair p = Load(dir, mirror);
    const DisparityMaps matched = Match(p);
    for (bool fill : {false, true}) {
      DisparityMaps m = Match(p);
      WlsOptions w;
      w.fill = fill;
      w.keep_input = fill;  // the measured values, and the filter only in the holes
      const WlsSummary s = ApplyWls(p.left.view(), p.dmin, p.dmax, w, &m);
      bad[mirror][fill] = BadPercent(m.left, p);
      std::printf("[ figures  ] WLS%s%s: bad1 %.2f%% (%lld filtered, %lld filled, %.3f s)\n",
                  fill ? " keep + fill" : "", mirror ? ", mirrored pair (negative disparities)" : "", bad[mirror][fill],
                  static_cast<long long>(s.filtered_pixels), static_cast<long long>(s.filled_pixels), s.seconds);
      std::int64_t invented = 0;
      for (int y = 0; y < m.left.height(); ++y) {
        for (int x = 0; x < m.left.width(); ++x) {
          invented += std::isnan(matched.left.view()(x, y)) && std::isfinite(m.left.view()(x, y));
        }
      }
      if (fill) {
        EXPECT_EQ(invented, s.filled_pixels);
        EXPECT_GT(s.filled_pixels, 5000);
      } else {
        EXPECT_EQ(invented, 0) << "the filter must not invent disparities by default";
      }
    }
  }
  // Measured: 7.30 / 7.33 % filtered, 3.20 / 3.20 % keep + fill.
  for (bool mirror : {false, true}) {
    EXPECT_LT(bad[mirror][0], 8.0);
    EXPECT_LT(bad[mirror][1], 3.4);
  }
  EXPECT_NEAR(bad[0][0], bad[1][0], 0.2);
  EXPECT_NEAR(bad[0][1], bad[1][1], 0.2);
}

TEST(Wls, NoDataStaysEmptyEvenWhenFilling) {
  SATSTEREO_DATA_OR_SKIP(dir, "middlebury_cones_pandora");
  const Pair p = Load(dir, false);
  Image<std::uint8_t> valid(p.left.width(), p.left.height(), 1);
  for (int y = 100; y < 150; ++y) {
    for (int x = 200; x < 260; ++x) valid.view()(x, y) = 0;  // a no-data block ("water")
  }
  SgmOptions o;
  o.max_disparity = 63;
  DisparityMaps m = MatchStereo(p.left.view(), p.right.view(), o, valid.view());
  WlsOptions w;
  w.fill = true;
  ApplyWls(p.left.view(), 0, 63, w, &m, valid.view());
  for (int y = 100; y < 150; ++y) {
    for (int x = 200; x < 260; ++x) ASSERT_TRUE(std::isnan(m.left.view()(x, y))) << x << "," << y;
  }
  WlsOptions bad;
  bad.lambda = -1;
  EXPECT_THROW(ApplyWls(p.left.view(), 0, 63, bad, &m), Error);
}

// Its field list (match's --wls-* flags) holds every member.
TEST(Wls, TheFieldListHoldsEveryMember) { EXPECT_EQ(FieldCount<WlsOptions>(), MemberCount<WlsOptions>()); }

}  // namespace
}  // namespace satstereo
