// The fused tile file: what is written is read back to the bit, and a foreign or truncated file is refused.

#include "satstereo/mvs/fused_tile_file.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "satstereo/core/error.h"
#include "test_support.h"

namespace satstereo {
namespace {

FusedTileFile Sample() {
  FusedTileFile f;
  const int w = 37, h = 23;  // odd sizes
  FusedRasters& r = f.rasters;
  r.col0 = 512;
  r.row0 = 1024;
  r.dsm = Image<float>(w, h);
  r.labels = Image<std::uint8_t>(w, h);
  r.count = Image<std::uint16_t>(w, h);
  r.pairs = Image<std::uint8_t>(w, h);
  r.mad = Image<float>(w, h);
  r.filled = Image<std::uint8_t>(w, h);
  r.ortho = Image<float>(w, h);
  r.bound68 = Image<float>(w, h);
  r.bound90 = Image<float>(w, h);
  r.change = Image<std::uint32_t>(w, h);
  r.base_to_height = Image<float>(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      r.dsm(x, y) = (x + y) % 7 == 0 ? std::numeric_limits<float>::quiet_NaN() : 100.0f + 0.37f * x - 0.11f * y;
      r.labels(x, y) = static_cast<std::uint8_t>((x * y) % 256);
      r.count(x, y) = static_cast<std::uint16_t>(x * 1000 + y);
      r.pairs(x, y) = static_cast<std::uint8_t>(y);
      r.mad(x, y) = 0.01f * x;
      r.filled(x, y) = (x + y) % 2;
      r.ortho(x, y) = (x * y) % 5 == 0 ? std::numeric_limits<float>::quiet_NaN() : 300.0f + 1.5f * x;
      r.bound68(x, y) = std::isnan(r.dsm(x, y)) ? std::numeric_limits<float>::quiet_NaN() : 0.1f * y;
      r.bound90(x, y) = std::isnan(r.dsm(x, y)) ? std::numeric_limits<float>::quiet_NaN() : 0.3f * y;
      r.change(x, y) = x == 5 ? 20160101u + static_cast<std::uint32_t>(y) : 0u;
      r.base_to_height(x, y) = 0.2f + 0.01f * x;
    }
  }
  f.counts = {123456789012LL, 5, 6, 7, 8, 9, 10};
  f.key = "plan 0123456789abcdef jobs 3:0,4,9";
  return f;
}

TEST(FusedTileFile, RoundTripsToTheBit) {
  test::TempDir dir;
  const std::string path = dir.File("f0001.tile");
  const FusedTileFile a = Sample();
  WriteFusedTileFile(path, a);
  const FusedTileFile b = ReadFusedTileFile(path);
  EXPECT_EQ(b.key, a.key);
  EXPECT_EQ(ReadFusedTileKey(path), a.key);
  EXPECT_EQ(b.rasters.col0, 512);
  EXPECT_EQ(b.rasters.row0, 1024);
  EXPECT_EQ(b.counts.points_in, 123456789012LL);
  EXPECT_EQ(b.counts.ground_points_dropped, 8);
  EXPECT_EQ(b.counts.cells_changed, 9);
  EXPECT_EQ(b.counts.cells_over_uncertainty, 10);
  EXPECT_TRUE(test::BitIdentical(a.rasters.dsm, b.rasters.dsm));
  EXPECT_TRUE(test::BitIdentical(a.rasters.labels, b.rasters.labels));
  EXPECT_TRUE(test::BitIdentical(a.rasters.count, b.rasters.count));
  EXPECT_TRUE(test::BitIdentical(a.rasters.pairs, b.rasters.pairs));
  EXPECT_TRUE(test::BitIdentical(a.rasters.mad, b.rasters.mad));
  EXPECT_TRUE(test::BitIdentical(a.rasters.filled, b.rasters.filled));
  EXPECT_TRUE(test::BitIdentical(a.rasters.ortho, b.rasters.ortho));
  EXPECT_TRUE(test::BitIdentical(a.rasters.bound68, b.rasters.bound68));
  EXPECT_TRUE(test::BitIdentical(a.rasters.bound90, b.rasters.bound90));
  EXPECT_TRUE(test::BitIdentical(a.rasters.change, b.rasters.change));
  EXPECT_TRUE(test::BitIdentical(a.rasters.base_to_height, b.rasters.base_to_height));
  // Nothing but the file is left in the folder.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

TEST(FusedTileFile, RefusesRastersOfDifferentSizes) {
  test::TempDir dir;
  FusedTileFile a = Sample();
  a.rasters.ortho = Image<float>();  // a tile made without its ortho layer
  EXPECT_TRUE(test::ThrowsError([&] { WriteFusedTileFile(dir.File("a.tile"), a); }, ErrorCategory::kInvalidInput,
                                {"a.tile", "ortho"}));
  EXPECT_FALSE(std::filesystem::exists(dir.File("a.tile")));
}

TEST(FusedTileFile, ReadsIntoABufferOfAnySizeAndReadsTheCountsAlone) {
  test::TempDir dir;
  const FusedTileFile a = Sample();
  WriteFusedTileFile(dir.File("a.tile"), a);
  FusedTileFile small;
  small.key = "old";
  small.rasters.dsm = Image<float>(3, 2, 1.0f);  // another size: reallocated
  ReadFusedTileFile(dir.File("a.tile"), &small);
  EXPECT_EQ(small.key, a.key);
  EXPECT_TRUE(test::BitIdentical(a.rasters.dsm, small.rasters.dsm));
  const float* buffer = small.rasters.dsm.data();
  ReadFusedTileFile(dir.File("a.tile"), &small);  // the same size: the buffer is kept
  EXPECT_EQ(small.rasters.dsm.data(), buffer);
  EXPECT_TRUE(test::BitIdentical(a.rasters.mad, small.rasters.mad));
  EXPECT_TRUE(test::BitIdentical(a.rasters.filled, small.rasters.filled));
  const FusedTileCounts counts = ReadFusedTileCounts(dir.File("a.tile"));
  EXPECT_EQ(counts.points_in, 123456789012LL);
  EXPECT_EQ(counts.ground_points_dropped, 8);
  EXPECT_THROW(ReadFusedTileCounts(dir.File("missing.tile")), Error);
}

TEST(FusedTileFile, RefusesTruncatedAndForeignFiles) {
  test::TempDir dir;
  const std::string path = dir.File("f.tile");
  WriteFusedTileFile(path, Sample());
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 10);
  EXPECT_THROW(ReadFusedTileFile(path), Error);
  // The header is intact, but a tile without all its cells is no tile: fusion makes it again.
  EXPECT_EQ(ReadFusedTileKey(path), "");
  EXPECT_THROW(ReadFusedTileCounts(path), Error);
  std::ofstream(dir.File("other.tile")) << "not a tile";
  EXPECT_THROW(ReadFusedTileFile(dir.File("other.tile")), Error);
  EXPECT_EQ(ReadFusedTileKey(dir.File("other.tile")), "");
  EXPECT_EQ(ReadFusedTileKey(dir.File("missing.tile")), "");
  try {
    ReadFusedTileFile(path);
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kIo);
    EXPECT_NE(std::string(e.what()).find("f.tile"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace satstereo
