#include "satstereo/io/image_metadata.h"

#include <gtest/gtest.h>

#include <filesystem>
#include "nitf_fixture.h"

#include "satstereo/core/error.h"
#include "satstereo/io/png_writer.h"
#include "test_support.h"

namespace satstereo {
namespace {

TEST(AcquisitionTime, ParsesTheMetadataForms) {
  const auto nitf = ParseAcquisitionTime("20150317153012");
  ASSERT_TRUE(nitf);
  EXPECT_EQ(nitf->ToIso8601(), "2015-03-17T15:30:12Z");
  const auto tiff = ParseAcquisitionTime("2014:10:05 16:02:59");
  ASSERT_TRUE(tiff);
  EXPECT_EQ(tiff->ToIso8601(), "2014-10-05T16:02:59Z");
  const auto iso = ParseAcquisitionTime("2013-06-29T06:37:14.4Z");
  ASSERT_TRUE(iso);
  EXPECT_EQ(iso->year, 2013);
  EXPECT_DOUBLE_EQ(iso->second, 14.4);
  EXPECT_EQ(iso->ToIso8601(), "2013-06-29T06:37:14.4Z");
  EXPECT_TRUE(ParseAcquisitionTime("20150317153012  "));  // NITF blank padding
}

TEST(AcquisitionTime, RejectsGarbageAndImpossibleDates) {
  EXPECT_FALSE(ParseAcquisitionTime(""));
  EXPECT_FALSE(ParseAcquisitionTime("yesterday"));
  EXPECT_FALSE(ParseAcquisitionTime("20151317153012"));  // month 13
  EXPECT_FALSE(ParseAcquisitionTime("2015031715301"));   // 13 digits
  EXPECT_FALSE(ParseAcquisitionTime("2015-03-17T25:00:00"));
}

TEST(ImageMetadata, WorldView3Nitf) {
  SATSTEREO_DATA_OR_SKIP(path, "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF");
  const ImageMetadata m = ReadImageMetadata(path);
  EXPECT_EQ(m.driver, "NITF");
  EXPECT_EQ(m.width, 500);
  EXPECT_EQ(m.height, 500);
  EXPECT_EQ(m.band_count, 1);
  EXPECT_EQ(m.pixel_type, PixelType::kUInt16);
  EXPECT_EQ(m.bit_depth, 16);  // NITF_ABPP=16 in this file
  ASSERT_TRUE(m.has_rpc);
  EXPECT_EQ(m.rpc.at("LINE_OFF"), "17495");
  EXPECT_EQ(m.rpc.at("ERR_BIAS"), "0.87");
  ASSERT_TRUE(m.acquisition_time);
  EXPECT_EQ(m.acquisition_time->ToIso8601(), "2002-12-16T15:16:29Z");
  EXPECT_EQ(m.acquisition_time_source, "NITF IDATIM");
  EXPECT_FALSE(m.sun_azimuth_deg);  // this file has no USE00A
}

TEST(ImageMetadata, Use00aAnglesAndStdidcDate) {
  SATSTEREO_DATA_OR_SKIP(source, "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF");
  test::TempDir dir;
  const std::string path = dir.File("angles.ntf");
  ASSERT_TRUE(WriteNitfWithAngles(source, path, 123.4, 56.7, 12.34, "20150317153012"));
  const ImageMetadata m = ReadImageMetadata(path);
  ASSERT_TRUE(m.sun_azimuth_deg);
  EXPECT_DOUBLE_EQ(*m.sun_azimuth_deg, 123.4);
  EXPECT_DOUBLE_EQ(*m.sun_elevation_deg, 56.7);
  EXPECT_DOUBLE_EQ(*m.satellite_obliquity_deg, 12.34);
  EXPECT_DOUBLE_EQ(*m.angle_to_north_deg, 45.0);
  ASSERT_TRUE(m.acquisition_time);
  EXPECT_EQ(m.acquisition_time->ToIso8601(), "2015-03-17T15:30:12Z");  // STDIDC wins over IDATIM
  EXPECT_EQ(m.acquisition_time_source, "NITF STDIDC");
  EXPECT_TRUE(m.has_rpc);  // GDAL carries RPC00B through the copy
}

TEST(ImageMetadata, PleiadesGeoTiffDateFromItsDatasetId) {
  struct Case {
    const char* file;
    const char* iso;
  };
  const Case cases[] = {{"s2p_pleiades/input_pair/img_01.tif", "2013-06-29T06:37:14.4Z"},
                        {"s2p_pleiades/input_pair/img_02.tif", "2013-06-29T06:37:38.9Z"},
                        {"s2p_pleiades/input_triplet/img_01.tif", "2013-04-17T10:36:44.8Z"},
                        {"s2p_pleiades/input_triplet/img_03.tif", "2013-04-17T10:37:05.7Z"}};
  for (const Case& c : cases) {
    SATSTEREO_DATA_OR_SKIP(path, c.file);
    const ImageMetadata m = ReadImageMetadata(path);
    EXPECT_TRUE(m.has_rpc) << c.file;
    EXPECT_EQ(m.pixel_type, PixelType::kUInt16) << c.file;
    ASSERT_TRUE(m.acquisition_time) << c.file;
    EXPECT_EQ(m.acquisition_time->ToIso8601(), c.iso) << c.file;
  }
}

TEST(ImageMetadata, PngWithoutRpcIsNotAnError) {
  test::TempDir dir;
  Image<unsigned char> grey(17, 9, 128);
  const std::string path = dir.File("plain.png");
  WritePng(path, {grey.view()});
  const ImageMetadata m = ReadImageMetadata(path);
  EXPECT_FALSE(m.has_rpc);
  EXPECT_TRUE(m.rpc.empty());
  EXPECT_EQ(m.driver, "PNG");
  EXPECT_EQ(m.width, 17);
  EXPECT_FALSE(m.acquisition_time);
}

TEST(ImageMetadata, TruncatedNitfFailsWithTheFileName) {
  SATSTEREO_DATA_OR_SKIP(source, "shareloc_pleiades_wv3/wv3_nitf/wv3_30.NTF");
  test::TempDir dir;
  const std::string path = dir.File("cut.ntf");
  test::CopyTruncated(source, path);
  EXPECT_TRUE(test::ThrowsError([&] { ReadImageMetadata(path); }, ErrorCategory::kIo, {"cut.ntf: truncated NITF"}));
}

}  // namespace
}  // namespace satstereo
