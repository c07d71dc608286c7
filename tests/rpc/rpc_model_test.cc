#include "satstereo/rpc/rpc_model.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "gdal_rpc_reference.h"
#include "satstereo/core/error.h"
#include "satstereo/io/rpc_io.h"
#include "test_support.h"

namespace satstereo {
namespace {

// Every image with an RPC in ../shared/data that GDAL opens directly.
const char* const kImagesWithRpc[] = {
    "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF",
    "shareloc_pleiades_wv3/wv3_nitf/wv3_30.NTF",
    "shareloc_pleiades_wv3/phr_nice_rpc/PHR1B_P_201709281038393_SEN_PRG_FC_178609-001.tif",
    "s2p_pleiades/input_pair/img_01.tif",
    "s2p_pleiades/input_pair/img_02.tif",
    "s2p_pleiades/input_triplet/img_01.tif",
    "s2p_pleiades/input_triplet/img_02.tif",
    "s2p_pleiades/input_triplet/img_03.tif",
    "whu_tlc_dev/image/0/base0126block0066.rpc.vrt",
    "whu_tlc_dev/image/1/base0126block0066.rpc.vrt",
    "whu_tlc_dev/image/2/base0126block0066.rpc.vrt",
    "whu_tlc_dev/image/0/base0126block0067.rpc.vrt",
    "whu_tlc_dev/image/1/base0126block0067.rpc.vrt",
    "whu_tlc_dev/image/2/base0126block0067.rpc.vrt",
};

TEST(RpcModel, ProjectionEqualsGdalOnEveryRealImageRpc) {
  int tested = 0;
  for (const char* relative : kImagesWithRpc) {
    SATSTEREO_DATA_OR_SKIP(path, relative);
    const RpcModel rpc = ReadImageRpc(path);
    const GdalRpcReference gdal(path);
    EXPECT_LT(WorstDifferenceFromGdal(rpc, gdal), 1e-6) << relative;
    ++tested;
  }
  EXPECT_EQ(tested, static_cast<int>(std::size(kImagesWithRpc)));
}

TEST(RpcModel, PixelConventionIsHalfAPixelFromGdal) {
  // At the normalization origin the polynomials give num[0]/den[0]: the raw RPC00B value, first pixel
  // centre at 0. GDAL reports it 0.5 px further, in its corner convention.
  SATSTEREO_DATA_OR_SKIP(path, "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF");
  const RpcModel rpc = ReadImageRpc(path);
  const ImagePoint p = rpc.Project(rpc.lon_off, rpc.lat_off, rpc.height_off);
  EXPECT_NEAR(p.col, rpc.samp.num[0] / rpc.samp.den[0] * rpc.samp_scale + rpc.samp_off, 1e-9);
  const GdalRpcReference gdal(path);
  double gc = 0, gr = 0;
  gdal.Project(rpc.lon_off, rpc.lat_off, rpc.height_off, &gc, &gr);
  EXPECT_NEAR(gc - p.col, 0.5, 1e-9);
  EXPECT_NEAR(gr - p.row, 0.5, 1e-9);
}

TEST(RpcModel, ShareLocNiceReferencePoint) {
  // shareloc: (7.048662660737769592, 43.72774839443545858, 0) -> GDAL col 100.4997, row 200.49995.
  SATSTEREO_DATA_OR_SKIP(path, "shareloc_pleiades_wv3/phr_nice_rpc/PHR1B_P_201709281038393_SEN_PRG_FC_178609-001.tif");
  const RpcModel rpc = ReadImageRpc(path);
  const ImagePoint p = rpc.Project(7.048662660737769592, 43.72774839443545858, 0.0);
  EXPECT_NEAR(p.col + kGdalRpcPixelOffset, 100.4997, 1e-4);
  EXPECT_NEAR(p.row + kGdalRpcPixelOffset, 200.49995, 1e-4);
}

TEST(RpcModel, AnalyticJacobianMatchesFiniteDifferences) {
  SATSTEREO_DATA_OR_SKIP(path, "s2p_pleiades/input_pair/img_01.tif");
  const RpcModel rpc = ReadImageRpc(path);
  const double lon = rpc.lon_off + 0.3 * rpc.lon_scale, lat = rpc.lat_off - 0.2 * rpc.lat_scale,
               h = rpc.height_off + 0.4 * rpc.height_scale;
  RpcJacobian j;
  rpc.Project(lon, lat, h, &j);
  const double e_deg = 1e-7, e_m = 1e-3;
  auto d = [&](double dlon, double dlat, double dh, double eps) {
    const ImagePoint a = rpc.Project(lon + dlon, lat + dlat, h + dh), b = rpc.Project(lon - dlon, lat - dlat, h - dh);
    return std::pair<double, double>((a.col - b.col) / (2 * eps), (a.row - b.row) / (2 * eps));
  };
  const auto [cl, rl] = d(e_deg, 0, 0, e_deg);
  const auto [ca, ra] = d(0, e_deg, 0, e_deg);
  const auto [ch, rh] = d(0, 0, e_m, e_m);
  EXPECT_NEAR(j.dcol_dlon, cl, 1e-6 * std::abs(cl) + 1e-3);
  EXPECT_NEAR(j.drow_dlon, rl, 1e-6 * std::abs(rl) + 1e-3);
  EXPECT_NEAR(j.dcol_dlat, ca, 1e-6 * std::abs(ca) + 1e-3);
  EXPECT_NEAR(j.drow_dlat, ra, 1e-6 * std::abs(ra) + 1e-3);
  EXPECT_NEAR(j.dcol_dh, ch, 1e-7);
  EXPECT_NEAR(j.drow_dh, rh, 1e-7);
}

TEST(RpcModel, LocalizeProjectRoundTripsBelowAMicropixel) {
  for (const char* relative : kImagesWithRpc) {
    SATSTEREO_DATA_OR_SKIP(path, relative);
    const RpcModel rpc = ReadImageRpc(path);
    double worst_px = 0.0;
    for (int i = 0; i <= 8; ++i) {
      for (int j = 0; j <= 8; ++j) {
        for (int k = 0; k <= 2; ++k) {
          // The image extent (offset +- scale) including its borders, at the height extremes.
          const double col = rpc.samp_off + rpc.samp_scale * (-1.0 + i / 4.0);
          const double row = rpc.line_off + rpc.line_scale * (-1.0 + j / 4.0);
          const double h = rpc.height_off + rpc.height_scale * (k - 1.0);
          double lon = 0, lat = 0;
          rpc.Localize(col, row, h, &lon, &lat);
          const ImagePoint back = rpc.Project(lon, lat, h);
          worst_px = std::max({worst_px, std::abs(back.col - col), std::abs(back.row - row)});
        }
      }
    }
    EXPECT_LT(worst_px, 1e-6) << relative;
  }
}

TEST(RpcModel, ProjectLocalizeRoundTripReturnsTheGroundPoint) {
  SATSTEREO_DATA_OR_SKIP(path, "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF");
  const RpcModel rpc = ReadImageRpc(path);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 200; ++n) {
    const double lon = rpc.lon_off + u(rng) * rpc.lon_scale, lat = rpc.lat_off + u(rng) * rpc.lat_scale;
    const double h = rpc.height_off + u(rng) * rpc.height_scale;
    const ImagePoint p = rpc.Project(lon, lat, h);
    double lon2 = 0, lat2 = 0;
    rpc.Localize(p.col, p.row, h, &lon2, &lat2);
    // 1e-6 px at 0.3 m GSD is 3e-7 m, about 3e-12 degrees.
    EXPECT_NEAR(lon2, lon, 1e-11);
    EXPECT_NEAR(lat2, lat, 1e-11);
  }
}

TEST(RpcModel, LocalizationThatCannotConvergeThrows) {
  SATSTEREO_DATA_OR_SKIP(path, "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF");
  RpcModel rpc = ReadImageRpc(path);
  rpc.samp.num.fill(0.0);  // the column no longer depends on the ground: no solution
  double lon = 0, lat = 0;
  EXPECT_TRUE(test::ThrowsError([&] { rpc.Localize(100.0, 100.0, 0.0, &lon, &lat); }, ErrorCategory::kNumericalFailure,
                                {"did not converge"}));
  EXPECT_THROW(rpc.Localize(std::nan(""), 0.0, 0.0, &lon, &lat), Error);
}

TEST(RpcModel, BatchesEqualSinglePointCallsForAnyThreadCount) {
  SATSTEREO_DATA_OR_SKIP(path, "s2p_pleiades/input_pair/img_02.tif");
  const RpcModel rpc = ReadImageRpc(path);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::size_t n = 5003;  // not a multiple of any block or lane count
  std::vector<double> lon(n), lat(n), h(n), col(n), row(n);
  for (std::size_t i = 0; i < n; ++i) {
    lon[i] = rpc.lon_off + u(rng) * rpc.lon_scale;
    lat[i] = rpc.lat_off + u(rng) * rpc.lat_scale;
    h[i] = rpc.height_off + u(rng) * rpc.height_scale;
  }
  std::vector<double> lon_by_threads[2], lat_by_threads[2];
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    rpc.ProjectBatch(lon, lat, h, col, row);
    for (std::size_t i = 0; i < n; ++i) {
      const ImagePoint p = rpc.Project(lon[i], lat[i], h[i]);
      ASSERT_EQ(col[i], p.col) << "point " << i;  // bit for bit
      ASSERT_EQ(row[i], p.row) << "point " << i;
    }
    auto& lon2 = lon_by_threads[threads - 1];
    auto& lat2 = lat_by_threads[threads - 1];
    lon2.resize(n);
    lat2.resize(n);
    EXPECT_EQ(rpc.LocalizeBatch(col, row, h, lon2, lat2), 0u);
    for (std::size_t i = 0; i < n; ++i) {
      const ImagePoint p = rpc.Project(lon2[i], lat2[i], h[i]);
      ASSERT_LE(std::hypot(p.col - col[i], p.row - row[i]), LocalizeOptions{}.tolerance_px) << "point " << i;
    }
  }
  omp_set_num_threads(omp_get_num_procs());
  EXPECT_EQ(lon_by_threads[0], lon_by_threads[1]);  // the same bits whatever the thread count
  EXPECT_EQ(lat_by_threads[0], lat_by_threads[1]);
}

TEST(RpcModel, CropAndScaleDescribeTheWindowAndTheResampledImage) {
  SATSTEREO_DATA_OR_SKIP(path, "s2p_pleiades/input_pair/img_01.tif");
  const RpcModel rpc = ReadImageRpc(path);
  const double lon = rpc.lon_off + 0.1 * rpc.lon_scale, lat = rpc.lat_off, h = rpc.height_off;
  const ImagePoint full = rpc.Project(lon, lat, h);
  const ImagePoint crop = rpc.Crop(150.0, 40.0).Project(lon, lat, h);
  EXPECT_NEAR(crop.col, full.col - 150.0, 1e-9);
  EXPECT_NEAR(crop.row, full.row - 40.0, 1e-9);
  const ImagePoint half = rpc.Scale(0.5).Project(lon, lat, h);
  EXPECT_NEAR(half.col, 0.5 * (full.col + 0.5) - 0.5, 1e-9);  // pixel edges coincide
  EXPECT_NEAR(half.row, 0.5 * (full.row + 0.5) - 0.5, 1e-9);
  EXPECT_THROW(rpc.Scale(0.0), Error);
}

}  // namespace
}  // namespace satstereo
