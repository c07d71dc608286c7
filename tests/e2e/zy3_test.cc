// The ZY-3 triple views of WHU-TLC (blocks 0066 and 0067) through `RunPipeline` with default
// settings, scored by the protocol: every pixel of view 0 with a ground-truth height is
// localized with view 0's RPC at that height, and our DSM is looked up at that ground point (nearest
// cell). MAE, RMSE and the share within 2.5 m over the points the DSM covers; completeness = the
// share of points it covers. s2p (MGM, its defaults) gets MAE 0.78 / 0.86 m and completeness 82.0 /
// 79.6 % with the same protocol; the target is MAE <= 0.70 m and completeness >= 90 %.
// The data's README reports a likely half-cell offset of its 5 m ground truth (the error falls when
// the truth is moved about +3.0 m east and -2.5 m north) and asks for figures without that
// correction: the assertions use none; the corrected figures are printed beside them.
//
// Each pair is also run alone and scored the same way, to show where the fused DSM's error comes
// from: which pairs cover a point, and what fusion gains where all three do.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/pipeline/pipeline.h"
#include "test_support.h"
#include "zy3_blocks.h"

namespace satstereo {
namespace {

// The ground-truth shift the data's README reports (east, north; metres).
constexpr double kTruthShiftE = 3.0, kTruthShiftN = -2.5;
constexpr std::array<std::array<int, 2>, 3> kPairs = {{{0, 1}, {0, 2}, {1, 2}}};
constexpr std::uint8_t kAllPairs = (1u << kPairs.size()) - 1;  // a point every pair covers

struct Protocol {
  std::int64_t points = 0, covered = 0, within = 0;
  double sum_abs = 0, sum_sq = 0, signed_sum = 0;
  void Add(float dsm, double truth) {
    ++points;
    if (std::isnan(dsm)) return;
    const double e = dsm - truth;
    ++covered;
    sum_abs += std::abs(e);
    sum_sq += e * e;
    within += std::abs(e) < 2.5;
    signed_sum += e;
  }
  double Mae() const { return sum_abs / std::max<std::int64_t>(1, covered); }
  double Rmse() const { return std::sqrt(sum_sq / std::max<std::int64_t>(1, covered)); }
  double Within() const { return static_cast<double>(within) / std::max<std::int64_t>(1, covered); }
  double Completeness() const { return static_cast<double>(covered) / std::max<std::int64_t>(1, points); }
};

// A DSM written by the pipeline, looked up at ground points (nearest cell; NaN outside or empty).
class DsmLookup {
 public:
  explicit DsmLookup(const std::string& path) {
    const RasterDataset file(path);
    g_ = *file.geotransform();
    dsm_ = file.Read<float>();
  }
  float At(double easting_m, double northing_m) const {
    const int c = static_cast<int>(std::floor((easting_m - g_[0]) / g_[1]));
    const int r = static_cast<int>(std::floor((northing_m - g_[3]) / g_[5]));
    if (c < 0 || r < 0 || c >= dsm_.width() || r >= dsm_.height()) return std::numeric_limits<float>::quiet_NaN();
    return dsm_(c, r);
  }

