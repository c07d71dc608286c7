// The reproductions of a hostile probe of the CLI (issue 38), each with the exit code the README's
// table gives: plans and configurations refused as fully as `dsm` refuses them, standard output that
// cannot be written, worker shares, folders where files belong.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "satstereo/core/calendar.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/io/rpc_io.h"
#include "satstereo/rpc/rpc_model.h"
#include "test_support.h"

namespace satstereo {
namespace {

namespace fs = std::filesystem;

class ProbeCli : public test::TinyCitySuite {
 protected:
  static void SetUpTestSuite() {
    TinyCitySuite::SetUpTestSuite();
    std::ofstream(CityFile("cfg.json")) << R"({"tile_size_px": 96, "fusion": {"tile_cells": 64},
                                              "height_range": [-30, 30]})";
  }
  static std::vector<std::string> Images(std::vector<std::string> args) {
    for (int v = 0; v < 3; ++v) args.push_back(CityFile("view_0" + std::to_string(v) + ".ntf"));
    return args;
  }
  // A plan of the tiny city in `dir`/run.
  static std::string Plan(const test::TempDir& dir) {
    const std::string run = dir.File("run");
    const auto r = test::RunCli(Images({"plan", "--out", run, "--config", CityFile("cfg.json"), "-q"}));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return run;
  }
  static void EditPlan(const std::string& run, const std::function<void(nlohmann::json&)>& edit) {
    const fs::path path = fs::path(run) / "plan.json";
    nlohmann::json plan = nlohmann::json::parse(std::ifstream(path));
    edit(plan);
    std::ofstream(path) << plan.dump();
  }
};

// Exit code and a piece of stderr.
::testing::AssertionResult Exits(const test::CommandResult& r, int code, const std::string& says) {
  if (r.exit_code != code || r.err.find(says) == std::string::npos) {
    return ::testing::AssertionFailure() << "exit " << r.exit_code << " (expected " << code << ", \"" << says
                                         << "\"): " << r.err;
  }
  return ::testing::AssertionSuccess();
}

TEST_F(ProbeCli, AMalformedPlanIsRefusedByEveryStageBeforeAnyWork) {
  test::TempDir dir;
  const std::string base = Plan(dir);
  struct Edit {
    const char* what;
    std::function<void(nlohmann::json&)> edit;
    const char* says;
  };
  const std::vector<Edit> edits = {
      // col0 + width wrapped in 32 bits and passed the bound check: fuse aborted (SIGABRT).
      {"a fusion tile past the grid",
       [](nlohmann::json& p) {
         p["fusion_tiles"][0]["cells"] = {2147483647, 0, 10, 10};
       },
       "fusion tile 0 is malformed"},
      {"two jobs of one name", [](nlohmann::json& p) { p["jobs"][1]["name"] = p["jobs"][0]["name"]; },
       "two jobs are named"},
      {"a fusion tile twice",
       [](nlohmann::json& p) {
         nlohmann::json copy = p["fusion_tiles"][0];
         copy["id"] = 1;
         p["fusion_tiles"][1] = copy;
       },
       "two fusion tiles are named"},
      {"overlapping fusion tiles",
       [](nlohmann::json& p) { p["fusion_tiles"][1]["cells"] = p["fusion_tiles"][0]["cells"]; }, "overlap"},
      {"a job's job listed twice",
       [](nlohmann::json& p) {
         p["fusion_tiles"][0]["jobs"] = {0, 0};
       },
       "fusion tile 0 is malformed"},
      {"pair 99", [](nlohmann::json& p) { p["jobs"][0]["pair"] = 99; }, "job 0 is malformed"},
      {"pair -1", [](nlohmann::json& p) { p["jobs"][0]["pair"] = -1; }, "job 0 is malformed"},
      {"images [0, 0]",
       [](nlohmann::json& p) {
         p["jobs"][0]["images"] = {0, 0};
       },
       "job 0 is malformed"},
      {"images not the pair's",
       [](nlohmann::json& p) {
         const int a = p["jobs"][0]["images"][0], b = p["jobs"][0]["images"][1];
         p["jobs"][0]["images"] = {a, 3 - a - b};
       },
       "job 0 is malformed"},
      // Every job failed and `run` exited 0.
      {"P1 above P2", [](nlohmann::json& p) { p["config"]["matching"]["p1"] = 300; }, "P1 <= P2"},
      {"absurd heights",
       [](nlohmann::json& p) {
         p["config"]["height_range"] = {-1e308, 1e308};
       },
       "height_range must be in [-12000, 12000]"},
  };
  for (const Edit& e : edits) {
    SCOPED_TRACE(e.what);
    test::TempDir copy;
    const std::string run = copy.File("run");
    fs::copy(base, run, fs::copy_options::recursive);
    EditPlan(run, e.edit);
    EXPECT_TRUE(Exits(test::RunCli({"run", run, "-q"}), 3, e.says));
    EXPECT_TRUE(Exits(test::RunCli({"fuse", run, "--threads", "1", "-q"}), 3, e.says));
    EXPECT_TRUE(Exits(test::RunCli({"finish", run, "-q"}), 3, e.says));
    EXPECT_FALSE(fs::exists(fs::path(run) / "dsm.tif"));
  }
}

