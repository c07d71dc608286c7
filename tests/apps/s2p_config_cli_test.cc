// An s2p user's own configuration run as it is (`satstereo dsm --s2p-config`), on the Pléiades pair
// s2p ships (../shared/data/s2p_pleiades/input_pair/config.json): the same bytes as the equivalent
// --roi run, and the DSM of the equivalent --aoi run.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_support.h"

namespace satstereo {
namespace {

namespace fs = std::filesystem;

nlohmann::json Report(const std::string& run) {
  return nlohmann::json::parse(std::ifstream(fs::path(run) / "report.json"));
}

TEST(S2pConfigCli, RunsS2psPleiadesConfigAsTheEquivalentRoiAndAoiRuns) {
  SATSTEREO_DATA_OR_SKIP(config, "s2p_pleiades/input_pair/config.json");
  const std::string data = fs::path(config).parent_path().string();
  test::TempDir dir;
  // out_dir points into the (read-only) data folder: --out replaces it.
  const auto s2p = test::RunCli({"dsm", "--s2p-config", config, "--out", dir.File("s2p")});
  ASSERT_EQ(s2p.exit_code, 0) << s2p.err;
  EXPECT_NE(s2p.err.find("s2p's own settings, not used by satstereo: 3d_filtering_n"), std::string::npos) << s2p.err;

  // Given as satstereo's own configuration, it is refused with the option that reads it.
  const auto as_ours = test::RunCli({"dsm", "--config", config, "--out", dir.File("ours"), "-q"});
  EXPECT_EQ(as_ours.exit_code, 3);
  EXPECT_NE(as_ours.err.find("this is s2p's configuration format"), std::string::npos) << as_ours.err;
  EXPECT_NE(as_ours.err.find("--s2p-config " + config), std::string::npos) << as_ours.err;
  EXPECT_FALSE(fs::exists(dir.File("ours")));

  // The same run by satstereo's own options: s2p's roi, dsm_resolution and tile_size.
  std::ofstream(dir.File("tiles.json")) << R"({"tile_size_px": 300})";
  const std::vector<std::string> images = {data + "/img_01.tif", data + "/img_02.tif"};
  std::vector<std::string> roi_run = {"dsm",          images[0],       images[1],  "--roi",
                                      "150",          "150",           "700",      "700",
                                      "--resolution", "0.5",           "--config", dir.File("tiles.json"),
                                      "--out",        dir.File("roi"), "-q"};
  const auto roi = test::RunCli(roi_run);
  ASSERT_EQ(roi.exit_code, 0) << roi.err;
  for (const char* f : {"dsm.tif", "count.tif", "ortho.tif", "cloud.ply"}) {
    EXPECT_TRUE(test::FileBytes(dir.File(std::string("s2p/") + f)) ==
                test::FileBytes(dir.File(std::string("roi/") + f)))
        << f;
  }

  // The equivalent --aoi run: the AOI the ROI became. Its grid is the same; its heights differ only by
  // the scene's height range, which SIFT measures over the first footprint (the ROI's at the RPCs'
  // heights, the AOI itself here): 2 cm median, 12 cm RMS.
  const nlohmann::json report = Report(dir.File("s2p"));
  std::vector<std::string> aoi_run = {"dsm", images[0], images[1], "--aoi"};
  for (const auto& v : report["aoi_lonlat"]) {
    std::ostringstream text;
    text.precision(17);
    text << v.get<double>();
    aoi_run.push_back(text.str());
  }
  aoi_run.insert(aoi_run.end(),
                 {"--resolution", "0.5", "--config", dir.File("tiles.json"), "--out", dir.File("aoi"), "-q"});
  const auto aoi = test::RunCli(aoi_run);
  ASSERT_EQ(aoi.exit_code, 0) << aoi.err;
  EXPECT_EQ(Report(dir.File("aoi"))["grid"], report["grid"]);
  const auto eval = test::RunCli({"eval", "dsm", "--dsm", dir.File("s2p/dsm.tif"), "--gt", dir.File("aoi/dsm.tif"),
                                  "--no-register", "--json", "-q"});
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  const nlohmann::json m = nlohmann::json::parse(eval.out);
  std::printf("s2p config against the equivalent --aoi run: median |dZ| %.3f m, RMSE %.3f m, completeness %.4f\n",
              m["median_abs_dz_m"].get<double>(), m["rmse_m"].get<double>(), m["completeness"].get<double>());
  EXPECT_LT(m["median_abs_dz_m"].get<double>(), 0.05);
  EXPECT_LT(m["rmse_m"].get<double>(), 0.25);
  EXPECT_GT(m["completeness"].get<double>(), 0.99);
  EXPECT_NEAR(Report(dir.File("aoi"))["fusion"]["completeness"].get<double>(),
              report["fusion"]["completeness"].get<double>(), 0.002);
}

}  // namespace
}  // namespace satstereo
