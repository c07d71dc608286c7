// satstereo pairs on a synthetic set: the table, the JSON, IMAGE:RPCFILE, and the errors.

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "satstereo/io/rpc_io.h"
#include "test_support.h"

namespace satstereo {
namespace {

TEST(PairsCli, RanksTheSyntheticViews) {
  test::TempDir dir;
  ASSERT_EQ(
      test::RunCli({"synth", "--out", dir.path(), "--preset", "tiny", "--views", "4", "--seed", "7", "-q"}).exit_code,
      0);
  const std::vector<std::string> images = {dir.File("view_00.ntf"), dir.File("view_01.ntf"), dir.File("view_02.ntf"),
                                           dir.File("view_03.ntf")};
  std::vector<std::string> args = {"pairs"};
  args.insert(args.end(), images.begin(), images.end());
  args.insert(args.end(), {"--max", "2", "--json"});
  const auto r = test::RunCli(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["pairs"].size(), 6u);
  EXPECT_EQ(j["selected"].size(), 2u);
  const nlohmann::json& best = j["pairs"][0];
  EXPECT_EQ(best["rank"], 1);
  EXPECT_TRUE(best["selected"].get<bool>());
  EXPECT_EQ(best["reason"], "kept");
  for (const char* key : {"intersection_deg", "incidence_deg", "baseline_to_along_track_deg", "overlap", "gap_days",
                          "month_difference", "sun_angle_deg", "cost", "cost_terms"}) {
    EXPECT_TRUE(best.contains(key)) << key;
  }
  // The dates and sun angles of the NITF metadata reached the figures.
  EXPECT_TRUE(best["gap_days"].is_number());
  EXPECT_TRUE(best["sun_angle_deg"].is_number());
  EXPECT_EQ(best["dates"][0].get<std::string>().size(), 20u);  // 2015-02-18T15:39:10Z
  // The table names every pair with its status.
  args.pop_back();
  const auto table = test::RunCli(args);
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("kept"), std::string::npos);
  EXPECT_NE(table.out.find("beyond max_pairs (2)"), std::string::npos);

  // An image without RPC: exit 4 naming it; with an external RPC file (IMAGE:RPCFILE) it works.
  const std::string bare = dir.File("gt/dsm.tif");
  const auto missing = test::RunCli({"pairs", images[0], bare, "-q"});
  EXPECT_EQ(missing.exit_code, 4) << missing.err;
  EXPECT_NE(missing.err.find("dsm.tif"), std::string::npos) << missing.err;
  WriteRpcText(dir.File("view_01_rpc.txt"), ReadImageRpc(images[1]));
  const auto external =
      test::RunCli({"pairs", images[0], dir.File("view_01.ntf") + ":" + dir.File("view_01_rpc.txt"), "--json", "-q"});
  ASSERT_EQ(external.exit_code, 0) << external.err;
  EXPECT_EQ(nlohmann::json::parse(external.out)["pairs"].size(), 1u);
  // One image is a usage error; a missing file an I/O one.
  EXPECT_EQ(test::RunCli({"pairs", images[0]}).exit_code, 2);
  EXPECT_EQ(test::RunCli({"pairs", images[0], dir.File("nope.ntf")}).exit_code, 8);
}

}  // namespace
}  // namespace satstereo