TEST_F(ProbeCli, AConfigurationDsmRefusesIsRefusedByPlanToo) {
  test::TempDir dir;
  std::ofstream(dir.File("huge.json")) << R"({"height_range": [-1e308, 1e308]})";
  const auto plan = test::RunCli(Images({"plan", "--out", dir.File("run"), "--config", dir.File("huge.json"), "-q"}));
  EXPECT_TRUE(Exits(plan, 3, "height_range must be in [-12000, 12000]"));
  const auto dsm = test::RunCli(Images({"dsm", "--out", dir.File("whole"), "--config", dir.File("huge.json"), "-q"}));
  EXPECT_TRUE(Exits(dsm, 3, "height_range must be in [-12000, 12000]"));
  EXPECT_FALSE(fs::exists(dir.File("run"))) << "plan left a folder";
}

TEST_F(ProbeCli, FinishRefusesARunWithoutAFinishedJobAsDsmDoes) {
  test::TempDir dir;
  const std::string run = Plan(dir);
  // Nothing run yet: no point, nothing to finish (it wrote an empty DSM and exited 0).
  EXPECT_TRUE(Exits(test::RunCli({"finish", run, "--allow-missing", "-q"}), 3, "no job has finished"));
  EXPECT_FALSE(fs::exists(fs::path(run) / "dsm.tif"));
}

TEST_F(ProbeCli, ATruncatedPlanIsAnIoErrorForEveryStageAndForResume) {
  test::TempDir dir;
  const std::string run = Plan(dir);
  const fs::path plan = fs::path(run) / "plan.json";
  test::CopyTruncated(plan.string(), dir.File("cut.json"), 0.5);
  fs::copy_file(dir.File("cut.json"), plan, fs::copy_options::overwrite_existing);
  for (const char* stage : {"run", "fuse", "finish"}) {
    EXPECT_TRUE(Exits(test::RunCli({stage, run, "-q"}), 8, "truncated or not JSON")) << stage;
  }
  const auto resume = test::RunCli(Images({"dsm", "--out", run, "--config", CityFile("cfg.json"), "--resume", "-q"}));
  EXPECT_TRUE(Exits(resume, 8, "truncated or not JSON"));
}

TEST_F(ProbeCli, AFolderWhereThePlanBelongsIsAnIoError) {
  test::TempDir dir;
  fs::create_directories(dir.File("run/plan.json"));
  EXPECT_TRUE(Exits(test::RunCli({"run", dir.File("run")}), 8, "is a folder, not a file"));
}

TEST_F(ProbeCli, AWorkerShareOfNoWorkersIsAUsageError) {
  test::TempDir dir;
  const std::string run = Plan(dir);
  for (const char* stage : {"run", "fuse"}) {
    SCOPED_TRACE(stage);
    EXPECT_TRUE(Exits(test::RunCli({stage, run, "--index", "0", "--count", "0"}), 2, "--count"));
    EXPECT_TRUE(Exits(test::RunCli({stage, run, "--index", "0", "--count", "-1"}), 2, "--count"));
    EXPECT_TRUE(Exits(test::RunCli({stage, run, "--index", "-1", "--count", "2"}), 2, "--index"));
    EXPECT_TRUE(Exits(test::RunCli({stage, run, "--index", "2", "--count", "2"}), 2, "must be below --count 2"));
  }
  EXPECT_TRUE(fs::is_empty(fs::path(run) / "jobs")) << "a refused share ran jobs";
}

