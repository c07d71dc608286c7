// WriteNitf against GDAL reading the file back: pixels, ABPP, IDATIM, USE00A angles, and an RPC00B
// that equals RoundedForRpc00b of the model written.

#include "satstereo/io/nitf_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "satstereo/core/error.h"
#include "satstereo/io/image_metadata.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rpc/rpc_from_camera.h"
#include "test_support.h"

namespace satstereo {
namespace {

// An RPC fitted to a simple pinhole 600 km above (-81.6, 30.3), with RPC00B-exact normalization.
RpcModel FittedRpc(bool rpc00b_normalization) {
  const double lon0 = -81.6557, lat0 = 30.3322;
  auto camera = [&](const GeodeticPoint& p) {
    const double x = (p.lon_deg - lon0) * 96000.0, y = (p.lat_deg - lat0) * 111000.0, z = p.h_m;
    const double depth = 6.0e5 - z - 0.2 * x;
    return ImagePoint{700 + 1.2e6 * (x + 0.3 * z) / depth, 650 - 1.2e6 * (y - 0.1 * z) / depth};
  };
  GroundVolume v{lon0 - 0.004, lon0 + 0.004, lat0 - 0.0035, lat0 + 0.0035, -20, 90};
  RpcFitOptions o;
  o.rpc00b_normalization = rpc00b_normalization;
  return FitRpcToCamera(camera, v, o);
}

TEST(NitfWriter, GdalReadsBackPixelsDatesAnglesAndTheRoundedRpc) {
  test::TempDir dir;
  Image<std::uint16_t> pixels(37, 23);
  std::mt19937 rng(3);
  for (int y = 0; y < pixels.height(); ++y)
    for (int x = 0; x < pixels.width(); ++x) pixels(x, y) = static_cast<std::uint16_t>(rng() % 2048);
  NitfOptions o;
  o.idatim = "20150408153910";
  o.file_datetime = o.idatim;
  o.has_rpc = true;
  o.rpc = FittedRpc(true);
  o.tres.push_back({"USE00A", Use00aTre(354.4, 0.5, 20.79, 55.53, 126.44)});
  const std::string path = dir.File("view.ntf");
  WriteNitf(path, pixels.view(), o);

  const RasterDataset raster(path);
  EXPECT_EQ(raster.driver_name(), "NITF");
  EXPECT_EQ(raster.bit_depth(), 11);
  const Image<std::uint16_t> back = raster.Read<std::uint16_t>();
  for (int y = 0; y < pixels.height(); ++y)
    for (int x = 0; x < pixels.width(); ++x) ASSERT_EQ(back(x, y), pixels(x, y)) << x << "," << y;

  const ImageMetadata m = ReadImageMetadata(path);
  ASSERT_TRUE(m.acquisition_time.has_value());
  EXPECT_EQ(m.acquisition_time->ToIso8601(), "2015-04-08T15:39:10Z");
  EXPECT_DOUBLE_EQ(*m.sun_elevation_deg, 55.5);  // the TRE keeps 0.1 degree
  EXPECT_DOUBLE_EQ(*m.sun_azimuth_deg, 126.4);
  EXPECT_DOUBLE_EQ(*m.satellite_obliquity_deg, 20.79);
  EXPECT_DOUBLE_EQ(*m.angle_to_north_deg, 354.0);

  // Every field of the RPC GDAL reads equals the rounding we predicted, bit for bit.
  const RpcModel read = ReadImageRpc(path);
  const RpcModel expected = RoundedForRpc00b(o.rpc);
  for (const RpcNormalizationTerm& term : kRpcNormalization) {
    EXPECT_EQ(read.*term.member, expected.*term.member) << term.name;
  }
  for (int k = 0; k < 20; ++k) {
    EXPECT_EQ(read.line.num[k], expected.line.num[k]) << k;
    EXPECT_EQ(read.line.den[k], expected.line.den[k]) << k;
    EXPECT_EQ(read.samp.num[k], expected.samp.num[k]) << k;
    EXPECT_EQ(read.samp.den[k], expected.samp.den[k]) << k;
  }
  // With RPC00B normalization only the coefficients' 7th digit moves: the model barely changes.
  double worst = 0;
  for (double h : {-20.0, 35.0, 90.0}) {
    const ImagePoint a = o.rpc.Project(-81.6557 + 0.003, 30.3322 - 0.002, h),
                     b = read.Project(-81.6557 + 0.003, 30.3322 - 0.002, h);
    worst = std::max(worst, std::hypot(a.col - b.col, a.row - b.row));
  }
  EXPECT_LT(worst, 1e-3);
  // Without it, the offsets move and the stored model is another camera.
  const RpcModel loose = FittedRpc(false);
  const RpcModel loose_stored = RoundedForRpc00b(loose);
  const ImagePoint a = loose.Project(-81.6557, 30.3322, 0), b = loose_stored.Project(-81.6557, 30.3322, 0);
  EXPECT_GT(std::hypot(a.col - b.col, a.row - b.row), 0.01);
}

TEST(NitfWriter, Use00aHasItsFixedLengthAndRejectsAbsurdAngles) {
  EXPECT_EQ(Use00aTre(0, 0.31, 5, 10, 0).size(), 107u);
  EXPECT_EQ(Use00aTre(-90, 2.0, 45.5, -3.2, 359.9).size(), 107u);
  EXPECT_THROW(Use00aTre(0, 0.5, 95, 40, 100), Error);
  EXPECT_THROW(Use00aTre(0, 0.5, 10, 40, 360), Error);
  EXPECT_THROW(Use00aTre(0, std::nan(""), 10, 40, 100), Error);
}

TEST(NitfWriter, BadOptionsAndUnwritablePathsAreClearErrors) {
  test::TempDir dir;
  Image<std::uint16_t> pixels(8, 8, 5);
  NitfOptions o;
  o.idatim = "2015-04-08";
  EXPECT_TRUE(test::ThrowsError([&] { WriteNitf(dir.File("a.ntf"), pixels.view(), o); }, ErrorCategory::kInvalidInput,
                                {"a.ntf"}));
  o.idatim.clear();
  EXPECT_TRUE(
      test::ThrowsError([&] { WriteNitf(dir.File("missing/folder/a.ntf"), pixels.view(), o); }, ErrorCategory::kIo));
  EXPECT_TRUE(dir.List().empty());  // nothing half-written
}

}  // namespace
}  // namespace satstereo
