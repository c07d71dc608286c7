// Middlebury 2003 Cones (quarter size, from CNES Pandora's data): bad-pixel rates at 1 and 2 px on
// non-occluded pixels, pixels without an estimate counted as errors, for our SGM and for OpenCV's
// StereoSGBM MODE_HH with the best parameters of a grid searched here, in the same test.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "satstereo/io/raster_dataset.h"
#include "satstereo/sgm/opencv_sgbm.h"
#include "satstereo/sgm/sgm.h"
#include "test_support.h"

namespace satstereo {
namespace {

struct Cones {
  Image<std::uint8_t> left, right, non_occluded;
  Image<float> truth;
};

Cones Load(const std::string& dir) {
  Cones c;
  c.left = RasterDataset(dir + "/Cones_LEFT.tif").Read<std::uint8_t>(1);
  c.right = RasterDataset(dir + "/Cones_RIGHT.tif").Read<std::uint8_t>(1);
  c.truth = RasterDataset(dir + "/Cones_LEFT_GT.tif").Read<float>(1);
  c.non_occluded = RasterDataset(dir + "/Occlusion_LEFT.png").Read<std::uint8_t>(1);
  return c;
}

struct BadPixels {
  double bad1 = 0, bad2 = 0, valid = 0;  // percent of non-occluded pixels
};

BadPixels Evaluate(const Image<float>& d, const Cones& c) {
  std::int64_t n = 0, bad1 = 0, bad2 = 0, valid = 0;
  for (int y = 0; y < c.truth.height(); ++y) {
    for (int x = 0; x < c.truth.width(); ++x) {
      if (c.non_occluded.view()(x, y) != 1) continue;
      ++n;
      const float e = std::abs(d.view()(x, y) - c.truth.view()(x, y));  // NaN (no estimate) is an error
      bad1 += !(e <= 1.0f);
      bad2 += !(e <= 2.0f);
      valid += std::isfinite(d.view()(x, y));
    }
  }
  return {100.0 * bad1 / n, 100.0 * bad2 / n, 100.0 * valid / n};
}

// The settings documented in the README for Cones-like close-range images.
SgmOptions OurSgm(bool fill, Aggregation aggregation) {
  SgmOptions o;
  o.aggregation = aggregation;
  o.paths = aggregation == Aggregation::kMgm ? 4 : 8;
  o.min_disparity = 0;
  o.max_disparity = 63;
  o.cost = MatchingCost::kCensus5x5;
  o.p1 = 8;
  o.p2 = 32;
  o.p2_gamma = 16;
  o.speckle_max_size = 50;
  o.fill = fill;
  return o;
}

TEST(Middlebury, ConesSgmBeatsOpenCvSgbmHh) {
  SATSTEREO_DATA_OR_SKIP(dir, "middlebury_cones_pandora");
  const Cones c = Load(dir);

  // OpenCV: the best MODE_HH result of a grid over block size, P1, P2, the left-right check and the
  // pre-filter cap. (A wider search, 2304 settings including speckle filtering and uniqueness, found
  // nothing better than this grid's best, 11.86 % at block 1, P1 8, P2 16, disp12MaxDiff 2, cap 31.)
  BadPixels best_cv{100, 100, 0};
  OpenCvSgbmOptions best_options;
  for (int block : {1, 3, 5}) {
    for (int p1 : {4, 8}) {
      for (int p2 : {16, 32, 64}) {
        for (int lr : {-1, 2}) {
          for (int cap : {31, 63}) {
            OpenCvSgbmOptions o;
            o.max_disparity = 63;
            o.block_size = block;
            o.p1 = p1 * block * block;
            o.p2 = p2 * block * block;
            o.disp12_max_diff = lr;
            o.pre_filter_cap = cap;
            o.uniqueness_ratio = 0;
            o.mode = OpenCvSgbmOptions::Mode::kHh;
            const BadPixels b = Evaluate(MatchOpenCvSgbm(c.left.view(), c.right.view(), o).left, c);
            if (b.bad1 < best_cv.bad1) {
              best_cv = b;
              best_options = o;
            }
          }
        }
      }
    }
  }
  std::printf(
      "[ figures  ] OpenCV SGBM MODE_HH best (block %d, P1 %d, P2 %d, disp12MaxDiff %d, cap %d): bad1 %.2f%% "
      "bad2 %.2f%% (%.1f%% with an estimate)\n",
      best_options.block_size, best_options.p1, best_options.p2, best_options.disp12_max_diff,
      best_options.pre_filter_cap, best_cv.bad1, best_cv.bad2, best_cv.valid);

  for (Aggregation aggregation : {Aggregation::kSgm, Aggregation::kMgm}) {
    const bool mgm = aggregation == Aggregation::kMgm;
    for (bool fill : {false, true}) {
      const DisparityMaps m = MatchStereo(c.left.view(), c.right.view(), OurSgm(fill, aggregation));
      const BadPixels ours = Evaluate(m.left, c);
      std::printf("[ figures  ] satstereo %s%s: bad1 %.2f%% bad2 %.2f%% (%.1f%% with an estimate)\n",
                  mgm ? "MGM 4 directions" : "SGM 8 paths", fill ? " --fill" : "", ours.bad1, ours.bad2, ours.valid);
      EXPECT_LT(ours.bad1, best_cv.bad1);
      EXPECT_LT(ours.bad2, best_cv.bad2);
      if (fill) {
        // Measured 3.36 % (SGM) and 3.06 % (MGM); Middlebury v2 lists dense SGM near 3 % here.
        EXPECT_LT(ours.bad1, mgm ? 3.3 : 3.6);
        EXPECT_GT(ours.valid, 99.9);
      } else {
        EXPECT_LT(ours.bad1, 6.0);  // measured 5.86 / 5.75 %, of which ~4 % are pixels without an estimate
      }
    }
  }
  {
    SgmOptions o = OurSgm(true, Aggregation::kMgm);
    o.paths = 8;
    const BadPixels b = Evaluate(MatchStereo(c.left.view(), c.right.view(), o).left, c);
    std::printf("[ figures  ] satstereo MGM 8 directions --fill: bad1 %.2f%% bad2 %.2f%%\n", b.bad1, b.bad2);
    EXPECT_LT(b.bad1, 3.6);
  }
  {
    SgmOptions o = OurSgm(false, Aggregation::kSgm);
    o.paths = 16;
    const BadPixels b = Evaluate(MatchStereo(c.left.view(), c.right.view(), o).left, c);
    std::printf("[ figures  ] satstereo SGM 16 paths: bad1 %.2f%% bad2 %.2f%%\n", b.bad1, b.bad2);
    EXPECT_LT(b.bad1, 6.0);
  }
  // The other costs, MGM: census 9x7 + AD (measured 5.58 %), AD alone (10.54 %, the weakest).
  for (MatchingCost cost : {MatchingCost::kCensus9x7PlusAd, MatchingCost::kAbsoluteDifference}) {
    SgmOptions o = OurSgm(false, Aggregation::kMgm);
    o.cost = cost;
    o.p1 = 12;
    o.p2 = 128;
    const BadPixels b = Evaluate(MatchStereo(c.left.view(), c.right.view(), o).left, c);
    const bool mix = cost == MatchingCost::kCensus9x7PlusAd;
    std::printf("[ figures  ] satstereo MGM, %s: bad1 %.2f%% bad2 %.2f%%\n", mix ? "census 9x7 + AD" : "AD", b.bad1,
                b.bad2);
    EXPECT_LT(b.bad1, mix ? 6.0 : best_cv.bad1);
  }
}

}  // namespace
}  // namespace satstereo
