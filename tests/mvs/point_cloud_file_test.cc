// A job's point file: what is written is read back to the bit, and a foreign, truncated or padded
// file is refused with kIo before anything is allocated for the count it claims.

#include "satstereo/mvs/point_cloud_file.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>

#include "satstereo/core/error.h"
#include "test_support.h"

namespace satstereo {
namespace {

ErrorCategory ReadCategory(const std::string& path) {
  try {
    ReadPointCloudFile(path);
  } catch (const Error& e) {
    return e.category();
  }
  ADD_FAILURE() << path << " was read";
  return ErrorCategory::kCancelled;
}

TEST(PointCloudFile, RoundTripAndForeignTruncatedOrPaddedFiles) {
  test::TempDir dir;
  PointCloud cloud;
  cloud.crs = UtmZone{31, false};
  for (int i = 0; i < 13; ++i)
    cloud.Add(400000.0 + i, 5000000.0 - i, 10.5f * i, static_cast<std::uint8_t>(i % 7), i, 0.5f, 0.01f, i % 3);
  const std::string path = dir.File("points.bin");
  WritePointCloudFile(path, cloud);
  const PointCloud back = ReadPointCloudFile(path);
  ASSERT_TRUE(back.crs.utm());
  EXPECT_EQ(back.crs.utm()->zone, 31);
  EXPECT_FALSE(back.crs.utm()->north);
  EXPECT_EQ(back.easting_m, cloud.easting_m);
  EXPECT_EQ(back.height_m, cloud.height_m);
  EXPECT_EQ(back.pair_id, cloud.pair_id);

  const auto size = std::filesystem::file_size(path);
  std::filesystem::copy_file(path, dir.File("cut.bin"));
  std::filesystem::resize_file(dir.File("cut.bin"), size - 1);
  EXPECT_EQ(ReadCategory(dir.File("cut.bin")), ErrorCategory::kIo);
  std::filesystem::copy_file(path, dir.File("padded.bin"));
  std::filesystem::resize_file(dir.File("padded.bin"), size + 8);
  EXPECT_EQ(ReadCategory(dir.File("padded.bin")), ErrorCategory::kIo);
  // A header that claims 2^40 points (8 TB per array): refused, not allocated (bad_alloc before).
  std::ofstream(dir.File("huge.bin"), std::ios::binary).write("SSPCLD01\x1f\0\0\0\0\0\0\0\0\0\0\0\0\x01\0\0", 24);
  EXPECT_EQ(ReadCategory(dir.File("huge.bin")), ErrorCategory::kIo);
  std::ofstream(dir.File("foreign.bin"), std::ios::binary) << "not points at all";
  EXPECT_EQ(ReadCategory(dir.File("foreign.bin")), ErrorCategory::kIo);
}

// Read into a cloud that held a larger file: the smaller file's points, nothing of the earlier ones.
TEST(PointCloudFile, ReadIntoAUsedCloudHoldsOnlyTheFilesPoints) {
  test::TempDir dir;
  PointCloud large, small;
  large.crs = UtmZone{31, true};
  small.crs = UtmZone{32, false};
  for (int i = 0; i < 40; ++i) large.Add(1.0 * i, 2.0 * i, 3.0 * i, 1, 4.0f, 0.5f, 0.1f, 2);
  for (int i = 0; i < 9; ++i) small.Add(-1.0 * i, -2.0 * i, -3.0 * i, 5, 6.0f, 0.25f, 0.2f, 7);
  WritePointCloudFile(dir.File("large.bin"), large);
  WritePointCloudFile(dir.File("small.bin"), small);
  PointCloud cloud;
  ReadPointCloudFile(dir.File("large.bin"), &cloud);
  ASSERT_EQ(cloud.size(), 40u);
  ReadPointCloudFile(dir.File("small.bin"), &cloud);
  ASSERT_EQ(cloud.size(), 9u);
  ASSERT_TRUE(cloud.crs.utm());
  EXPECT_EQ(cloud.crs.utm()->zone, 32);
  EXPECT_EQ(cloud.easting_m, small.easting_m);
  EXPECT_EQ(cloud.northing_m, small.northing_m);
  EXPECT_EQ(cloud.height_m, small.height_m);
  EXPECT_EQ(cloud.label, small.label);
  EXPECT_EQ(cloud.intensity, small.intensity);
  EXPECT_EQ(cloud.confidence, small.confidence);
  EXPECT_EQ(cloud.residual_m, small.residual_m);
  EXPECT_EQ(cloud.pair_id, small.pair_id);
}

}  // namespace
}  // namespace satstereo
