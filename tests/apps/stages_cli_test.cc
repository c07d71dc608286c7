// The stage verbs as engines run them, with real processes: workers killed with SIGKILL at many
// moments and run again, two workers on one job at once, a plan of another format version, fusion
// refusing unfinished jobs, and GNU Parallel with two workers (locally and in its --sshlogin form) —
// each time the bytes of `satstereo dsm`.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <thread>

#include "satstereo/core/version.h"
#include "test_support.h"

namespace satstereo {
namespace {

namespace fs = std::filesystem;

// A run output's bytes, a LAS file's creation date aside (test::RunOutputBytes).
std::string Bytes(const fs::path& path) { return test::RunOutputBytes(path.string()); }

// Entries of `dir` whose name holds ".tmp-" (the temporaries of jobs and fused tiles).
std::vector<std::string> Temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().filename().string().find(".tmp-") != std::string::npos) found.push_back(it->path().string());
  }
  return found;
}

bool HasProgram(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

// Skips the test without `program`, and fails it when CI=true (scripts/bootstrap.sh installs it).
#define RequireOrSkip(program)                                                           \
  do {                                                                                   \
    if (!HasProgram(program)) {                                                          \
      const char* ci = std::getenv("CI");                                                \
      if (ci && std::string(ci) == "true") FAIL() << program << " is not installed";     \
      GTEST_SKIP() << program << " is not installed (scripts/bootstrap.sh installs it)"; \
    }                                                                                    \
  } while (0)

// The CLI under strace, which kills it with SIGKILL at its k-th write(2); its exit status.
int KilledAtWrite(const std::vector<std::string>& args, int k) {
  std::string command =
      "strace -f -qq -o /dev/null -e trace=write -e inject=write:signal=KILL:when=" + std::to_string(k) + " " +
      test::CliPath();
  for (const std::string& a : args) command += " '" + a + "'";
  const int status = std::system((command + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string FirstJob(const std::string& run) {
  return nlohmann::json::parse(std::ifstream(fs::path(run) / "plan.json"))["jobs"][0]["name"];
}

class StagesCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    const auto r =
        test::RunCli({"synth", "--out", dir_->File("data"), "--preset", "tiny", "--views", "3", "--seed", "7", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // Many processing tiles and fusion tiles, so that a kill lands between and inside them.
    std::ofstream(dir_->File("config.json")) << R"({"tile_size_px": 128, "fusion": {"tile_cells": 64}})";
    const auto d = test::RunCli(Images({"dsm", "--out", dir_->File("reference"), "-q"}));
    ASSERT_EQ(d.exit_code, 0) << d.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::vector<std::string> Images(std::vector<std::string> args) {
    for (int v = 0; v < 3; ++v) args.push_back(dir_->File("data/view_0" + std::to_string(v) + ".ntf"));
    args.push_back("--labels");
    for (int v = 0; v < 3; ++v) args.push_back(dir_->File("data/view_0" + std::to_string(v) + "_labels.tif"));
    args.push_back("--config");
    args.push_back(dir_->File("config.json"));
    return args;
  }
  static std::string Plan(const test::TempDir& dir) {
    const std::string run = dir.File("run");
    const auto r = test::RunCli(Images({"plan", "--out", run, "-q"}));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return run;
  }
  static void ExpectReferenceBytes(const std::string& run) {
    for (const char* f : {"dsm.tif", "labels.tif", "count.tif", "spread.tif", "ortho.tif", "labels.tif.aux.xml",
                          "cloud.ply", "cloud.las", "preview.png"}) {
      const std::string a = Bytes(fs::path(dir_->File("reference")) / f);
      EXPECT_FALSE(a.empty()) << f;
      EXPECT_TRUE(a == Bytes(fs::path(run) / f)) << run << ": " << f << " differs from satstereo dsm's";
    }
  }
  static test::TempDir* dir_;
};

test::TempDir* StagesCli::dir_ = nullptr;

TEST_F(StagesCli, WorkersKilledAtAnyMomentAreMendedByARerun) {
  test::TempDir dir;
  const std::string run = Plan(dir);
  // Kills at growing delays: the first runs die early, later ones in the middle of later jobs; a
  // job killed while it runs leaves its temporary folder.
  int left_behind = 0;
  for (const int ms : {30, 120, 300, 600, 900, 1300, 1800}) {
    const int pid = test::SpawnCli({"run", run, "-q", "--threads", "1"});
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    ::kill(pid, SIGKILL);
    test::WaitCli(pid);
    left_behind += !Temporaries(fs::path(run) / "jobs").empty();
  }
  EXPECT_GT(left_behind, 0) << "no kill landed inside a job";
  EXPECT_EQ(test::RunCli({"run", run, "-q"}).exit_code, 0);
  EXPECT_TRUE(Temporaries(fs::path(run) / "jobs").empty());
  // Killed in the middle of writing: strace sends SIGKILL at the K-th write(2) of the process, inside
  // a job's points and status, and inside a fused tile. Not under AddressSanitizer, whose runtime
  // writes to a pipe of its own (probing memory), so that the K-th write lands before any job.
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the K-th write(2) of an AddressSanitizer build is its runtime's";
#endif
  RequireOrSkip("strace");
  for (const int k : {1, 3, 6}) {
    fs::remove_all(fs::path(run) / "jobs" / FirstJob(run));
    EXPECT_EQ(KilledAtWrite({"run", run, "--jobs", "0", "-q", "--threads", "1"}, k), 128 + SIGKILL);
    EXPECT_FALSE(Temporaries(fs::path(run) / "jobs").empty()) << "write " << k;
  }
  EXPECT_EQ(test::RunCli({"run", run, "-q"}).exit_code, 0);
  EXPECT_TRUE(Temporaries(fs::path(run) / "jobs").empty());
  for (const int k : {2, 5, 11, 40}) {
    EXPECT_EQ(KilledAtWrite({"fuse", run, "-q", "--threads", "1"}, k), 128 + SIGKILL);
    EXPECT_FALSE(Temporaries(fs::path(run) / "fused").empty()) << "write " << k;
    std::error_code ec;
    for (fs::directory_iterator it(fs::path(run) / "fused", ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().extension() == ".tile") fs::remove(it->path());  // the next kill hits a tile again
    }
  }
  EXPECT_EQ(test::RunCli({"fuse", run, "-q"}).exit_code, 0);
  EXPECT_TRUE(Temporaries(fs::path(run) / "fused").empty());
  const int finisher = test::SpawnCli({"finish", run, "-q"});
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  ::kill(finisher, SIGKILL);
  test::WaitCli(finisher);
  const auto f = test::RunCli({"finish", run, "-q"});
  ASSERT_EQ(f.exit_code, 0) << f.err;
  ExpectReferenceBytes(run);
  for (const std::string& t : Temporaries(run)) ADD_FAILURE() << "stale temporary " << t;
}

// SIGTERM (what Slurm and batch systems send) stops a worker or a whole run as Ctrl-C does: exit 10,
// no temporary left, the finished jobs kept; the rerun gives the bytes of an uninterrupted run.
// Waits until `dir/jobs` has an entry (the process is in its jobs, its handlers installed: a signal
// before them ends it as the default does), at most a minute.
void WaitForTheFirstJob(const fs::path& dir) {
  for (int i = 0; i < 6000; ++i) {
    std::error_code ec;
    if (fs::exists(dir / "jobs", ec) && !fs::is_empty(dir / "jobs", ec)) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ADD_FAILURE() << dir << ": no job started within a minute";
}

TEST_F(StagesCli, SigtermStopsCleanlyAndTheRerunFinishes) {
  test::TempDir dir;
  const std::string run = Plan(dir);
  const int worker = test::SpawnCli({"run", run, "-q", "--threads", "1"});
  WaitForTheFirstJob(run);
  ::kill(worker, SIGTERM);
  EXPECT_EQ(test::WaitCli(worker), 10);
  for (const std::string& t : Temporaries(run)) ADD_FAILURE() << "left by SIGTERM: " << t;
  const std::string whole = dir.File("whole");
  const int dsm = test::SpawnCli(Images({"dsm", "--out", whole, "-q", "--threads", "1"}));
  WaitForTheFirstJob(whole);
  ::kill(dsm, SIGTERM);
  EXPECT_EQ(test::WaitCli(dsm), 10);
  for (const std::string& t : Temporaries(whole)) ADD_FAILURE() << "left by SIGTERM: " << t;
  EXPECT_FALSE(fs::exists(fs::path(whole) / ".staging") && !fs::is_empty(fs::path(whole) / ".staging"));
  const auto again = test::RunCli(Images({"dsm", "--out", whole, "--resume", "-q"}));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  ExpectReferenceBytes(whole);
  ASSERT_EQ(test::RunCli({"run", run, "-q"}).exit_code, 0);
  ASSERT_EQ(test::RunCli({"fuse", run, "-q"}).exit_code, 0);
  ASSERT_EQ(test::RunCli({"finish", run, "-q"}).exit_code, 0);
  ExpectReferenceBytes(run);
}

TEST_F(StagesCli, TwoWorkersOnOneJobDoNotCorruptIt) {
  test::TempDir dir;
  const std::string run = Plan(dir);
  const nlohmann::json plan = nlohmann::json::parse(std::ifstream(fs::path(run) / "plan.json"));
  const std::string job = plan["jobs"][1]["name"];
  std::string points;
  for (int trial = 0; trial < 8; ++trial) {
    fs::remove_all(fs::path(run) / "jobs" / job);
    const int a = test::SpawnCli({"run", run, "--jobs", "1", "-q"});
    const int b = test::SpawnCli({"run", run, "--jobs", "1", "-q"});
    EXPECT_EQ(test::WaitCli(a), 0) << "trial " << trial;
    EXPECT_EQ(test::WaitCli(b), 0) << "trial " << trial;
    const nlohmann::json status = nlohmann::json::parse(std::ifstream(fs::path(run) / "jobs" / job / "status.json"));
    EXPECT_EQ(status["status"], "done") << "trial " << trial;
    const std::string p = Bytes(fs::path(run) / "jobs" / job / "points.bin");
    if (trial == 0) points = p;
    EXPECT_TRUE(!p.empty() && p == points) << "trial " << trial;
    EXPECT_TRUE(Temporaries(fs::path(run) / "jobs").empty()) << "trial " << trial;
  }
  EXPECT_TRUE(points == Bytes(fs::path(dir_->File("reference")) / "jobs" / job / "points.bin"));
}

TEST_F(StagesCli, TwoRunsOfOneFolderNeverBothWriteIt) {
  // Two `dsm --resume` of one folder, the second started at growing delays: each finishes with every
  // output or is refused (exit 3, the folder in use); never a success with outputs missing.
  int refused = 0;
  for (int trial = 0; trial < 10; ++trial) {
    test::TempDir dir;
    const std::string out = dir.File("o");
    fs::create_directories(out);
    const int a = test::SpawnCli(Images({"dsm", "--out", out, "--resume", "-q"}));
    std::this_thread::sleep_for(std::chrono::milliseconds(60 * trial));
    const auto b = test::RunCli(Images({"dsm", "--out", out, "--resume", "-q"}));
    const int a_exit = test::WaitCli(a);
    EXPECT_TRUE(a_exit == 0 || a_exit == 3) << "trial " << trial << ": " << a_exit;
    EXPECT_TRUE(b.exit_code == 0 || b.exit_code == 3) << "trial " << trial << ": " << b.err;
    EXPECT_TRUE(a_exit == 0 || b.exit_code == 0) << "trial " << trial << ": both refused";
    if (b.exit_code == 3) {
      ++refused;
      EXPECT_NE(b.err.find("in use (satstereo "), std::string::npos) << b.err;
    }
    ExpectReferenceBytes(out);
  }
  EXPECT_GT(refused, 0) << "no trial started the second run while the first held the folder";
  // A worker of the run shares it; a second plan, finish or dsm does not.
  test::TempDir dir;
  const std::string run = Plan(dir);
  const int worker = test::SpawnCli({"run", run, "-q", "--threads", "1"});
  const std::string lock = (fs::path(run) / ".satstereo.lock").string();
  for (int i = 0; i < 200 && Bytes(lock).find("satstereo run, pid " + std::to_string(worker)) == std::string::npos;
       ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(worker, SIGSTOP);  // holding the folder (a stopped process keeps its locks)
  const auto finish = test::RunCli({"finish", run, "-q"});
  const auto again = test::RunCli(Images({"plan", "--out", run, "-q"}));
  const auto second = test::RunCli({"run", run, "-q", "--jobs", "0", "--threads", "1"});
  ::kill(worker, SIGCONT);
  const int worker_exit = test::WaitCli(worker);
  EXPECT_EQ(worker_exit, 0);
  EXPECT_EQ(finish.exit_code, 3) << finish.err;
  EXPECT_NE(finish.err.find("satstereo run, pid " + std::to_string(worker)), std::string::npos) << finish.err;
  EXPECT_EQ(again.exit_code, 3) << again.err;
  EXPECT_EQ(second.exit_code, 0) << second.err;  // a second worker
}

// Views of one file name in different folders (as WHU-TLC's image/{0,1,2}/base0126block0066.png):
// the plan's pairs tell them apart by index and absolute path.
TEST_F(StagesCli, PairsNameTheirImagesByIndexAndPath) {
  test::TempDir dir;
  std::vector<std::string> args = {"plan", "--out", dir.File("run"), "-q"};
  for (int v = 0; v < 3; ++v) {
    const fs::path folder = fs::path(dir.File("views")) / std::to_string(v);
    fs::create_directories(folder);
    fs::create_symlink(dir_->File("data/view_0" + std::to_string(v) + ".ntf"), folder / "view.ntf");
    args.push_back((folder / "view.ntf").string());
  }
  const auto r = test::RunCli(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json plan = nlohmann::json::parse(std::ifstream(fs::path(dir.File("run")) / "plan.json"));
  ASSERT_GE(plan["pairs_considered"].size(), 3u);
  for (const auto& pair : plan["pairs_considered"]) {
    EXPECT_NE(pair["images"][0], pair["images"][1]) << pair.dump();
    for (int k = 0; k < 2; ++k) {
      const int index = pair["indices"][k];
      EXPECT_EQ(pair["images"][k], (fs::path(dir.File("views")) / std::to_string(index) / "view.ntf").string());
    }
  }
  EXPECT_EQ(plan["created"]["satstereo_version"], SATSTEREO_VERSION_STRING);
  EXPECT_NE(plan["created"]["command_line"].get<std::string>().find(" plan --out "), std::string::npos);
}

TEST_F(StagesCli, APlanOfAnotherVersionIsRefusedAndFusionNamesTheMissingJobs) {
  test::TempDir dir;
  const std::string run = Plan(dir);
  ASSERT_EQ(test::RunCli({"run", run, "--jobs", "0", "-q"}).exit_code, 0);
  const auto refused = test::RunCli({"fuse", run, "-q"});
  EXPECT_EQ(refused.exit_code, 3) << refused.err;
  EXPECT_NE(refused.err.find("have not finished: 1 ("), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("--allow-missing"), std::string::npos) << refused.err;
  EXPECT_EQ(test::RunCli({"fuse", run, "--allow-missing", "-q"}).exit_code, 0);
  const auto missing = test::RunCli({"finish", run, "--json", "-q"});
  ASSERT_EQ(missing.exit_code, 0) << missing.err;
  EXPECT_GT(nlohmann::json::parse(missing.out)["jobs"]["missing_from_fusion"].size(), 0u);

  nlohmann::json plan = nlohmann::json::parse(std::ifstream(fs::path(run) / "plan.json"));
  plan["format_version"] = 99;
  std::ofstream(fs::path(run) / "plan.json") << plan.dump();
  for (const char* verb : {"run", "fuse", "finish"}) {
    const auto r = test::RunCli({verb, run, "-q"});
    EXPECT_EQ(r.exit_code, 3) << verb;
    EXPECT_NE(r.err.find("plan format version 99"), std::string::npos) << r.err;
  }
  EXPECT_EQ(test::RunCli({"run", dir.File("nowhere"), "-q"}).exit_code, 8);
  EXPECT_EQ(test::RunCli({"run", run, "--jobs", "0-99999", "-q"}).exit_code, 3);
}

TEST_F(StagesCli, GnuParallelWithTwoWorkersGivesTheBytesOfDsm) {
  RequireOrSkip("parallel");
  const std::string cli = test::CliPath();
  // Locally with -j 2, and through --sshlogin (":" is this machine, the form for a list of hosts).
  for (const std::string engine : {"parallel -j 2", "parallel --sshlogin 2/: --workdir ."}) {
    test::TempDir dir;
    const std::string run = Plan(dir);
    for (const char* verb : {"run", "fuse"}) {
      const std::string command = engine + " " + cli + " " + verb + " " + run +
                                  " --index {} --count 2 --threads 1 -q ::: 0 1 </dev/null >/dev/null 2>&1";
      ASSERT_EQ(std::system(command.c_str()), 0) << command;
    }
    ASSERT_EQ(test::RunCli({"finish", run, "-q"}).exit_code, 0);
    ExpectReferenceBytes(run);
  }
}

}  // namespace
}  // namespace satstereo