TEST_F(ProbeCli, AStandardOutputThatCannotBeWrittenIsAnIoError) {
  // /dev/full takes the bytes and fails every write with ENOSPC: the commands exited 0.
  const std::string points = "-81.6557 30.3322 10\n";
  const auto full = [&](const std::string& args, const std::string& input = "") {
    const std::string command = test::CliPath() + " " + args + " > /dev/full 2>/dev/null" +
                                (input.empty() ? "" : " <<'EOF'\n" + input + "EOF\n");
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  };
  EXPECT_EQ(full("rpc project " + CityFile("view_00.ntf") + " -", points), 8);
  EXPECT_EQ(full("config"), 8);
  EXPECT_EQ(full("info --json " + CityFile("view_00.ntf")), 8);
  EXPECT_EQ(full("eval dsm --json --dsm " + CityFile("gt/dsm.tif") + " --gt " + CityFile("gt/dsm.tif")), 8);
}

TEST_F(ProbeCli, NoOutputReplacesAnInputWhateverItsName) {
  test::TempDir dir;
  // rectify D/left.tif D/right.tif --out D: the images' own names in the output folder.
  fs::create_directories(dir.File("D"));
  fs::copy_file(CityFile("view_00.ntf"), dir.File("D/left.tif"));
  fs::copy_file(CityFile("view_01.ntf"), dir.File("D/right.tif"));
  const std::string left_bytes = test::FileBytes(dir.File("D/left.tif"));
  const auto rectify = test::RunCli({"rectify", dir.File("D/left.tif"), dir.File("D/right.tif"), "--window", "40", "40",
                                     "120", "120", "--height-range", "-30", "30", "--out", dir.File("D"), "-q"});
  EXPECT_TRUE(Exits(rectify, 3, "is the input"));
  EXPECT_EQ(test::FileBytes(dir.File("D/left.tif")), left_bytes);
  // A rectified pair to match.
  const auto r = test::RunCli({"rectify", CityFile("view_00.ntf"), CityFile("view_01.ntf"), "--window", "40", "40",
                               "120", "120", "--height-range", "-30", "30", "--out", dir.File("R"), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string L = dir.File("R/left.tif"), R = dir.File("R/right.tif");
  const std::string before = test::FileBytes(L);
  const std::vector<std::string> match = {"match", L, R, "--disparity-range", "-16", "15", "-q"};
  const auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = match;
    args.insert(args.end(), extra.begin(), extra.end());
    return test::RunCli(args);
  };
  EXPECT_TRUE(Exits(with({"--out", L}), 3, "is the input"));
  fs::create_symlink(L, dir.File("alias.tif"));  // the input under another name
  EXPECT_TRUE(Exits(with({"--out", dir.File("alias.tif")}), 3, "is the input"));
  EXPECT_TRUE(Exits(with({"--out", dir.File("d.tif"), "--right-out", dir.File("d.tif")}), 3, "are one file"));
  EXPECT_TRUE(Exits(with({"--out", dir.File("d.tif"), "--right-out", dir.File("R/../d.tif")}), 3, "are one file"));
  EXPECT_EQ(test::FileBytes(L), before);
  EXPECT_FALSE(fs::exists(dir.File("d.tif")));
  // An output that is a symlink to a file that is no input: the target is written, the link stays.
  std::ofstream(dir.File("target.tif")) << "old";
  fs::create_symlink(dir.File("target.tif"), dir.File("link.tif"));
  const auto linked = with({"--out", dir.File("link.tif")});
  ASSERT_EQ(linked.exit_code, 0) << linked.err;
  EXPECT_TRUE(fs::is_symlink(dir.File("link.tif")));
  EXPECT_GT(fs::file_size(dir.File("target.tif")), 1000u);
}

TEST_F(ProbeCli, OverwriteNeverRemovesWhatTheRunReads) {
  test::TempDir dir;
  // The user's DEM and labels under the names of run outputs, in the output folder.
  fs::create_directories(dir.File("D"));
  fs::copy_file(CityFile("gt/dsm.tif"), dir.File("D/dsm.tif"));
  const std::string dem = test::FileBytes(dir.File("D/dsm.tif"));
  const auto d =
      test::RunCli(Images({"dsm", "--out", dir.File("D"), "--dem", dir.File("D/dsm.tif"), "--overwrite", "-q"}));
  EXPECT_TRUE(Exits(d, 3, "is the input"));
  EXPECT_EQ(test::FileBytes(dir.File("D/dsm.tif")), dem) << "the DEM was removed or replaced";
  fs::create_directories(dir.File("E"));
  fs::copy_file(CityFile("view_00_labels.tif"), dir.File("E/labels.tif"));
  std::vector<std::string> args = Images({"plan", "--out", dir.File("E"), "--overwrite", "-q"});
  args.push_back("--labels");
  args.push_back(dir.File("E/labels.tif"));
  args.push_back(CityFile("view_01_labels.tif"));
  args.push_back(CityFile("view_02_labels.tif"));
  EXPECT_TRUE(Exits(test::RunCli(args), 3, "is the input"));
  EXPECT_TRUE(fs::exists(dir.File("E/labels.tif")));
  // An input inside jobs/, which --overwrite removes whole.
  fs::create_directories(dir.File("F/jobs"));
  fs::copy_file(CityFile("gt/dsm.tif"), dir.File("F/jobs/dem.tif"));
  const auto f =
      test::RunCli(Images({"dsm", "--out", dir.File("F"), "--dem", dir.File("F/jobs/dem.tif"), "--overwrite", "-q"}));
  EXPECT_TRUE(Exits(f, 3, "inside the run's jobs folder"));
  EXPECT_TRUE(fs::exists(dir.File("F/jobs/dem.tif")));
}

TEST_F(ProbeCli, AnImageIsAnRpcFileToo) {
  // The README: any format of the io module is read as an RPC file, an image's RPC domain among them
  // (exit 4 "RPC key LINE_OFF is missing").
  const auto own = test::RunCli({"rpc", "project", CityFile("view_00.ntf"), "-81.6557", "30.3322", "10"});
  ASSERT_EQ(own.exit_code, 0) << own.err;
  const auto given = test::RunCli(
      {"rpc", "project", CityFile("view_01.ntf"), "--rpc", CityFile("view_00.ntf"), "-81.6557", "30.3322", "10"});
  ASSERT_EQ(given.exit_code, 0) << given.err;
  EXPECT_EQ(given.out, own.out);
  test::TempDir dir;
  std::vector<std::string> args = {"plan",
                                   "--out",
                                   dir.File("run"),
                                   "--config",
                                   CityFile("cfg.json"),
                                   "-q",
                                   CityFile("view_00.ntf") + ":" + CityFile("view_00.ntf")};
  args.push_back(CityFile("view_01.ntf"));
  args.push_back(CityFile("view_02.ntf"));
  const auto plan = test::RunCli(args);
  EXPECT_EQ(plan.exit_code, 0) << plan.err;
  // An image without an RPC given as the RPC: missing RPC, naming it.
  EXPECT_TRUE(Exits(test::RunCli({"rpc", "project", CityFile("view_00.ntf"), "--rpc", CityFile("gt/dsm.tif"),
                                  "-81.6557", "30.3322", "10"}),
                    4, "dsm.tif: the image has no RPC"));
}

TEST_F(ProbeCli, AFitOverOneHeightIsRefused) {
  // One height leaves the 3x4 projection's height column undetermined: exit 0 with RMS 0.
  EXPECT_TRUE(Exits(test::RunCli({"rpc", "fit", CityFile("view_00.ntf"), "--height-range", "10", "10"}), 3,
                    "a fit needs HMIN < HMAX"));
  EXPECT_EQ(test::RunCli({"rpc", "fit", CityFile("view_00.ntf"), "--height-range", "0", "10"}).exit_code, 0);
}

TEST_F(ProbeCli, DamagedWorkIsDoneAgainNotReused) {
  // A points.bin or a fused tile one byte short was "reused" for ever, and every later fuse or
  // finish failed with exit 8.
  test::TempDir dir;
  const std::string run = Plan(dir);
  for (const char* stage : {"run", "fuse", "finish"}) ASSERT_EQ(test::RunCli({stage, run, "-q"}).exit_code, 0) << stage;
  const std::string dsm = test::FileBytes(run + "/dsm.tif");
  const nlohmann::json plan = nlohmann::json::parse(std::ifstream(fs::path(run) / "plan.json"));
  const fs::path points = fs::path(run) / "jobs" / plan["jobs"][0]["name"].get<std::string>() / "points.bin";
  const fs::path tile = fs::path(run) / "fused" / (plan["fusion_tiles"][1]["name"].get<std::string>() + ".tile");
  ASSERT_TRUE(fs::exists(points) && fs::exists(tile));
  fs::resize_file(points, fs::file_size(points) - 1);
  fs::resize_file(tile, fs::file_size(tile) - 1);
  const auto again = test::RunCli({"run", run, "--json", "-q"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(again.out)["done"], 1) << again.out;
  const auto fuse = test::RunCli({"fuse", run, "--json", "-q"});
  ASSERT_EQ(fuse.exit_code, 0) << fuse.err;
  EXPECT_GE(nlohmann::json::parse(fuse.out)["fused"].get<int>(), 1) << fuse.out;
  ASSERT_EQ(test::RunCli({"finish", run, "-q"}).exit_code, 0);
  EXPECT_TRUE(test::FileBytes(run + "/dsm.tif") == dsm) << "the mended run's DSM differs";
}

TEST_F(ProbeCli, PlanRefusesWhatEveryJobOrTheFinishWouldRefuse) {
  test::TempDir dir;
  // A Float32 image and Float32 labels: every job failed.
  ASSERT_EQ(test::RunProgram("/usr/bin/gdal_translate",
                             {"-q", "-ot", "Float32", CityFile("view_00.ntf"), dir.File("float.tif")})
                .exit_code,
            0);
  ASSERT_EQ(test::RunProgram("/usr/bin/gdal_translate",
                             {"-q", "-ot", "Float32", CityFile("view_00_labels.tif"), dir.File("float_labels.tif")})
                .exit_code,
            0);
  const std::string cfg = CityFile("cfg.json");
  EXPECT_TRUE(Exits(test::RunCli({"plan", dir.File("float.tif"), CityFile("view_01.ntf"), CityFile("view_02.ntf"),
                                  "--out", dir.File("a"), "--config", cfg, "-q"}),
                    3, "band 1 is Float32"));
  EXPECT_TRUE(Exits(test::RunCli(Images({"plan", "--out", dir.File("b"), "--config", cfg, "-q", "--labels",
                                         dir.File("float_labels.tif"), CityFile("view_01_labels.tif"),
                                         CityFile("view_02_labels.tif"), "--"})),
                    3, "not UInt8"));
  // A vertical datum that is no grid, or a truncated one: only finish failed, after the work (and a
  // truncated grid gave 6).
  std::ofstream(dir.File("notgrid.gtx")) << "not a grid\n";
  EXPECT_TRUE(Exits(test::RunCli(Images({"plan", "--out", dir.File("c"), "--config", cfg, "-q", "--vertical-datum",
                                         dir.File("notgrid.gtx")})),
                    8, "notgrid.gtx"));
  const std::string egm96 = "/usr/share/proj/egm96_15.gtx";
  if (fs::exists(egm96)) {
    test::CopyTruncated(egm96, dir.File("cut.gtx"), 0.25);
    EXPECT_TRUE(Exits(test::RunCli(Images({"plan", "--out", dir.File("d"), "--config", cfg, "-q", "--vertical-datum",
                                           dir.File("cut.gtx")})),
                      8, "truncated or corrupt"));
  }
  for (const char* folder : {"a", "b", "c", "d"}) EXPECT_FALSE(fs::exists(dir.File(folder) + "/plan.json")) << folder;
}

TEST_F(ProbeCli, RectifyRefusesLabelsOfAnotherSizeAndAWindowOutsideIsNoOverlap) {
  test::TempDir dir;
  // Labels of 100 x 100 for a 223 x 221 image: rectify exited 0 (dsm refuses them).
  ASSERT_EQ(test::RunProgram("/usr/bin/gdal_translate",
                             {"-q", "-outsize", "100", "100", CityFile("view_00_labels.tif"), dir.File("small.tif")})
                .exit_code,
            0);
  const std::vector<std::string> rectify = {
      "rectify", CityFile("view_00.ntf"), CityFile("view_01.ntf"), "--height-range", "-30", "30", "-q"};
  const auto run = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = rectify;
    args.insert(args.end(), extra.begin(), extra.end());
    return test::RunCli(args);
  };
  EXPECT_TRUE(
      Exits(run({"--window", "10", "10", "100", "100", "--labels", dir.File("small.tif"), "--out", dir.File("a")}), 3,
            "the label image is 100 x 100, its image"));
  // A window outside the image: 6 as dsm's --roi outside (it gave 3).
  EXPECT_TRUE(Exits(run({"--window", "1000", "1000", "50", "50", "--out", dir.File("b")}), 6, "outside the image"));
  EXPECT_TRUE(Exits(run({"--window", "200", "200", "50", "50", "--out", dir.File("c")}), 3, "not inside the image"));
  std::vector<std::string> dsm = Images({"dsm", "--out", dir.File("d"), "--roi", "1000", "1000", "50", "50", "-q"});
  EXPECT_TRUE(Exits(test::RunCli(dsm), 6, "outside the image"));
}

TEST_F(ProbeCli, MessagesStayShortAndSayWhatHappened) {
  test::TempDir dir;
  // A resolution of 1e-300 printed a 300-digit cell count "at 0.000000 m".
  const auto tiny = test::RunCli(Images({"dsm", "--out", dir.File("a"), "--resolution", "1e-300", "-q"}));
  EXPECT_TRUE(Exits(tiny, 3, "at least 0.01 m, got 1e-300"));
  EXPECT_LT(tiny.err.size(), 200u) << tiny.err;
  // A 10 MB unknown key was echoed whole into stderr.
  {
    std::ofstream config(dir.File("long.json"));
    config << "{\"" << std::string(10 << 20, 'k') << "\": 1}";
  }
  const auto long_key = test::RunCli(Images({"plan", "--out", dir.File("b"), "--config", dir.File("long.json"), "-q"}));
  EXPECT_TRUE(Exits(long_key, 3, "unknown key"));
  EXPECT_LT(long_key.err.size(), 400u);
  EXPECT_NE(long_key.err.find("(10485760 bytes)"), std::string::npos) << long_key.err.substr(0, 400);
  // A key given twice in a configuration: which one holds cannot be told.
  std::ofstream(dir.File("twice.json")) << R"({"tile_size_px": 96, "tile_size_px": 128})";
  EXPECT_TRUE(Exits(test::RunCli(Images({"plan", "--out", dir.File("c"), "--config", dir.File("twice.json"), "-q"})), 3,
                    "\"tile_size_px\" is given twice"));
  // -q: more threads than the cap, or than TBB's workers, is no warning (TBB printed one).
  const auto quiet =
      test::RunCli(Images({"dsm", "--out", dir.File("d"), "--config", CityFile("cfg.json"), "--threads", "200", "-q"}));
  EXPECT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.err, "");
}