 private:
  std::array<double, 6> g_{};
  Image<float> dsm_;
};

std::string PairName(const std::array<int, 2>& p) { return std::to_string(p[0]) + "-" + std::to_string(p[1]); }

TEST(Zy3, TripleViewDsmAgainstLidar) {
  SATSTEREO_DATA_OR_SKIP(root, "whu_tlc_dev");
  for (const std::string block : {"base0126block0066", "base0126block0067"}) {
    test::TempDir out;
    const BlockRun fused_run = RunBlock(root, block, {}, out.File("run"));
    const nlohmann::json& report = fused_run.report;
    const std::string crs = report["crs"].get<std::string>();
    const UtmZone zone = UtmZoneFromEpsg(std::stoi(crs.substr(5)));
    const std::vector<TruthPoint> truth = TruthPoints(root, block, zone);
    const DsmLookup fused(out.File("run/dsm.tif"));

    Protocol p, shifted;
    std::vector<float> fused_height(truth.size());
    for (std::size_t k = 0; k < truth.size(); ++k) {
      const TruthPoint& t = truth[k];
      fused_height[k] = fused.At(t.ground.easting_m, t.ground.northing_m);
      p.Add(fused_height[k], t.height_m);
      shifted.Add(fused.At(t.ground.easting_m + kTruthShiftE, t.ground.northing_m + kTruthShiftN), t.height_m);
    }
    std::printf(
        "ZY-3 %s: %d pairs, %.1f s, %.2f m grid: MAE %.3f m, RMSE %.3f m, %.1f %% within 2.5 m, "
        "completeness %.1f %% of %lld points\n",
        block.c_str(), static_cast<int>(report["pairs"].size()), fused_run.seconds,
        report["resolution_m"].get<double>(), p.Mae(), p.Rmse(), 100 * p.Within(), 100 * p.Completeness(),
        static_cast<long long>(p.points));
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

    // Each pair alone, and the fused DSM's points by the pairs that cover them (bit i: kPairs[i]).
    std::vector<std::uint8_t> covered_by(truth.size(), 0);
    std::vector<std::array<float, 3>> pair_height(truth.size());
    for (std::size_t i = 0; i < kPairs.size(); ++i) {
      const std::string dir = out.File("pair" + PairName(kPairs[i]));
      const BlockRun pair_run = RunBlock(root, block, {kPairs[i]}, dir);
      ASSERT_EQ(pair_run.report["crs"].get<std::string>(), crs);
      const DsmLookup dsm(dir + "/dsm.tif");
      Protocol alone;
      for (std::size_t k = 0; k < truth.size(); ++k) {
        const float h = dsm.At(truth[k].ground.easting_m, truth[k].ground.northing_m);
        pair_height[k][i] = h;
        if (!std::isnan(h)) covered_by[k] |= static_cast<std::uint8_t>(1u << i);
        alone.Add(h, truth[k].height_m);
      }
      std::printf("  views %s alone (%.1f degrees): MAE %.3f m, RMSE %.3f m, completeness %.1f %%\n",
                  PairName(kPairs[i]).c_str(), pair_run.report["pairs"][0]["intersection_deg"].get<double>(),
                  alone.Mae(), alone.Rmse(), 100 * alone.Completeness());
    }
    std::map<std::uint8_t, Protocol> by_cover;
    std::array<Protocol, 3> pair_on_all;
    for (std::size_t k = 0; k < truth.size(); ++k) {
      by_cover[covered_by[k]].Add(fused_height[k], truth[k].height_m);
      if (covered_by[k] != kAllPairs || std::isnan(fused_height[k])) continue;
      for (std::size_t i = 0; i < kPairs.size(); ++i) pair_on_all[i].Add(pair_height[k][i], truth[k].height_m);
    }
    std::printf("  the fused DSM's points by the pairs that cover them:\n");
    for (const auto& [mask, q] : by_cover) {
      std::string name;
      for (std::size_t i = 0; i < kPairs.size(); ++i) {
        if (mask & (1u << i)) name += (name.empty() ? "" : " + ") + PairName(kPairs[i]);
      }
      std::printf("    %-19s %5.1f %% of the points: MAE %.3f m (%.3f m of the total MAE), completeness %.1f %%\n",
                  name.empty() ? "none" : name.c_str(), 100.0 * q.points / p.points, q.Mae(),
                  q.sum_abs / std::max<std::int64_t>(1, p.covered), 100 * q.Completeness());
    }
    const Protocol& all = by_cover[kAllPairs];
    std::printf("  where all three cover: fused MAE %.3f m; views 0-1 / 0-2 / 1-2 alone %.3f / %.3f / %.3f m\n",
                all.Mae(), pair_on_all[0].Mae(), pair_on_all[1].Mae(), pair_on_all[2].Mae());
    // Where every pair sees the ground, the median of three pairs beats the best of them alone (today
    // 0.603 / 0.667 m against 0.724 / 0.801 m for views 0-1, the fore-aft pair).
    EXPECT_GT(all.covered, p.covered / 2);
    for (const Protocol& q : pair_on_all) EXPECT_LT(all.Mae(), q.Mae());
  }
}

}  // namespace
}  // namespace satstereo
