#include "satstereo/io/geotiff_writer.h"

#include <gdal.h>
#include <gtest/gtest.h>
#include <ogr_srs_api.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

#include "satstereo/core/error.h"
#include "satstereo/geo/crs.h"
#include "satstereo/io/raster_dataset.h"
#include "test_support.h"

namespace satstereo {
namespace {

const GeoReference kUtm31{{500000.0, 0.5, 0.0, 4800000.0, 0.0, -0.5}, "EPSG:32631"};

template <typename T>
Image<T> RandomImage(int width, int height, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 2047.0);
  Image<T> image(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) image(x, y) = static_cast<T>(u(rng));
  return image;
}

TEST(GeoTiffWriter, Float32CogRoundTripIsBitIdenticalWithNanNodataAndCrs) {
  test::TempDir dir;
  // Odd size, larger than one 512 tile in both directions, with NaN holes.
  Image<float> dsm = RandomImage<float>(1031, 517, 7);
  for (int y = 0; y < dsm.height(); ++y) {
    for (int x = 0; x < dsm.width(); ++x) {
      dsm(x, y) = dsm(x, y) * 0.123f - 20.0f;
      if ((x * 7 + y * 13) % 29 == 0) dsm(x, y) = std::numeric_limits<float>::quiet_NaN();
    }
  }
  const std::string path = dir.File("dsm.tif");
  GeoTiffOptions options;
  options.nodata = std::numeric_limits<double>::quiet_NaN();
  WriteGeoTiff<float>(path, dsm.view(), kUtm31, options);
  EXPECT_EQ(dir.List(), std::vector<std::string>{"dsm.tif"});  // no temporary or sidecar left

  const RasterDataset back(path);
  EXPECT_TRUE(test::BitIdentical(back.Read<float>(), dsm));
  EXPECT_EQ(back.Metadata("IMAGE_STRUCTURE").at("LAYOUT"), "COG");
  EXPECT_EQ(back.Metadata("IMAGE_STRUCTURE").at("COMPRESSION"), "DEFLATE");
  EXPECT_EQ(back.Metadata("IMAGE_STRUCTURE").at("PREDICTOR"), "3");  // floating-point predictor
  ASSERT_TRUE(back.nodata());
  EXPECT_TRUE(std::isnan(*back.nodata()));
  ASSERT_TRUE(back.geotransform());
  EXPECT_EQ(*back.geotransform(), kUtm31.geotransform);
  OGRSpatialReferenceH srs = OSRNewSpatialReference(back.crs_wkt().c_str());
  ASSERT_NE(srs, nullptr);
  EXPECT_STREQ(OSRGetAuthorityCode(srs, nullptr), "32631");
  OSRDestroySpatialReference(srs);
  // 512 x 512 tiles and at least one overview level.
  GDALDatasetH h = GDALOpen(path.c_str(), GA_ReadOnly);
  int bx = 0, by = 0;
  GDALGetBlockSize(GDALGetRasterBand(h, 1), &bx, &by);
  EXPECT_EQ(bx, 512);
  EXPECT_EQ(by, 512);
  EXPECT_GE(GDALGetOverviewCount(GDALGetRasterBand(h, 1)), 1);
  GDALClose(h);
}

TEST(GeoTiffWriter, IntegerTypesAndMultipleBandsRoundTrip) {
  test::TempDir dir;
  const Image<std::uint16_t> a = RandomImage<std::uint16_t>(37, 23, 1);
  const Image<std::uint16_t> b = RandomImage<std::uint16_t>(37, 23, 2);
  const std::string path = dir.File("two.tif");
  WriteGeoTiff<std::uint16_t>(path, {a.view(), b.view()}, kUtm31);
  const RasterDataset back(path);
  EXPECT_EQ(back.band_count(), 2);
  EXPECT_TRUE(test::BitIdentical(back.Read<std::uint16_t>(1), a));
  EXPECT_TRUE(test::BitIdentical(back.Read<std::uint16_t>(2), b));

  Image<std::uint8_t> labels(301, 199);
  const std::uint8_t codes[] = {2, 5, 6, 9, 17, 65};
  for (int y = 0; y < labels.height(); ++y)
    for (int x = 0; x < labels.width(); ++x) labels(x, y) = codes[(x / 10 + y / 7) % 6];
  GeoTiffOptions options;
  options.color_table = {{6, {255, 0, 0, 255}}, {9, {0, 0, 255, 255}}};
  const std::string label_path = dir.File("labels.tif");
  WriteGeoTiff<std::uint8_t>(label_path, labels.view(), kUtm31, options);
  const RasterDataset label_back(label_path);
  EXPECT_TRUE(test::BitIdentical(label_back.Read<std::uint8_t>(), labels));
  GDALDatasetH h = GDALOpen(label_path.c_str(), GA_ReadOnly);
  GDALColorTableH table = GDALGetRasterColorTable(GDALGetRasterBand(h, 1));
  ASSERT_NE(table, nullptr);
  EXPECT_EQ(GDALGetColorEntry(table, 9)->c3, 255);
  GDALClose(h);
}

TEST(GeoTiffWriter, PlainTiledGeoTiffForIntermediates) {
  test::TempDir dir;
  const Image<double> values = RandomImage<double>(129, 65, 3);
  GeoTiffOptions options;
  options.cloud_optimized = false;
  options.block_size = 64;
  const std::string path = dir.File("plain.tif");
  WriteGeoTiff<double>(path, values.view(), kUtm31, options);
  const RasterDataset back(path);
  EXPECT_TRUE(test::BitIdentical(back.Read<double>(), values));
  EXPECT_FALSE(back.Metadata("IMAGE_STRUCTURE").count("LAYOUT"));
}

TEST(GeoTiffWriter, MissingDirectoryFailsAndLeavesNothing) {
  test::TempDir dir;
  const Image<float> image(8, 8, 1.0f);
  EXPECT_TRUE(test::ThrowsError([&] { WriteGeoTiff<float>(dir.File("missing/dsm.tif"), image.view(), kUtm31); },
                                ErrorCategory::kIo, {"missing/dsm.tif"}));
  EXPECT_TRUE(dir.List().empty());
}

int WriteIntoReadOnly(const std::string& ro_dir) {
  const Image<float> image(8, 8, 1.0f);
  try {
    WriteGeoTiff<float>(ro_dir + "/dsm.tif", image.view(), kUtm31);
    return 1;
  } catch (const Error& e) {
    return e.category() == ErrorCategory::kIo ? 0 : 2;
  }
}

TEST(GeoTiffWriter, ReadOnlyDirectoryFailsAndLeavesNothing) {
  test::TempDir dir;
  const std::string ro = dir.File("ro");
  std::filesystem::create_directory(ro);
  std::filesystem::permissions(ro, std::filesystem::perms(0555));
  EXPECT_EQ(test::RunUnprivileged(&WriteIntoReadOnly, ro), 0);
  EXPECT_TRUE(std::filesystem::is_empty(ro));
}

// The codec's level changes the file's size, never its pixels: COG and plain tiled GeoTIFF, DEFLATE
// and ZSTD, from the fastest level to the smallest file.
TEST(GeoTiffWriter, CompressionLevelsKeepThePixels) {
  test::TempDir dir;
  Image<float> dsm = RandomImage<float>(611, 523, 3);
  for (int y = 0; y < dsm.height(); ++y) {
    for (int x = 0; x < dsm.width(); ++x) dsm(x, y) = std::round(dsm(x, y) / 64.0f) + 0.25f * ((x / 16) % 3);
  }
  for (const bool cog : {true, false}) {
    for (const char* codec : {"DEFLATE", "ZSTD"}) {
      std::uintmax_t fastest = 0, smallest = 0;
      for (const int level : {1, 9}) {
        GeoTiffOptions options;
        options.cloud_optimized = cog;
        options.compression = codec;
        options.compression_level = level;
        const std::string path =
            dir.File(std::string(codec) + (cog ? "_cog_" : "_tiled_") + std::to_string(level) + ".tif");
        WriteGeoTiff<float>(path, dsm.view(), kUtm31, options);
        EXPECT_TRUE(test::BitIdentical(RasterDataset(path).Read<float>(), dsm)) << path;
        (level == 1 ? fastest : smallest) = std::filesystem::file_size(path);
      }
      EXPECT_LT(smallest, fastest) << codec << (cog ? " COG" : " tiled");
    }
  }
}

TEST(GeoTiffWriter, BadOptionsAndInputsAreNamed) {
  test::TempDir dir;
  const Image<float> image(8, 8, 1.0f);
  GeoTiffOptions options;
  options.block_size = 100;
  EXPECT_TRUE(test::CheckRefuses(options, "block_size 100"));
  EXPECT_THROW(WriteGeoTiff<float>(dir.File("a.tif"), image.view(), kUtm31, options), Error);
  options = GeoTiffOptions{};
  options.compression_level = 10;
  EXPECT_TRUE(test::CheckRefuses(options, "compression_level 10 must be in [0, 9] for DEFLATE"));
  options.compression = "ZSTD";
  std::string why;
  EXPECT_TRUE(options.Check(&why)) << why;  // ZSTD goes to 22
  options.compression_level = -1;
  EXPECT_TRUE(test::CheckRefuses(options, "compression_level -1"));
  EXPECT_THROW(WriteGeoTiff<float>(dir.File("a.tif"), image.view(), kUtm31, options), Error);
  EXPECT_THROW(WriteGeoTiff<float>(dir.File("b.tif"), image.view(), GeoReference{{0, 1, 0, 0, 0, 1}, "nonsense"}),
               Error);
  const Image<float> other(9, 8, 1.0f);
  EXPECT_THROW(WriteGeoTiff<float>(dir.File("c.tif"), {image.view(), other.view()}, kUtm31), Error);
  EXPECT_TRUE(dir.List().empty());
}

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A window of an image as its own image.
template <typename T>
Image<T> Crop(const Image<T>& image, int x0, int y0, int width, int height) {
  Image<T> out(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) out(x, y) = image(x0 + x, y0 + y);
  return out;
}

class GeoTiffStreamTest : public ::testing::TestWithParam<std::size_t> {};

// In memory (the default limit) and through the GeoTIFF on disk (a limit of 0).
INSTANTIATE_TEST_SUITE_P(Intermediates, GeoTiffStreamTest,
                         ::testing::Values(GeoTiffStream::kDefaultMemoryLimitBytes, std::size_t{0}));

TEST_P(GeoTiffStreamTest, WindowByWindowIsWriteGeoTiffToTheByte) {
  test::TempDir dir;
  // Odd sizes, larger than one block and than the overview threshold, windows across block edges.
  const int width = 1100, height = 700;
  Image<float> dsm = RandomImage<float>(width, height, 7);
  for (int x = 0; x < width; x += 3) dsm(x, x % height) = std::numeric_limits<float>::quiet_NaN();
  const Image<std::uint16_t> a = RandomImage<std::uint16_t>(width, height, 8);
  const Image<std::uint16_t> b = RandomImage<std::uint16_t>(width, height, 9);
  GeoTiffOptions heights;
  heights.nodata = std::numeric_limits<double>::quiet_NaN();
  WriteGeoTiff<float>(dir.File("whole.tif"), dsm.view(), kUtm31, heights);
  WriteGeoTiff<std::uint16_t>(dir.File("whole2.tif"), {a.view(), b.view()}, kUtm31);
  {
    GeoTiffStream one(dir.File("streamed.tif"), width, height, 1, PixelType::kFloat32, kUtm31, heights, GetParam());
    GeoTiffStream two(dir.File("streamed2.tif"), width, height, 2, PixelType::kUInt16, kUtm31, {}, GetParam());
    for (int y0 = 0; y0 < height; y0 += 300) {
      for (int x0 = 0; x0 < width; x0 += 257) {
        const int w = std::min(257, width - x0), h = std::min(300, height - y0);
        const Image<float> d = Crop(dsm, x0, y0, w, h);
        one.Write<float>(1, x0, y0, d.view());
        const Image<std::uint16_t> ca = Crop(a, x0, y0, w, h), cb = Crop(b, x0, y0, w, h);
        two.Write<std::uint16_t>(1, x0, y0, ca.view());
        two.Write<std::uint16_t>(2, x0, y0, cb.view());
      }
    }
    EXPECT_FALSE(std::filesystem::exists(dir.File("streamed.tif")));  // not before Commit
    one.Commit();
    two.Commit();
  }
  EXPECT_EQ(FileBytes(dir.File("streamed.tif")), FileBytes(dir.File("whole.tif")));
  EXPECT_EQ(FileBytes(dir.File("streamed2.tif")), FileBytes(dir.File("whole2.tif")));
  // Only the four outputs are left: no intermediate.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 4);
}

// The colour table is known once every window is written (the labels a run found): set then, it
// reaches the output, and GDAL prints nothing (a GeoTIFF intermediate once printed libtiff's
// "Cannot modify tag PhotometricInterpretation while writing").
TEST_P(GeoTiffStreamTest, AColourTableSetAfterTheWindowsReachesTheOutputSilently) {
  test::TempDir dir;
  const Image<std::uint8_t> labels = RandomImage<std::uint8_t>(600, 500, 3);
  testing::internal::CaptureStderr();
  {
    GeoTiffStream s(dir.File("labels.tif"), 600, 500, 1, PixelType::kUInt8, kUtm31, {}, GetParam());
    s.Write<std::uint8_t>(1, 0, 0, Crop(labels, 0, 0, 600, 250).view());
    s.Write<std::uint8_t>(1, 0, 250, Crop(labels, 0, 250, 600, 250).view());
    s.SetColorTable({{6, {210, 50, 40, 255}}, {9, {0, 0, 255, 255}}});
    s.Commit();
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_TRUE(test::BitIdentical(RasterDataset(dir.File("labels.tif")).Read<std::uint8_t>(), labels));
  GDALDatasetH h = GDALOpen(dir.File("labels.tif").c_str(), GA_ReadOnly);
  ASSERT_NE(h, nullptr);
  GDALColorTableH table = GDALGetRasterColorTable(GDALGetRasterBand(h, 1));
  ASSERT_NE(table, nullptr);
  const GDALColorEntry* six = GDALGetColorEntry(table, 6);
  ASSERT_NE(six, nullptr);
  EXPECT_EQ(six->c1, 210);
  EXPECT_EQ(six->c3, 40);
  EXPECT_EQ(GDALGetColorEntry(table, 9)->c3, 255);
  GDALClose(h);
}

TEST_P(GeoTiffStreamTest, WithoutCommitLeavesNothingAndRefusesWindowsOutside) {
  test::TempDir dir;
  {
    GeoTiffStream s(dir.File("x.tif"), 40, 30, 1, PixelType::kUInt8, kUtm31, {}, GetParam());
    const Image<std::uint8_t> w(10, 10, 3);
    EXPECT_THROW(s.Write<std::uint8_t>(1, 35, 0, w.view()), Error);
    EXPECT_THROW(s.Write<std::uint8_t>(2, 0, 0, w.view()), Error);
    s.Write<std::uint8_t>(1, 0, 0, w.view());
  }
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 0);
}

}  // namespace
}  // namespace satstereo