TEST_F(ProbeCli, SigtermIsReportedAsSigterm) {
  // It was "cancelled by the progress callback".
  test::TempDir dir;
  const std::string run = Plan(dir);
  const std::string command =
      "cd " + dir.path() + " && (" + test::CliPath() + " run " + run +
      " --threads 1 2> err.txt & pid=$!; while [ -z \"$(ls " + run +
      "/jobs | grep -v '^[.]')\" ]; do sleep 0.01; done; kill -TERM $pid; wait $pid; echo $? > rc.txt)";
  ASSERT_EQ(std::system(command.c_str()), 0);
  EXPECT_EQ(test::FileBytes(dir.File("rc.txt")), "10\n");
  const std::string err = test::FileBytes(dir.File("err.txt"));
  EXPECT_NE(err.find("satstereo: error (cancelled): interrupted by SIGTERM"), std::string::npos) << err;
}

TEST_F(ProbeCli, TheRemainingExitCodesAreTheReadmesTable) {
  test::TempDir dir;
  // dsm without --out: a usage error (it gave 3).
  const auto no_out = test::RunCli({"dsm", CityFile("view_00.ntf"), CityFile("view_01.ntf"), "-q"});
  EXPECT_TRUE(Exits(no_out, 2, "--out"));
  // A UTM zone of the other hemisphere is outside its area of use (the README's rule; it was accepted).
  EXPECT_TRUE(Exits(
      test::RunCli(Images({"plan", "--out", dir.File("a"), "--config", CityFile("cfg.json"), "--epsg", "32717", "-q"})),
      3, "southern hemisphere (use EPSG:32617)"));
  EXPECT_EQ(
      test::RunCli(Images({"plan", "--out", dir.File("b"), "--config", CityFile("cfg.json"), "--epsg", "32617", "-q"}))
          .exit_code,
      0);
}

