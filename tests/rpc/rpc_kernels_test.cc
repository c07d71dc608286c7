// The Highway kernels of the RPC batches against their scalar references, bit for bit, on every
// SIMD target this CPU runs and on sizes that leave every possible tail.

#include "satstereo/rpc/rpc_kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "satstereo/io/rpc_io.h"
#include "simd_targets.h"
#include "test_support.h"

namespace satstereo {
namespace {

const std::size_t kSizes[] = {1, 2, 3, 5, 7, 8, 9, 15, 16, 17, 31, 33, 1023, 1025};

struct Points {
  std::vector<double> a, b, h;
};

// Uniform in the RPC's validity volume: ground points, or pixels with heights.
Points Random(const RpcModel& rpc, std::size_t n, bool pixels, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Points p;
  for (std::size_t i = 0; i < n; ++i) {
    p.a.push_back(pixels ? rpc.samp_off + u(rng) * rpc.samp_scale : rpc.lon_off + u(rng) * rpc.lon_scale);
    p.b.push_back(pixels ? rpc.line_off + u(rng) * rpc.line_scale : rpc.lat_off + u(rng) * rpc.lat_scale);
    p.h.push_back(rpc.height_off + u(rng) * rpc.height_scale);
  }
  return p;
}

bool SameBits(double x, double y) { return std::memcmp(&x, &y, sizeof(double)) == 0; }

TEST(RpcKernels, SeveralTargetsAreTested) {
  const std::string best = rpc_kernels::CurrentTarget();
  std::vector<std::string> targets;
  test::ForEachSimdTarget([&](const std::string& target) {
    std::printf("[ target   ] %s\n", target.c_str());
    EXPECT_EQ(rpc_kernels::CurrentTarget(), target);  // the dispatch follows the forced target
    targets.push_back(target);
  });
  ASSERT_FALSE(targets.empty());
  EXPECT_EQ(targets.front(), best);
  EXPECT_EQ(rpc_kernels::CurrentTarget(), best);  // restored
}

TEST(RpcKernels, ProjectEqualsScalarProjectBitForBit) {
  SATSTEREO_DATA_OR_SKIP(path, "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF");
  const RpcModel rpc = ReadImageRpc(path);
  test::ForEachSimdTarget([&](const std::string& target) {
    for (std::size_t n : kSizes) {
      const Points p = Random(rpc, n, false, n);
      std::vector<double> col(n, -1), row(n, -1);
      rpc_kernels::Project(rpc, p.a.data(), p.b.data(), p.h.data(), col.data(), row.data(), n);
      for (std::size_t i = 0; i < n; ++i) {
        const ImagePoint expected = rpc.Project(p.a[i], p.b[i], p.h[i]);
        ASSERT_TRUE(SameBits(col[i], expected.col) && SameBits(row[i], expected.row))
            << target << " n=" << n << " i=" << i << ": " << col[i] << " vs " << expected.col;
      }
    }
  });
}

TEST(RpcKernels, ProjectWritesOnlyItsOutputs) {
  SATSTEREO_DATA_OR_SKIP(path, "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF");
  const RpcModel rpc = ReadImageRpc(path);
  test::ForEachSimdTarget([&](const std::string& target) {
    const std::size_t n = 13;
    const Points p = Random(rpc, n, false, 3);
    std::vector<double> col(n + 8, 12345.0), row(n + 8, 12345.0);
    rpc_kernels::Project(rpc, p.a.data(), p.b.data(), p.h.data(), col.data(), row.data(), n);
    for (std::size_t i = n; i < n + 8; ++i) {
      ASSERT_EQ(col[i], 12345.0) << target;
      ASSERT_EQ(row[i], 12345.0) << target;
    }
  });
}

void ExpectLocalizeMatchesReference(const RpcModel& rpc, const std::string& label) {
  test::ForEachSimdTarget([&](const std::string& target) {
    for (std::size_t n : kSizes) {
      Points p = Random(rpc, n, true, 100 + n);
      if (n > 4) p.a[3] = std::nan("");  // a lane that never converges
      std::vector<double> lon(n), lat(n), lon_ref(n), lat_ref(n);
      std::vector<std::uint8_t> ok(n), ok_ref(n);
      rpc_kernels::LocalizeNewton(rpc, p.a.data(), p.b.data(), p.h.data(), lon.data(), lat.data(), ok.data(), n, 30,
                                  1e-7);
      rpc_kernels::LocalizeNewtonReference(rpc, p.a.data(), p.b.data(), p.h.data(), lon_ref.data(), lat_ref.data(),
                                           ok_ref.data(), n, 30, 1e-7);
      for (std::size_t i = 0; i < n; ++i) {
        ASSERT_EQ(ok[i], ok_ref[i]) << label << " " << target << " n=" << n << " i=" << i;
        if (!ok[i]) continue;
        ASSERT_TRUE(SameBits(lon[i], lon_ref[i]) && SameBits(lat[i], lat_ref[i]))
            << label << " " << target << " n=" << n << " i=" << i;
        // Converged means what it says, measured with the model's own projection.
        const ImagePoint back = rpc.Project(lon[i], lat[i], p.h[i]);
        ASSERT_LE(std::hypot(back.col - p.a[i], back.row - p.b[i]), 1e-7) << label << " " << target;
      }
      if (n > 4) {
        EXPECT_EQ(ok[3], 0) << label << " " << target;
      }
    }
  });
}

TEST(RpcKernels, LocalizeNewtonEqualsReferenceBitForBit) {
  SATSTEREO_DATA_OR_SKIP(path, "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF");
  ExpectLocalizeMatchesReference(ReadImageRpc(path), "WV3");
}

TEST(RpcKernels, LocalizeNewtonStartsFromInversePolynomials) {
  // DIMAP RPCs carry a Direct_Model, used as the starting point.
  SATSTEREO_DATA_OR_SKIP(path,
                         "shareloc_pleiades_wv3/phr_nice_rpc/RPC_PHR1B_P_201709281038393_SEN_PRG_FC_178609-001.XML");
  const RpcModel rpc = ReadRpcFile(path);
  ASSERT_TRUE(rpc.inverse_lon.has_value());
  ExpectLocalizeMatchesReference(rpc, "Pleiades DIMAP");
}

}  // namespace
}  // namespace satstereo
