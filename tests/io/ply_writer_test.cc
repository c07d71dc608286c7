#include "satstereo/io/ply_writer.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <span>
#include <sstream>

#include "satstereo/core/error.h"
#include "test_support.h"

namespace satstereo {
namespace {

template <typename T>
T At(const std::string& bytes, std::size_t offset) {
  T v;
  std::memcpy(&v, bytes.data() + offset, sizeof(T));
  return v;
}

TEST(PlyWriter, BinaryLittleEndianWithExtraFields) {
  test::TempDir dir;
  const std::string path = dir.File("cloud.ply");
  {
    PlyWriter ply(path, {{"x", PlyType::kFloat64},
                         {"y", PlyType::kFloat64},
                         {"z", PlyType::kFloat64},
                         {"label", PlyType::kUInt8},
                         {"confidence", PlyType::kFloat32},
                         {"pair", PlyType::kUInt16}});
    ply.AddPoint(std::vector<double>{356789.125, 5012345.875, 512.25, 6, 0.75, 3});
    ply.AddPoint(std::vector<double>{356790.5, 5012346.0, -3.5, 300, 1.0, 70000});  // clamped integers
    EXPECT_TRUE(dir.List().size() == 1 && dir.List()[0] != "cloud.ply");            // not there yet
    ply.Commit();
  }
  const std::string bytes = test::FileBytes(path);
  const std::string end = "end_header\n";
  const auto header_end = bytes.find(end);
  ASSERT_NE(header_end, std::string::npos);
  const std::string header = bytes.substr(0, header_end + end.size());
  EXPECT_EQ(header.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u) << header;
  std::istringstream lines(header);
  std::string line;
  long long count = -1;
  std::vector<std::string> properties;
  while (std::getline(lines, line)) {
    if (line.rfind("element vertex ", 0) == 0) count = std::stoll(line.substr(15));
    if (line.rfind("property ", 0) == 0) properties.push_back(line.substr(9));
  }
  EXPECT_EQ(count, 2);
  EXPECT_EQ(properties, (std::vector<std::string>{"double x", "double y", "double z", "uint8 label", "float confidence",
                                                  "uint16 pair"}));
  const std::size_t record = 3 * 8 + 1 + 4 + 2;
  const std::size_t data = header.size();
  ASSERT_EQ(bytes.size(), data + 2 * record);
  EXPECT_EQ(At<double>(bytes, data), 356789.125);
  EXPECT_EQ(At<double>(bytes, data + 8), 5012345.875);
  EXPECT_EQ(At<double>(bytes, data + 16), 512.25);
  EXPECT_EQ(At<std::uint8_t>(bytes, data + 24), 6);
  EXPECT_EQ(At<float>(bytes, data + 25), 0.75f);
  EXPECT_EQ(At<std::uint16_t>(bytes, data + 29), 3);
  EXPECT_EQ(At<std::uint8_t>(bytes, data + record + 24), 255);
  EXPECT_EQ(At<std::uint16_t>(bytes, data + record + 29), 65535);
}

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Points packed by the caller make the file AddPoint makes, and a record count that does not fit
// the bytes is refused.
TEST(PlyWriter, PackedRecordsAreThePointsFile) {
  test::TempDir dir;
  const std::vector<PlyProperty> layout = {
      {"x", PlyType::kFloat64}, {"label", PlyType::kUInt8}, {"c", PlyType::kFloat32}, {"pair", PlyType::kUInt16}};
  const auto write = [&](const std::string& name, bool packed) {
    PlyWriter ply(dir.File(name), layout, {"crs EPSG:32631"});
    EXPECT_EQ(ply.record_bytes(), 15u);
    std::vector<unsigned char> records;
    for (int i = 0; i < 1000; ++i) {
      const double x = 400000.25 + i;
      const std::uint8_t label = static_cast<std::uint8_t>(i % 7);
      const float c = 0.001f * i;
      const std::uint16_t pair = static_cast<std::uint16_t>(i % 5);
      if (!packed) {
        ply.AddPoint(std::vector<double>{x, static_cast<double>(label), c, static_cast<double>(pair)});
        continue;
      }
      unsigned char r[15];
      std::memcpy(r, &x, 8);
      std::memcpy(r + 8, &label, 1);
      std::memcpy(r + 9, &c, 4);
      std::memcpy(r + 13, &pair, 2);
      records.insert(records.end(), r, r + 15);
    }
    if (packed) {
      EXPECT_THROW(ply.AddRecords(records, 999), Error);
      ply.AddRecords(std::span<const unsigned char>(records).first(15 * 400), 400);
      ply.AddRecords(std::span<const unsigned char>(records).subspan(15 * 400), 600);
    }
    EXPECT_EQ(ply.point_count(), 1000);
    ply.Commit();
  };
  write("points.ply", false);
  write("records.ply", true);
  const std::string a = Bytes(dir.File("points.ply")), b = Bytes(dir.File("records.ply"));
  EXPECT_GT(a.size(), 15000u);
  EXPECT_EQ(a, b);
}

TEST(PlyWriter, UncommittedCloudLeavesNoFile) {
  test::TempDir dir;
  {
    PlyWriter ply(dir.File("cloud.ply"), {{"x", PlyType::kFloat32}});
    ply.AddPoint(std::vector<double>{1.0});
  }
  EXPECT_TRUE(dir.List().empty());
}

TEST(PlyWriter, BadPropertiesAndPointsAreRejected) {
  test::TempDir dir;
  EXPECT_THROW(PlyWriter(dir.File("a.ply"), {}), Error);
  EXPECT_THROW(PlyWriter(dir.File("b.ply"), {{"x", PlyType::kFloat32}, {"x", PlyType::kFloat32}}), Error);
  EXPECT_THROW(PlyWriter(dir.File("c.ply"), {{"has space", PlyType::kFloat32}}), Error);
  PlyWriter ply(dir.File("d.ply"), {{"x", PlyType::kFloat32}, {"y", PlyType::kFloat32}});
  EXPECT_THROW(ply.AddPoint(std::vector<double>{1.0}), Error);
  EXPECT_THROW(PlyWriter(dir.File("missing/e.ply"), {{"x", PlyType::kFloat32}}), Error);
}

}  // namespace
}  // namespace satstereo