TEST_F(ProbeCli, DeletingTheLockFileDoesNotLetAnotherRunRemoveTheWorkersFolder) {
  test::TempDir dir;
  const std::string run = Plan(dir);
  const int worker = test::SpawnCli({"run", run, "--threads", "1", "-q"});
  for (int i = 0; i < 6000 && fs::is_empty(fs::path(run) / "jobs"); ++i) ::usleep(10000);
  fs::remove(fs::path(run) / ".satstereo.lock");
  const auto dsm = test::RunCli(Images({"dsm", "--out", run, "--config", CityFile("cfg.json"), "--overwrite", "-q"}));
  EXPECT_TRUE(Exits(dsm, 3, "the run folder is in use"));
  EXPECT_TRUE(fs::exists(fs::path(run) / "plan.json")) << "dsm --overwrite removed the worker's run";
  EXPECT_EQ(test::WaitCli(worker), 0);
}

TEST_F(ProbeCli, AResumedRunOnAChangedRpcGivesTheBytesOfAFreshRun) {
  // After an RPC changed, dsm --resume ran that view's jobs in the old plan (its AOI and heights) or
  // refused "another plan". Now it plans again and reuses the jobs left as they were.
  test::TempDir dir;
  const std::string rpc_file = dir.File("view_01.rpc");
  RpcModel rpc = ReadImageRpc(CityFile("view_01.ntf"));
  WriteRpcText(rpc_file, rpc);
  const std::vector<std::string> images = {CityFile("view_00.ntf"), CityFile("view_01.ntf") + ":" + rpc_file,
                                           CityFile("view_02.ntf")};
  const auto dsm = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> args = {"dsm"};
    args.insert(args.end(), images.begin(), images.end());
    args.insert(args.end(), {"--out", out, "--config", CityFile("cfg.json"), "--json", "-q"});
    args.insert(args.end(), extra.begin(), extra.end());
    return test::RunCli(args);
  };
  const std::string resumed = dir.File("resumed");
  ASSERT_EQ(dsm(resumed, {}).exit_code, 0);
  // The RPC moves by 1e-6 degrees (about 10 cm on the ground).
  rpc.lat_off += 1e-6;
  WriteRpcText(rpc_file, rpc);
  const auto again = dsm(resumed, {"--resume"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto fresh = dsm(dir.File("fresh"), {});
  ASSERT_EQ(fresh.exit_code, 0) << fresh.err;
  const nlohmann::json report = nlohmann::json::parse(again.out);
  int reused = 0, redone = 0;
  for (const auto& t : report["tiles"]) {
    reused += t["status"] == "skipped";
    redone += t["status"] == "done";
  }
  EXPECT_GT(reused, 0) << "no job was reused";
  EXPECT_GT(redone, 0) << "no job was run again";
  for (const char* f :
       {"dsm.tif", "count.tif", "spread.tif", "ortho.tif", "cloud.ply", "cloud.las", "preview.png", "plan.json"}) {
    const std::string a = test::RunOutputBytes(resumed + "/" + f), b = test::RunOutputBytes(dir.File("fresh/") + f);
    if (std::string(f) == "plan.json") {
      // The plans agree but for their provenance, timings and the folder named in them.
      nlohmann::json pa = nlohmann::json::parse(a), pb = nlohmann::json::parse(b);
      for (nlohmann::json* p : {&pa, &pb}) {
        for (const char* key : {"created", "seconds", "peak_rss_mb"}) p->erase(key);
      }
      EXPECT_EQ(pa, pb) << "the resumed run's plan is not the fresh one's";
      continue;
    }
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << ": the resumed run's differs from the fresh run's";
  }
  // Only this plan's work is left in the folder.
  const nlohmann::json plan = nlohmann::json::parse(std::ifstream(resumed + "/plan.json"));
  std::size_t folders = 0;
  for (const auto& e : fs::directory_iterator(resumed + "/jobs"))
    folders += !e.path().filename().string().starts_with('.');
  EXPECT_EQ(folders, plan["jobs"].size());
}

TEST_F(ProbeCli, TheLabelLegendHoldsTheCodesTheMosaicHolds) {
  // QGIS listed 256 legend entries for a labels.tif of 7 codes: labels.qml (its default style) lists
  // the codes present, named; the aux.xml names only them.
  test::TempDir dir;
  std::vector<std::string> args = Images({"dsm", "--out", dir.File("run"), "--config", CityFile("cfg.json"), "-q"});
  args.push_back("--labels");
  for (int v = 0; v < 3; ++v) args.push_back(CityFile("view_0" + std::to_string(v) + "_labels.tif"));
  const auto r = test::RunCli(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const RasterDataset labels(dir.File("run/labels.tif"));
  const Image<std::uint8_t> codes = labels.Read<std::uint8_t>(1, {0, 0, labels.width(), labels.height()});
  std::set<int> present;
  for (int y = 0; y < codes.height(); ++y) {
    for (int x = 0; x < codes.width(); ++x) {
      if (codes(x, y) != 0) present.insert(codes(x, y));
    }
  }
  ASSERT_GE(present.size(), 3u);
  const std::string qml = test::FileBytes(dir.File("run/labels.qml"));
  std::set<int> listed;
  const std::regex entry(R"re(<paletteEntry value="(\d+)" color="#[0-9a-f]{6}" alpha="255" label="([^"]+)"/>)re");
  for (auto it = std::sregex_iterator(qml.begin(), qml.end(), entry); it != std::sregex_iterator(); ++it) {
    listed.insert(std::stoi((*it)[1]));
    if (std::stoi((*it)[1]) == 6) {
      EXPECT_EQ((*it)[2], "building");
    }
  }
  EXPECT_EQ(listed, present) << qml;
  EXPECT_NE(qml.find("<rasterrenderer type=\"paletted\" band=\"1\""), std::string::npos);
  const std::string aux = test::FileBytes(dir.File("run/labels.tif.aux.xml"));
  EXPECT_NE(aux.find("<Category>building</Category>"), std::string::npos) << aux;
  EXPECT_EQ(aux.find("<Category>unlabeled</Category>"), std::string::npos) << "a code the mosaic lacks is named";
}

TEST_F(ProbeCli, ARunsLasHoldsItsPointsTimesFieldsAndHeightDatum) {
  test::TempDir dir;
  const auto r = test::RunCli(Images({"dsm", "--out", dir.File("run"), "--config", CityFile("cfg.json"), "-q"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string las = test::FileBytes(dir.File("run/cloud.las"));
  const nlohmann::json plan = nlohmann::json::parse(std::ifstream(dir.File("run/plan.json")));
  const auto at = [&](std::size_t offset, auto value) {
    std::memcpy(&value, las.data() + offset, sizeof(value));
    return value;
  };
  EXPECT_EQ(at(6, std::uint16_t{}), 1 + 16);  // adjusted standard GPS time, WKT
  const auto length = at(105, std::uint16_t{});
  EXPECT_EQ(length, 38);  // confidence and residual as extra bytes
  EXPECT_NE(las.find("WGS 84 ellipsoidal height"), std::string::npos) << "a 2-D CRS for ellipsoidal heights";
  const auto offset = at(96, std::uint32_t{});
  const auto count = at(247, std::uint64_t{});
  ASSERT_GT(count, 100u);
  std::set<int> pairs;
  for (std::uint64_t i = 0; i < count; i += count / 50) {
    const std::size_t p = offset + i * length;
    const int pair = at(p + 20, std::uint16_t{});
    const std::string date = plan["pairs"][pair]["dates"][0];
    EXPECT_DOUBLE_EQ(at(p + 22, double{}), AdjustedStandardGpsTime(*DaysOfIsoDateTime(date))) << "point " << i;
    const float confidence = at(p + 30, float{});
    EXPECT_TRUE(confidence >= 0 && confidence <= 1) << confidence;
    pairs.insert(pair);
  }
  EXPECT_GT(pairs.size(), 1u);
}

}  // namespace
}  // namespace satstereo
