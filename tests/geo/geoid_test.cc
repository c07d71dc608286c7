#include "satstereo/geo/geoid.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <vector>

#include "satstereo/core/error.h"
#include "test_support.h"

namespace satstereo {
namespace {

// An independent reading of the NOAA .gtx format: a 40-byte big-endian header (south latitude,
// west longitude, latitude step, longitude step as doubles; rows, columns as int32), then rows of
// big-endian float32 from south to north. Bilinear interpolation between the four nodes.
class GtxReader {
 public:
  explicit GtxReader(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    unsigned char header[40];
    in.read(reinterpret_cast<char*>(header), 40);
    lat0_ = BigDouble(header);
    lon0_ = BigDouble(header + 8);
    dlat_ = BigDouble(header + 16);
    dlon_ = BigDouble(header + 24);
    rows_ = static_cast<int>(BigU32(header + 32));
    cols_ = static_cast<int>(BigU32(header + 36));
    values_.resize(static_cast<std::size_t>(rows_) * cols_);
    std::vector<unsigned char> raw(values_.size() * 4);
    in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size()));
    for (std::size_t i = 0; i < values_.size(); ++i) {
      const std::uint32_t bits = BigU32(&raw[4 * i]);
      std::memcpy(&values_[i], &bits, 4);
    }
  }
  double Undulation(double lon, double lat) const {
    double x = (lon - lon0_) / dlon_;
    if (x < 0) x += 360.0 / dlon_;
    const double y = (lat - lat0_) / dlat_;
    const int c = static_cast<int>(std::floor(x));
    const int r = static_cast<int>(std::floor(y));
    const double fx = x - c, fy = y - r;
    // A global grid wraps in longitude: the column after the last is the first (-180 = +180).
    auto v = [this](int rr, int cc) {
      return static_cast<double>(values_[static_cast<std::size_t>(rr) * cols_ + (cc % cols_)]);
    };
    return (1 - fy) * ((1 - fx) * v(r, c) + fx * v(r, c + 1)) + fy * ((1 - fx) * v(r + 1, c) + fx * v(r + 1, c + 1));
  }

 private:
  static std::uint32_t BigU32(const unsigned char* p) {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
  }
  static double BigDouble(const unsigned char* p) {
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits = (bits << 8) | p[i];
    return std::bit_cast<double>(bits);
  }
  double lat0_, lon0_, dlat_, dlon_;
  int rows_, cols_;
  std::vector<float> values_;
};

TEST(Geoid, Egm96UndulationAtVentouxIsAbout51Metres) {
  SATSTEREO_DATA_OR_SKIP(grid_path, "shareloc_pleiades_wv3/geoid/egm96_15.gtx");
  const GeoidGrid geoid(grid_path);
  const double n = geoid.UndulationM(5.19, 44.21);  // Ventoux pair, SRTM tile N44E005
  EXPECT_GT(n, 50.0);
  EXPECT_LT(n, 52.5);
  const GtxReader reference(grid_path);
  EXPECT_NEAR(n, reference.Undulation(5.19, 44.21), 1e-3);
  // Conversions: SRTM heights are geoid heights, RPC heights ellipsoidal.
  EXPECT_NEAR(geoid.GeoidToEllipsoidalHeight(5.19, 44.21, 500.0), 500.0 + n, 1e-9);
  EXPECT_NEAR(geoid.EllipsoidalToGeoidHeight(5.19, 44.21, 500.0), 500.0 - n, 1e-9);
}

TEST(Geoid, AgreesWithAnIndependentGtxReaderWorldwide) {
  SATSTEREO_DATA_OR_SKIP(grid_path, "shareloc_pleiades_wv3/geoid/egm96_15.gtx");
  const GeoidGrid geoid(grid_path);
  const GtxReader reference(grid_path);
  const double places[][2] = {{-58.6, -34.5}, {55.71, -21.23}, {5.53, 43.27}, {-135.0, 30.0},
                              {-179.9, 10.3}, {179.9, -45.2},  {0.01, 0.01},  {-0.13, 51.5}};
  for (const auto& p : places) {
    EXPECT_NEAR(geoid.UndulationM(p[0], p[1]), reference.Undulation(p[0], p[1]), 1e-3)
        << "lon " << p[0] << " lat " << p[1];
  }
}

TEST(Geoid, MissingGridIsAnIoErrorNamingTheFile) {
  EXPECT_TRUE(test::ThrowsError([&] { GeoidGrid geoid("/nonexistent/egm96_15.gtx"); }, ErrorCategory::kIo,
                                {"/nonexistent/egm96_15.gtx"}));
}

}  // namespace
}  // namespace satstereo
