// Known sub-pixel shifts of real Sentinel-2 patches (CNES Pandora2D's test data): the mean absolute
// disparity error with the intensity refinement must stay under 0.1 px. Convention of the data:
// right(x) = left(x - s), so our disparity (x_right = x_left - d) is -s.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "satstereo/io/raster_dataset.h"
#include "satstereo/sgm/sgm.h"
#include "test_support.h"

namespace satstereo {
namespace {

Image<std::uint16_t> ReadRounded(const std::string& path) {
  const Image<double> in = RasterDataset(path).Read<double>(1);  // reflectance DN 1700 - 6500
  Image<std::uint16_t> out(in.width(), in.height());
  for (int y = 0; y < in.height(); ++y) {
    for (int x = 0; x < in.width(); ++x) out.view()(x, y) = static_cast<std::uint16_t>(std::lround(in.view()(x, y)));
  }
  return out;
}

double MeanAbsoluteError(const Image<float>& d, double truth, int border) {
  double sum = 0;
  std::int64_t n = 0;
  for (int y = border; y < d.height() - border; ++y) {
    for (int x = border; x < d.width() - border; ++x) {
      const float v = d.view()(x, y);
      sum += std::isfinite(v) ? std::abs(v - truth) : 1.0;  // no estimate: counted as a 1 px error
      ++n;
    }
  }
  return sum / n;
}

TEST(SubpixelShift, Pandora2dShiftsUnderATenthOfAPixel) {
  SATSTEREO_DATA_OR_SKIP(root, "pandora2d_subpixel_shifts");
  int cases = 0;
  for (const char* tile : {"T19KER", "T50JML"}) {
    for (const char* shift : {"r+0.00c+0.25", "r+0.00c+0.50", "r+0.00c-0.25", "r+0.25c+0.25"}) {
      const std::string dir = root + "/" + tile + "/" + shift;
      const Image<std::uint16_t> left = ReadRounded(dir + "/left.tif"), right = ReadRounded(dir + "/right.tif");
      const double truth = -std::atof(shift + 7);  // the column shift, sign flipped
      SgmOptions o;
      o.min_disparity = -3;
      o.max_disparity = 3;
      const double cost_only = MeanAbsoluteError(MatchStereo(left.view(), right.view(), o).left, truth, 10);
      o.refine_radius = 3;
      const double refined = MeanAbsoluteError(MatchStereo(left.view(), right.view(), o).left, truth, 10);
      std::printf("[ figures  ] %s %s: mean |error| %.3f px with refinement, %.3f px from the costs alone\n", tile,
                  shift, refined, cost_only);
      // The row shift of the last case is not modelled by a 1-D matcher; it still stays under 0.1 px.
      EXPECT_LT(refined, 0.1) << tile << " " << shift;
      ++cases;
    }
  }
  EXPECT_EQ(cases, 8);
}

}  // namespace
}  // namespace satstereo
