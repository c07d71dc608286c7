// The stage verbs as engines run them, continued: two runs of one folder at once, pairs by index and
// path, a plan of another format version, fusion refusing unfinished jobs, and GNU Parallel with two
// workers (locally and in its --sshlogin form) - each time the bytes of `satstereo dsm`.

#include "stages_cli_support.h"

namespace satstereo {
namespace {

using namespace test_stages;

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

// plan --dry-run: the real plan's counts and the estimates, and nothing written.
TEST_F(StagesCli, ADryRunPlansWritesNothingAndEstimatesTheRun) {
  test::TempDir dir;
  const auto dry = test::RunCli(Images({"plan", "--out", dir.File("dry"), "--dry-run", "--json", "-q"}));
  ASSERT_EQ(dry.exit_code, 0) << dry.err;
  EXPECT_FALSE(fs::exists(dir.File("dry")));
  const nlohmann::json d = nlohmann::json::parse(dry.out);
  const std::string run = Plan(dir);
  const nlohmann::json plan = nlohmann::json::parse(std::ifstream(fs::path(run) / "plan.json"));
  EXPECT_EQ(d["jobs"], plan["jobs"].size());
  EXPECT_EQ(d["fusion_tiles"], plan["fusion_tiles"].size());
  EXPECT_TRUE(d["dry_run"].get<bool>());
  // A job's peak holds at least the libraries and the matcher's strips (256 MiB), at most what a
  // 128 px tile could add to them.
  EXPECT_GT(d["worker_mb"].get<double>(), 316);
  EXPECT_LT(d["worker_mb"].get<double>(), 400);
  EXPECT_GT(d["core_seconds"].get<double>(), 0);
  EXPECT_NEAR(d["wall_seconds_here"].get<double>() * d["cores_here"].get<double>(), d["core_seconds"].get<double>(),
              1e-6);
  const auto text = test::RunCli(Images({"plan", "--out", dir.File("dry"), "--dry-run"}));
  EXPECT_NE(text.out.find("a dry run, nothing written"), std::string::npos) << text.out;
  EXPECT_FALSE(fs::exists(dir.File("dry")));
}

// satstereo status: its exit code says where the run stands (11 incomplete, 12 failed jobs, 0
// finished), its JSON the counts and the failed jobs' reasons.
TEST_F(StagesCli, StatusSaysWhereARunStandsByItsExitCode) {
  test::TempDir dir;
  const std::string run = Plan(dir);
  const auto status = [&] {
    const auto r = test::RunCli({"status", run, "--json", "-q"});
    return std::make_pair(r.exit_code, nlohmann::json::parse(r.out));
  };
  auto [code, j] = status();
  EXPECT_EQ(code, 11);
  EXPECT_EQ(j["state"], "incomplete");
  const int jobs = j["jobs"]["total"];
  EXPECT_EQ(j["jobs"]["waiting"], jobs);
  ASSERT_EQ(test::RunCli({"run", run, "--jobs", "0", "-q"}).exit_code, 0);
  std::tie(code, j) = status();
  EXPECT_EQ(code, 11);
  EXPECT_EQ(j["jobs"]["done"].get<int>() + j["jobs"]["outside"].get<int>(), 1);
  // A failed job (its status edited as a failure would leave it): exit 12, its reason listed.
  const fs::path file = fs::path(run) / "jobs" / FirstJob(run) / "status.json";
  nlohmann::json failed = nlohmann::json::parse(std::ifstream(file));
  failed["status"] = "failed";
  failed["reason"] = "numerical failure: the test's failure";
  std::ofstream(file) << failed.dump();
  std::tie(code, j) = status();
  EXPECT_EQ(code, 12);
  EXPECT_EQ(j["state"], "failed");
  ASSERT_EQ(j["jobs"]["running_or_failed"].size(), 1u);
  EXPECT_EQ(j["jobs"]["running_or_failed"][0]["reason"], "numerical failure: the test's failure");
  const auto text = test::RunCli({"status", run});
  EXPECT_EQ(text.exit_code, 12);
  EXPECT_NE(text.out.find("the test's failure"), std::string::npos) << text.out;
  // Run again, fuse, finish: finished; --watch returns at once.
  ASSERT_EQ(test::RunCli({"run", run, "-q"}).exit_code, 0);
  ASSERT_EQ(test::RunCli({"fuse", run, "-q"}).exit_code, 0);
  ASSERT_EQ(test::RunCli({"finish", run, "-q"}).exit_code, 0);
  std::tie(code, j) = status();
  EXPECT_EQ(code, 0);
  EXPECT_EQ(j["state"], "finished");
  EXPECT_EQ(j["fusion_tiles"]["done"], j["fusion_tiles"]["total"]);
  const auto watched = test::RunCli({"status", run, "--watch", "0.1"});
  EXPECT_EQ(watched.exit_code, 0);
  EXPECT_NE(watched.out.find("outputs      dsm.tif"), std::string::npos) << watched.out;
  EXPECT_EQ(test::RunCli({"status", dir.File("nowhere"), "-q"}).exit_code, 8);
}

TEST_F(StagesCli, GnuParallelWithTwoWorkersGivesTheBytesOfDsm) {
  RequireOrSkip("parallel");
  const std::string cli = test::CliPath();
  // Locally with -j 2, and through --sshlogin (":" is this machine, the form for a list of hosts);
  // fixed shares (--index / --count), and workers that take the next free job (no selection: -N0
  // runs the command without an argument, once per input).
  for (const std::string engine : {"parallel -j 2", "parallel --sshlogin 2/: --workdir ."}) {
    for (const bool claim : {false, true}) {
      test::TempDir dir;
      const std::string run = Plan(dir);
      for (const char* verb : {"run", "fuse"}) {
        const std::string command =
            engine + (claim ? " -N0 " : " ") + cli + " " + verb + " " + run +
            (claim ? " --threads 1 --json -q '>' " + dir.File(std::string(verb) + "_{#}.json") + " ::: 1 2"
                   : " --index {} --count 2 --threads 1 -q ::: 0 1") +
            " </dev/null >/dev/null 2>&1";
        ASSERT_EQ(std::system(command.c_str()), 0) << command;
      }
      if (claim) {
        // Each job was run by one worker, and both took some.
        const int jobs =
            static_cast<int>(nlohmann::json::parse(std::ifstream(fs::path(run) / "plan.json"))["jobs"].size());
        int done = 0, outside = 0, workers_that_ran = 0;
        for (const char* worker : {"run_1.json", "run_2.json"}) {
          const nlohmann::json w = nlohmann::json::parse(std::ifstream(dir.File(worker)));
          EXPECT_EQ(w["selected"], jobs);
          EXPECT_EQ(w["failed"].size(), 0u);
          done += w["done"].get<int>();
          workers_that_ran += w["done"].get<int>() > 0;
        }
        for (const auto& entry : fs::directory_iterator(fs::path(run) / "jobs")) {
          if (!fs::exists(entry.path() / "status.json")) continue;
          outside += nlohmann::json::parse(std::ifstream(entry.path() / "status.json"))["status"] == "outside";
        }
        EXPECT_EQ(done + outside, jobs) << "a job run twice, or by nobody";
        EXPECT_EQ(workers_that_ran, 2);
      }
      ASSERT_EQ(test::RunCli({"finish", run, "-q"}).exit_code, 0);
      ExpectReferenceBytes(run);
    }
  }
}

}  // namespace
}  // namespace satstereo
