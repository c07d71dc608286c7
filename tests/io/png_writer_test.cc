#include "satstereo/io/png_writer.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "satstereo/core/error.h"
#include "satstereo/io/raster_dataset.h"
#include "test_support.h"

namespace satstereo {
namespace {

TEST(PngWriter, GreyAndRgbRoundTrip) {
  test::TempDir dir;
  Image<unsigned char> r(33, 17), g(33, 17), b(33, 17);
  for (int y = 0; y < 17; ++y) {
    for (int x = 0; x < 33; ++x) {
      r(x, y) = static_cast<unsigned char>(x * 7);
      g(x, y) = static_cast<unsigned char>(y * 11);
      b(x, y) = static_cast<unsigned char>(x ^ y);
    }
  }
  WritePng(dir.File("grey.png"), {r.view()});
  WritePng(dir.File("rgb.png"), {r.view(), g.view(), b.view()});
  EXPECT_EQ(dir.List(), (std::vector<std::string>{"grey.png", "rgb.png"}));
  const RasterDataset grey(dir.File("grey.png"));
  EXPECT_EQ(grey.band_count(), 1);
  const RasterDataset rgb(dir.File("rgb.png"));
  ASSERT_EQ(rgb.band_count(), 3);
  const Image<unsigned char> back_b = rgb.Read<unsigned char>(3);
  const Image<unsigned char> back_grey = grey.Read<unsigned char>(1);
  for (int y = 0; y < 17; ++y) {
    for (int x = 0; x < 33; ++x) {
      ASSERT_EQ(back_b(x, y), b(x, y));
      ASSERT_EQ(back_grey(x, y), r(x, y));
    }
  }
}

// Every zlib level holds the same pixels; the highest writes a smaller file than the fastest.
TEST(PngWriter, LevelsChangeTheSizeNotThePixels) {
  test::TempDir dir;
  Image<unsigned char> a(256, 128);
  for (int y = 0; y < 128; ++y) {
    for (int x = 0; x < 256; ++x) a(x, y) = static_cast<unsigned char>((x / 8) * 3 + (y / 5) * 7 + ((x * y) % 5));
  }
  WritePng(dir.File("fast.png"), {a.view()}, 1);
  WritePng(dir.File("small.png"), {a.view()}, 9);
  for (const char* name : {"fast.png", "small.png"}) {
    const Image<unsigned char> back = RasterDataset(dir.File(name)).Read<unsigned char>(1);
    EXPECT_TRUE(test::BitIdentical(back, a)) << name;
  }
  EXPECT_LT(std::filesystem::file_size(dir.File("small.png")), std::filesystem::file_size(dir.File("fast.png")));
}

TEST(PngWriter, RejectsTwoBandsAndMismatchedSizes) {
  test::TempDir dir;
  Image<unsigned char> a(4, 4, 0), b(5, 4, 0);
  EXPECT_THROW(WritePng(dir.File("x.png"), {a.view(), a.view()}), Error);
  EXPECT_THROW(WritePng(dir.File("y.png"), {a.view(), a.view(), b.view()}), Error);
  EXPECT_THROW(WritePng(dir.File("z.png"), {a.view()}, 0), Error);
  EXPECT_THROW(WritePng(dir.File("z.png"), {a.view()}, 10), Error);
  EXPECT_TRUE(dir.List().empty());
}

}  // namespace
}  // namespace satstereo
