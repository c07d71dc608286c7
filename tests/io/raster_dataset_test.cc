#include "satstereo/io/raster_dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "satstereo/core/error.h"
#include "test_support.h"

namespace satstereo {
namespace {

constexpr const char* kWv3 = "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF";

TEST(RasterDataset, ReadsNitfInItsNativeType) {
  SATSTEREO_DATA_OR_SKIP(path, kWv3);
  const RasterDataset raster(path);
  EXPECT_EQ(raster.driver_name(), "NITF");
  EXPECT_EQ(raster.width(), 500);
  EXPECT_EQ(raster.height(), 500);
  EXPECT_EQ(raster.pixel_type(1), PixelType::kUInt16);
  const Image<std::uint16_t> window = raster.Read<std::uint16_t>(1, PixelWindow{17, 3, 31, 9});
  EXPECT_EQ(window.width(), 31);
  EXPECT_EQ(window.height(), 9);
  // The same pixels read as one full image agree with the window (offsets in (col, row) order).
  const Image<std::uint16_t> full = raster.Read<std::uint16_t>();
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 31; ++x) ASSERT_EQ(window(x, y), full(17 + x, 3 + y));
  EXPECT_TRUE(raster.Metadata("RPC").count("LINE_OFF"));
}

TEST(RasterDataset, WrongTypeAndWindowsOutsideAreRefusedNotSqueezed) {
  SATSTEREO_DATA_OR_SKIP(path, kWv3);
  const RasterDataset raster(path);
  EXPECT_TRUE(test::ThrowsError(
      [&] {
        raster.Read<std::uint8_t>(1, PixelWindow{0, 0, 4, 4});
      },
      ErrorCategory::kInvalidInput, {"UInt16, not UInt8"}));
  // An explicit conversion is available for previews.
  EXPECT_EQ(raster.ReadAs<float>(1, PixelWindow{0, 0, 4, 4}).width(), 4);
  EXPECT_TRUE(test::ThrowsError(
      [&] {
        raster.Read<std::uint16_t>(1, PixelWindow{490, 0, 20, 10});
      },
      ErrorCategory::kNoOverlap));
  EXPECT_THROW(raster.Read<std::uint16_t>(2, PixelWindow{0, 0, 1, 1}), Error);  // band 2 does not exist
}

TEST(RasterDataset, MissingAndNonRasterFilesAreIoErrors) {
  test::TempDir dir;
  EXPECT_TRUE(test::ThrowsError([&] { RasterDataset raster(dir.File("missing.tif")); }, ErrorCategory::kIo,
                                {"missing.tif: no such file"}));
  std::ofstream(dir.File("garbage.tif")) << "this is not an image";
  EXPECT_TRUE(
      test::ThrowsError([&] { RasterDataset raster(dir.File("garbage.tif")); }, ErrorCategory::kIo, {"garbage.tif"}));
  EXPECT_THROW(RasterDataset raster(dir.path()), Error);
}

TEST(RasterDataset, TruncatedNitfIsAClearIoError) {
  SATSTEREO_DATA_OR_SKIP(path, kWv3);
  test::TempDir dir;
  const std::string truncated = dir.File("half.ntf");
  const auto size = std::filesystem::file_size(path);
  {
    std::ifstream in(path, std::ios::binary);
    std::vector<char> bytes(size / 2);
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    std::ofstream(truncated, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  try {
    RasterDataset raster(truncated);
    FAIL() << "a truncated NITF must not open silently";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kIo);
    const std::string what = e.what();
    EXPECT_NE(what.find("half.ntf"), std::string::npos) << what;
    EXPECT_NE(what.find("truncated"), std::string::npos) << what;
    EXPECT_NE(what.find(std::to_string(size)), std::string::npos) << what;
  }
}

TEST(RasterDataset, CheckReadableCatchesTruncatedPixelsOfOtherFormats) {
  SATSTEREO_DATA_OR_SKIP(path, "s2p_pleiades/input_pair/img_01.tif");
  test::TempDir dir;
  const std::string truncated = dir.File("cut.tif");
  std::filesystem::copy_file(path, truncated);
  std::filesystem::resize_file(truncated, std::filesystem::file_size(path) * 3 / 4);
  // GeoTIFF keeps its directory at the start: it opens, and reading the end must fail clearly.
  EXPECT_TRUE(test::ThrowsError(
      [&] {
        const RasterDataset raster(truncated);
        raster.CheckReadable();
      },
      ErrorCategory::kIo, {"cut.tif"}));
}

}  // namespace
}  // namespace satstereo
