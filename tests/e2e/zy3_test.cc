// The ZY-3 triple views of WHU-TLC (blocks 0066 and 0067) through `RunPipeline` with default
// settings, scored by the protocol: every pixel of view 0 with a ground-truth height is
// localized with view 0's RPC at that height, and our DSM is looked up at that ground point (nearest
// cell). MAE, RMSE and the share within 2.5 m over the points the DSM covers; completeness = the
// share of points it covers. s2p (MGM, its defaults) gets MAE 0.78 / 0.86 m and completeness 82.0 /
// 79.6 % with the same protocol; the target is MAE <= 0.70 m and completeness >= 90 %.
// The data's README reports a likely half-cell offset of its 5 m ground truth (the error falls when
// the truth is moved about +3.0 m east and -2.5 m north) and asks for figures without that
// correction: the assertions use none; the corrected figures are printed beside them.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/pipeline/pipeline.h"
#include "test_support.h"

namespace satstereo {
namespace {

// The ground-truth shift the data's README reports (east, north; metres).
constexpr double kTruthShiftE = 3.0, kTruthShiftN = -2.5;

struct Protocol {
  std::int64_t points = 0, covered = 0, within = 0;
  double sum_abs = 0, sum_sq = 0, signed_sum = 0;
  double Mae() const { return sum_abs / std::max<std::int64_t>(1, covered); }
  double Rmse() const { return std::sqrt(sum_sq / std::max<std::int64_t>(1, covered)); }
  double Within() const { return static_cast<double>(within) / std::max<std::int64_t>(1, covered); }
  double Completeness() const { return static_cast<double>(covered) / std::max<std::int64_t>(1, points); }
};

TEST(Zy3, TripleViewDsmAgainstLidar) {
  SATSTEREO_DATA_OR_SKIP(root, "whu_tlc_dev");
  for (const std::string block : {"base0126block0066", "base0126block0067"}) {
    test::TempDir out;
    PipelineConfig config;
    for (int v = 0; v < 3; ++v) {
      const std::string image = root + "/image/" + std::to_string(v) + "/" + block + ".png";
      const std::string rpc = root + "/rpc/" + std::to_string(v) + "/" + block + ".rpc";
      config.images.push_back(image + ":" + rpc);
    }
    const PipelineSummary summary = RunPipeline(config, out.File("run"));
    std::ifstream report_file(summary.report);
    const nlohmann::json report = nlohmann::json::parse(report_file);

    const RasterDataset dsm_file(out.File("run/dsm.tif"));
    const auto g = *dsm_file.geotransform();
    const Image<float> dsm = dsm_file.Read<float>();
    const UtmZone zone = UtmZoneFromEpsg(std::stoi(report["crs"].get<std::string>().substr(5)));
    const RpcModel rpc0 = ReadRpcFile(root + "/rpc/0/" + block + ".rpc");
    const Image<float> truth = RasterDataset(root + "/height/0/" + block + ".pfm.vrt").Read<float>();
    Protocol p, shifted;
    const auto score = [&](const UtmPoint& u, double h, Protocol* q) {
      ++q->points;
      const int c = static_cast<int>(std::floor((u.easting_m - g[0]) / g[1]));
      const int r = static_cast<int>(std::floor((u.northing_m - g[3]) / g[5]));
      if (c < 0 || r < 0 || c >= dsm.width() || r >= dsm.height() || std::isnan(dsm(c, r))) return;
      const double e = std::abs(dsm(c, r) - h);
      ++q->covered;
      q->sum_abs += e;
      q->sum_sq += e * e;
      q->within += e < 2.5;
      q->signed_sum += dsm(c, r) - h;
    };
    for (int y = 0; y < truth.height(); ++y) {
      for (int x = 0; x < truth.width(); ++x) {
        const float h = truth(x, y);
        if (!(h > -999) || !std::isfinite(h)) continue;
        double lon = 0, lat = 0;
        rpc0.Localize(x, y, h, &lon, &lat);
        const UtmPoint u = GeodeticToUtm(lon, lat, zone);
        score(u, h, &p);
        score({u.easting_m + kTruthShiftE, u.northing_m + kTruthShiftN}, h, &shifted);
      }
    }
    std::printf(
        "ZY-3 %s: %d pairs, %.1f s, %.2f m grid: MAE %.3f m, RMSE %.3f m, %.1f %% within 2.5 m, "
        "completeness %.1f %% of %lld points\n",
        block.c_str(), static_cast<int>(report["pairs"].size()), summary.seconds, report["resolution_m"].get<double>(),
        p.Mae(), p.Rmse(), 100 * p.Within(), 100 * p.Completeness(), static_cast<long long>(p.points));
    std::printf("  mean signed error %+.3f m\n", p.signed_sum / std::max<std::int64_t>(1, p.covered));
    std::printf(
        "  with the truth moved %+.1f m east, %+.1f m north (the data's README): MAE %.3f m, RMSE %.3f m, "
        "%.1f %% within 2.5 m, completeness %.1f %%\n",
        kTruthShiftE, kTruthShiftN, shifted.Mae(), shifted.Rmse(), 100 * shifted.Within(),
        100 * shifted.Completeness());
    // What main achieves today: MAE 0.701 / 0.832 m, completeness 94.2 / 93.2 %, 97.6 / 96.4 % within
    // 2.5 m, all three pairs (with the truth's offset corrected: 0.588 / 0.703 m). The completeness
    // target (>= 90 %) is met; the MAE target (<= 0.70 m) is not (s2p 0.78 / 0.86 m); see the README.
    EXPECT_GT(p.points, 60000);
    EXPECT_EQ(report["pairs"].size(), 3u);  // the fore-aft pair (52 degrees) too
    EXPECT_LT(p.Mae(), 0.90);
    EXPECT_GE(p.Completeness(), 0.90);
    EXPECT_GT(p.Within(), 0.95);
  }
}

}  // namespace
}  // namespace satstereo
