// The stage verbs as engines run them, with real processes: workers killed with SIGKILL at many
// moments and run again, SIGTERM, and two workers on one job at once - each time the bytes of
// `satstereo dsm`. (stages_engines_cli_test.cc: two runs of one folder, pairs, plan versions and GNU
// Parallel; split so that neither file nears its time limit on a loaded machine.)

#include "stages_cli_support.h"

namespace satstereo {
namespace {

using namespace test_stages;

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

// SIGTERM (what scancel sends) stops a job in flight, not after it: one slow job (a pair over a wide
// height range, matched over its full volume: about 2 s, most of it in the matcher), signalled once
// it has started, leaves no finished job and no temporary, and the rerun finishes it.
TEST_F(StagesCli, SigtermStopsTheJobInFlightNotAfterIt) {
  test::TempDir dir;
  std::ofstream(dir.File("slow.json")) << R"({"pairs": [[0, 1]], "matching": {"search": "full"}})";
  std::vector<std::string> plan = {"plan",           "--out", dir.File("run"), "--config", dir.File("slow.json"),
                                   "--height-range", "-150",  "450",           "-q"};
  for (int v = 0; v < 3; ++v) plan.push_back(dir_->File("data/view_0" + std::to_string(v) + ".ntf"));
  ASSERT_EQ(test::RunCli(plan).exit_code, 0);
  const fs::path run = dir.File("run");
  const std::string job = FirstJob(run.string());
  const int worker = test::SpawnCli({"run", run.string(), "-q", "--threads", "1"});
  bool started = false;
  for (int i = 0; i < 6000 && !started; ++i) {
    started = !Temporaries(run / "jobs").empty();
    if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(started) << "the job did not start within 30 s";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // into its matching
  ::kill(worker, SIGTERM);
  EXPECT_EQ(test::WaitCli(worker), 10);
  EXPECT_FALSE(fs::exists(run / "jobs" / job / "status.json")) << "the job in flight ran to its end";
  for (const std::string& t : Temporaries(run)) ADD_FAILURE() << "left by SIGTERM: " << t;
  const auto again = test::RunCli({"run", run.string(), "--json", "-q"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(again.out)["done"], 1);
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

}  // namespace
}  // namespace satstereo
