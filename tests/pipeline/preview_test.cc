// preview.png: the hillshade, the colour relief with its height legend, and the labels, read back
// from the PNG.

#include "satstereo/pipeline/preview.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>

#include "satstereo/io/raster_dataset.h"
#include "test_support.h"

namespace satstereo {
namespace {

TEST(Preview, ShowsTheColourReliefBesideTheHillshadeAndLabels) {
  const FusionGrid grid = MakeFusionGrid(UtmZoneFromEpsg(32631), {500000, 4000000, 500100, 4000060}, 1.0);
  ASSERT_EQ(grid.width, 100);
  ASSERT_EQ(grid.height, 60);
  FusedRasters r;
  r.dsm = Image<float>(grid.width, grid.height);
  r.labels = Image<std::uint8_t>(grid.width, grid.height, 6);
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) r.dsm(x, y) = static_cast<float>(x);  // a ramp, low in the west
  }
  r.dsm(50, 30) = std::numeric_limits<float>::quiet_NaN();
  test::TempDir dir;
  WritePreview(dir.File("preview.png"), grid, r, true);

  const RasterDataset png(dir.File("preview.png"));
  const int gap = 10, pw = grid.width, panels = 3;
  ASSERT_EQ(png.width(), panels * pw + (panels + 1) * gap);
  ASSERT_EQ(png.band_count(), 3);
  const Image<std::uint8_t> red = png.Read<std::uint8_t>(1), green = png.Read<std::uint8_t>(2),
                            blue = png.Read<std::uint8_t>(3);
  const auto rgb = [&](int x, int y) { return std::array<int, 3>{red(x, y), green(x, y), blue(x, y)}; };
  const int relief = gap + (pw + gap);  // the second panel's left edge
  // The 2nd percentile's height (about 2 m) takes the ramp's first colour, the 98th's the last.
  EXPECT_EQ(rgb(relief + 1, gap + 10), (std::array<int, 3>{40, 90, 160}));
  EXPECT_EQ(rgb(relief + 98, gap + 10), (std::array<int, 3>{250, 250, 250}));
  // No data is dark red in the hillshade and in the relief; the labels panel shows buildings red.
  EXPECT_EQ(rgb(gap + 50, gap + 30), (std::array<int, 3>{90, 0, 0}));
  EXPECT_EQ(rgb(relief + 50, gap + 30), (std::array<int, 3>{90, 0, 0}));
  EXPECT_EQ(rgb(relief + pw + gap + 5, gap + 5), (std::array<int, 3>{210, 50, 40}));
  // The legend under the relief starts with the ramp's first colour.
  const int legend_y = grid.height + 2 * gap + 6;
  EXPECT_EQ(rgb(relief, legend_y), (std::array<int, 3>{40, 90, 160}));
}

// The hillshade's sun stands in the north-west, 45 degrees up: slopes facing north and west are
// brighter than flat ground, those facing south and east darker, and flat ground is lit at
// 40 + 215 sin 45 degrees. Lambert's law on the unit normal gives the grey levels.
TEST(Preview, HillshadeIsLitFromTheNorthWest) {
  const FusionGrid grid = MakeFusionGrid(UtmZoneFromEpsg(32631), {500000, 4000000, 500080, 4000080}, 1.0);
  ASSERT_EQ(grid.width, 80);
  FusedRasters r;
  r.dsm = Image<float>(grid.width, grid.height, 0.0f);
  r.labels = Image<std::uint8_t>(grid.width, grid.height, 6);
  // Quadrants: flat (north-west), rising to the south = facing north (north-east), rising to the
  // east = facing west (south-west), rising to the north = facing south (south-east); slope 1.
  for (int y = 0; y < 80; ++y) {
    for (int x = 0; x < 80; ++x) {
      if (y < 40 && x >= 40) r.dsm(x, y) = static_cast<float>(y);
      if (y >= 40 && x < 40) r.dsm(x, y) = static_cast<float>(x);
      if (y >= 40 && x >= 40) r.dsm(x, y) = static_cast<float>(-y);
    }
  }
  test::TempDir dir;
  WritePreview(dir.File("preview.png"), grid, r, false);
  const Image<std::uint8_t> grey = RasterDataset(dir.File("preview.png")).Read<std::uint8_t>(1);
  const int gap = 10;
  const auto at = [&](int x, int y) { return static_cast<int>(grey(gap + x, gap + y)); };
  // (sin 45 + cos 45 * cos 45) / sqrt 2 facing north or west, (sin 45 - cos 45 * cos 45) / sqrt 2 facing south.
  const double s = std::sqrt(0.5);
  EXPECT_EQ(at(20, 20), static_cast<int>(40 + 215 * s));
  EXPECT_EQ(at(60, 20), static_cast<int>(40 + 215 * (s + 0.5) / std::sqrt(2.0)));
  EXPECT_EQ(at(20, 60), static_cast<int>(40 + 215 * (s + 0.5) / std::sqrt(2.0)));
  EXPECT_EQ(at(60, 60), static_cast<int>(40 + 215 * (s - 0.5) / std::sqrt(2.0)));
}

}  // namespace
}  // namespace satstereo
