// The stages of a run, each on its own, on a synthetic three-view set cut into many processing tiles
// and many fusion tiles: the plan (stable ids, certified cameras, fusion tiles that cover the grid,
// its file round trip and version), the jobs (subsets, reuse, stale temporaries, a held lock, a
// result of another plan, failures), fusion (refusal naming the missing jobs, fusing what exists,
// re-fusing when jobs change) and finish (the same bytes as the one-process composition).

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>

#include "satstereo/core/error.h"
#include "satstereo/pipeline/pipeline.h"
#include "satstereo/pipeline/plan_json.h"
#include "satstereo/pipeline/run_status.h"
#include "satstereo/pipeline/schedule.h"
#include "satstereo/sgm/sgm.h"
#include "test_support.h"

namespace satstereo {
namespace {

namespace fs = std::filesystem;

// A run output's bytes, a LAS file's creation date aside (test::RunOutputBytes).
std::string Bytes(const fs::path& path) { return test::RunOutputBytes(path.string()); }

class Stages : public test::TinyCitySuite {
 protected:
  static void SetUpTestSuite() {
    TinyCitySuite::SetUpTestSuite();
    plan_ = new RunPlan(MakePlan(Config()));
  }
  static void TearDownTestSuite() {
    delete plan_;
    TinyCitySuite::TearDownTestSuite();
  }
  static PipelineConfig Config() {
    PipelineConfig c;
    for (int v = 0; v < 3; ++v) {
      c.images.push_back(CityFile("view_0" + std::to_string(v) + ".ntf"));
      c.labels.push_back(CityFile("view_0" + std::to_string(v) + "_labels.tif"));
    }
    c.tile_size_px = 128;      // several processing tiles
    c.fusion.tile_cells = 64;  // several fusion tiles
    return c;
  }
  // A run folder holding the plan.
  static std::string NewRun(const test::TempDir& dir, const RunPlan& plan) {
    const std::string run = dir.File("run");
    const RunFolderLock lock = PrepareRunFolder(run, plan, false, false, "plan");
    WritePlanFile(plan, PlanPath(run));
    return run;
  }
  static std::vector<int> All(int n) { return ParseIdList("", n); }
  static RunPlan* plan_;
};

RunPlan* Stages::plan_ = nullptr;

TEST_F(Stages, ThePlanHasStableJobsCertifiedCamerasAndFusionTilesThatCoverTheGrid) {
  const RunPlan& p = *plan_;
  ASSERT_GE(p.tiles.size(), 4u);
  ASSERT_GE(p.fusion_tiles.size(), 4u);
  EXPECT_EQ(p.jobs.size(), p.tiles.size() * p.pairs.size());
  std::set<std::string> names;
  for (std::size_t k = 0; k < p.jobs.size(); ++k) {
    const PlannedJob& j = p.jobs[k];
    EXPECT_EQ(j.id, static_cast<int>(k));
    names.insert(j.name);
    // Every job sees its tile here, and its certificate decides where it triangulates.
    ASSERT_TRUE(std::isfinite(j.camera_fit_max_px)) << j.name;
    EXPECT_EQ(j.triangulate_on_rpc, j.camera_fit_max_px > p.camera_fit_target_px) << j.name;
  }
  EXPECT_EQ(names.size(), p.jobs.size());
  // The fusion tiles tile the grid: every cell once.
  std::int64_t cells = 0;
  for (const FusionTilePlan& f : p.fusion_tiles) {
    cells += std::int64_t{f.width} * f.height;
    EXPECT_FALSE(f.jobs.empty()) << f.name;
  }
  EXPECT_EQ(cells, std::int64_t{p.grid.width} * p.grid.height);
  // Planning again decides the same.
  EXPECT_EQ(MakePlan(Config()).JobsKey(), p.JobsKey());
}

TEST_F(Stages, ThePlanFileRoundTripsAndAnotherVersionIsRefused) {
  test::TempDir dir;
  const std::string path = dir.File("plan.json");
  WritePlanFile(*plan_, path);
  const RunPlan back = ReadPlanFile(path);
  EXPECT_EQ(PlanToJson(back).dump(), PlanToJson(*plan_).dump());
  EXPECT_EQ(back.JobsKey(), plan_->JobsKey());
  nlohmann::json j = PlanToJson(*plan_);
  j["format_version"] = kPlanFormatVersion + 1;
  std::ofstream(path) << j.dump();
  try {
    ReadPlanFile(path);
    FAIL() << "a plan of another version was read";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kInvalidInput);
    const std::string what = e.what();
    EXPECT_NE(what.find("version " + std::to_string(kPlanFormatVersion + 1)), std::string::npos) << what;
    EXPECT_NE(what.find("reads version " + std::to_string(kPlanFormatVersion)), std::string::npos) << what;
  }
}

TEST_F(Stages, JobsRunInAnySubsetOnceAndLeaveNoTemporaries) {
  test::TempDir dir;
  const std::string run = NewRun(dir, *plan_);
  const int n = static_cast<int>(plan_->jobs.size());
  // Two shares, as two array tasks would take them.
  const RunJobsSummary a = RunJobs(*plan_, run, ShareOf(0, 2, n));
  const RunJobsSummary b = RunJobs(*plan_, run, ShareOf(1, 2, n));
  EXPECT_EQ(a.done + b.done + a.outside + b.outside, n);
  EXPECT_EQ(a.failed + b.failed, 0);
  // A stale temporary of a killed worker, and a job folder of another plan.
  const PlannedJob& j0 = plan_->jobs[0];
  fs::create_directories(fs::path(run) / "jobs" / (".tmp-" + j0.name + "-elsewhere-999"));
  nlohmann::json status = nlohmann::json::parse(std::ifstream(fs::path(JobFolder(run, j0)) / "status.json"));
  status["key"] = "0000000000000000";  // its key: what a job of another plan has
  std::ofstream(fs::path(JobFolder(run, j0)) / "status.json") << status.dump();
  const RunJobsSummary again = RunJobs(*plan_, run, All(n));
  EXPECT_EQ(again.done, 1);  // job 0 only
  EXPECT_EQ(again.reused + again.outside + again.done, n);
  EXPECT_EQ(again.statuses[0].state, JobState::kDone);
  for (const auto& entry : fs::directory_iterator(fs::path(run) / "jobs")) {
    EXPECT_NE(entry.path().filename().string().rfind(".tmp-", 0), 0u) << entry.path();
  }
  EXPECT_THROW(RunJobs(*plan_, run, {n}), Error);
}

TEST_F(Stages, AJobWhoseLockAnotherProcessHoldsIsLeftToIt) {
  test::TempDir dir;
  const std::string run = NewRun(dir, *plan_);
  fs::create_directories(fs::path(run) / "jobs" / ".locks");
  const std::string lock = (fs::path(run) / "jobs" / ".locks" / (plan_->jobs[1].name + ".lock")).string();
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  // flock locks belong to the open file: a second open in this process is another holder.
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const RunJobsSummary held = RunJobs(*plan_, run, {1});
  EXPECT_EQ(held.busy, 1);
  EXPECT_EQ(held.statuses[0].state, JobState::kBusy);
  EXPECT_FALSE(fs::exists(JobFolder(run, plan_->jobs[1])));
  ::close(fd);
  EXPECT_EQ(RunJobs(*plan_, run, {1}).statuses[0].state, JobState::kDone);
}

TEST_F(Stages, FailedJobsAreNamedAndFusionRefusesOrFusesWhatExists) {
  test::TempDir dir;
  const std::string run = NewRun(dir, *plan_);
  const int n = static_cast<int>(plan_->jobs.size());
  PipelineHooks failing;
  failing.match = [](const RectifiedTile&, const SgmOptions&, const SemanticPrior*) -> DisparityMaps {
    throw Error(ErrorCategory::kNumericalFailure, "the test's matcher gives up");
  };
  const RunJobsSummary first = RunJobs(*plan_, run, {0}, {}, failing);
  ASSERT_EQ(first.failed, 1);
  EXPECT_NE(first.statuses[0].reason.find("the test's matcher gives up"), std::string::npos);
  RunJobs(*plan_, run, ParseIdList("1-", n));
  // Fusion names the missing job, or fuses without it when told to.
  const int tiles = static_cast<int>(plan_->fusion_tiles.size());
  try {
    FuseTiles(*plan_, run, All(tiles));
    FAIL() << "fused with a failed job";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("0 (" + plan_->jobs[0].name + ")"), std::string::npos) << e.what();
  }
  FuseTilesOptions partial;
  partial.allow_missing = true;
  const FuseTilesSummary fused = FuseTiles(*plan_, run, All(tiles), partial);
  EXPECT_EQ(fused.missing_jobs, std::vector<int>{0});
  const PipelineSummary without = FinishRun(*plan_, run);
  const nlohmann::json report = nlohmann::json::parse(std::ifstream(without.report));
  EXPECT_EQ(report["jobs"]["missing_from_fusion"], nlohmann::json::array({0}));
  EXPECT_EQ(report["tiles"][0]["status"], "failed");
  // The failed job run again: the tiles it reaches are fused again, and finish refuses until they are.
  EXPECT_EQ(RunJobs(*plan_, run, {0}).done, 1);
  EXPECT_THROW(FinishRun(*plan_, run), Error);
  const FuseTilesSummary refused = FuseTiles(*plan_, run, All(tiles));
  EXPECT_GT(refused.fused, 0);
  EXPECT_GT(refused.reused, 0);  // the tiles job 0 does not reach
  const PipelineSummary complete = FinishRun(*plan_, run);
  EXPECT_GT(complete.completeness, without.completeness);
}

// Workers sharing one list of jobs: a job another worker failed since this one started is that
// worker's failure in this pass, left failed (every worker would retry it in turn); one that failed
// before this worker started is run again.
TEST_F(Stages, AJobFailedSinceTheWorkerStartedIsLeftFailedAndOneFailedBeforeIsRunAgain) {
  test::TempDir dir;
  const std::string run = NewRun(dir, *plan_);
  int calls = 0;
  PipelineHooks failing;
  failing.match = [&calls](const RectifiedTile&, const SgmOptions&, const SemanticPrior*) -> DisparityMaps {
    ++calls;
    throw Error(ErrorCategory::kNumericalFailure, "the test's matcher gives up");
  };
  const double before = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const RunJobsSummary first = RunJobs(*plan_, run, {0}, {}, failing);
  ASSERT_EQ(first.failed, 1);
  ASSERT_EQ(first.failed_elsewhere, 0);
  ASSERT_EQ(calls, 1);
  const double ended = ReadJobStatus(*plan_, run, plan_->jobs[0])->ended_unix_s;
  EXPECT_GE(ended, before);
  // A worker that started before the failure: it leaves the job failed, and does not run it.
  RunJobsOptions earlier_worker;
  earlier_worker.started_unix_s = before;
  const RunJobsSummary second = RunJobs(*plan_, run, {0}, earlier_worker, failing);
  EXPECT_EQ(second.failed, 1);
  EXPECT_EQ(second.failed_elsewhere, 1);
  EXPECT_EQ(calls, 1);
  EXPECT_NE(second.statuses[0].reason.find("the test's matcher gives up"), std::string::npos);
  // A worker started after it (a rerun): the job is run again.
  const RunJobsSummary third = RunJobs(*plan_, run, {0}, {}, failing);
  EXPECT_EQ(third.failed_elsewhere, 0);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(RunJobs(*plan_, run, {0}).done, 1);
}

// --retries: a failure of the machine (here the matcher's I/O error, once) is run again and the job
// then finishes, with the failure it got past in its status; the data's failures are not retried.
TEST_F(Stages, RetriesRunAgainTheMachinesFailuresAndNotTheDatas) {
  test::TempDir dir;
  const std::string run = NewRun(dir, *plan_);
  int calls = 0;
  ErrorCategory first_failure = ErrorCategory::kIo;
  PipelineHooks flaky;
  flaky.match = [&](const RectifiedTile& tile, const SgmOptions& sgm, const SemanticPrior* prior) -> DisparityMaps {
    if (calls++ == 0) throw Error(first_failure, "the test's disk hiccups");
    return MatchStereo(tile.left.view(), tile.right.view(), sgm, tile.left_mask.view(), tile.right_mask.view(), {},
                       nullptr, prior);
  };
  RunJobsOptions retrying;
  retrying.retries = 2;
  const RunJobsSummary s = RunJobs(*plan_, run, {0}, retrying, flaky);
  EXPECT_EQ(s.done, 1);
  EXPECT_EQ(s.retried, 1);
  EXPECT_EQ(calls, 2);
  const std::optional<JobStatus> status = ReadJobStatus(*plan_, run, plan_->jobs[0]);
  ASSERT_TRUE(status);
  ASSERT_EQ(status->retried.size(), 1u);
  EXPECT_NE(status->retried[0].find("the test's disk hiccups"), std::string::npos) << status->retried[0];
  // The same bytes as a job that never failed.
  test::TempDir other;
  const std::string clean = NewRun(other, *plan_);
  ASSERT_EQ(RunJobs(*plan_, clean, {0}).done, 1);
  EXPECT_EQ(Bytes(fs::path(JobFolder(run, plan_->jobs[0])) / "points.bin"),
            Bytes(fs::path(JobFolder(clean, plan_->jobs[0])) / "points.bin"));
  // Without retries the I/O failure is the job's; a numerical failure is not retried at all.
  test::TempDir third, fourth;
  calls = 0;
  EXPECT_EQ(RunJobs(*plan_, NewRun(third, *plan_), {0}, {}, flaky).failed, 1);
  EXPECT_EQ(calls, 1);
  first_failure = ErrorCategory::kNumericalFailure;
  calls = 0;
  const RunJobsSummary data = RunJobs(*plan_, NewRun(fourth, *plan_), {0}, retrying, flaky);
  EXPECT_EQ(data.failed, 1);
  EXPECT_EQ(data.retried, 0);
  EXPECT_EQ(calls, 1);
  RunJobsOptions absurd;
  absurd.retries = -1;
  EXPECT_THROW(RunJobs(*plan_, run, {0}, absurd), Error);
  // The options' field list checks them, the threads as well (unset: the plan's).
  RunJobsOptions no_threads;
  no_threads.threads = -1;
  try {
    RunJobs(*plan_, run, {0}, no_threads);
    ADD_FAILURE() << "threads -1 was taken";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("threads must be >= 0, got -1"), std::string::npos) << e.what();
  }
  FuseTilesOptions no_fuse_threads;
  no_fuse_threads.threads = -2;
  EXPECT_THROW(FuseTiles(*plan_, run, {0}, no_fuse_threads), Error);
}

// What satstereo status reads: every job waiting at first; a failed job with its reason; a job
// running while a live process of this host builds its temporary (host and pid from its name), waiting
// again when that process is gone; then everything done, fused and finished.
TEST_F(Stages, TheRunStatusSaysWhatEachJobAndTileIsDoing) {
  test::TempDir dir;
  const std::string run = NewRun(dir, *plan_);
  const int n = static_cast<int>(plan_->jobs.size()), tiles = static_cast<int>(plan_->fusion_tiles.size());
  RunStatus s = ReadRunStatus(run);
  EXPECT_EQ(s.jobs_waiting, n);
  EXPECT_EQ(s.tiles_waiting, tiles);
  EXPECT_FALSE(s.finished);
  EXPECT_FALSE(s.failed());
  EXPECT_EQ(s.pace.seconds_left, -1);  // nothing to estimate from

  PipelineHooks failing;
  failing.match = [](const RectifiedTile&, const SgmOptions&, const SemanticPrior*) -> DisparityMaps {
    throw Error(ErrorCategory::kNumericalFailure, "the test's matcher gives up");
  };
  ASSERT_EQ(RunJobs(*plan_, run, {0}, {}, failing).failed, 1);
  ASSERT_EQ(RunJobs(*plan_, run, {1}).done, 1);
  char host[256] = {};
  ASSERT_EQ(::gethostname(host, sizeof(host) - 1), 0);
  const fs::path jobs = fs::path(run) / "jobs";
  fs::create_directories(jobs / (".tmp-" + plan_->jobs[2].name + "-" + host + "-" + std::to_string(::getpid())));
  fs::create_directories(jobs / (".tmp-" + plan_->jobs[3].name + "-" + host + "-4194305"));  // above pid_max
  s = ReadRunStatus(run);
  EXPECT_TRUE(s.failed());
  EXPECT_EQ(s.jobs_failed, 1);
  EXPECT_NE(s.jobs[0].reason.find("the test's matcher gives up"), std::string::npos) << s.jobs[0].reason;
  EXPECT_EQ(s.jobs[1].state, WorkState::kDone);
  EXPECT_GT(s.jobs[1].seconds, 0);
  EXPECT_EQ(s.jobs[2].state, WorkState::kRunning);
  EXPECT_EQ(s.jobs[2].host, host);
  EXPECT_EQ(s.jobs[2].pid, ::getpid());
  EXPECT_EQ(s.pace.workers, 1);
  EXPECT_EQ(s.jobs[3].state, WorkState::kWaiting);
  EXPECT_TRUE(s.jobs[3].holder_gone);
  EXPECT_EQ(s.jobs_running, 1);
  EXPECT_EQ(s.jobs_waiting, n - 3);
  // The mean done job over the jobs left (the running one counts half), one worker.
  EXPECT_DOUBLE_EQ(s.pace.seconds_left, s.pace.job_seconds / s.jobs_done * (s.jobs_waiting + 0.5));

  fs::remove_all(jobs / (".tmp-" + plan_->jobs[2].name + "-" + host + "-" + std::to_string(::getpid())));
  RunJobs(*plan_, run, All(n));
  FuseTiles(*plan_, run, All(tiles));
  s = ReadRunStatus(run);
  EXPECT_EQ(s.jobs_done + s.jobs_outside, n);
  EXPECT_EQ(s.tiles_fused, tiles);
  EXPECT_FALSE(s.finished);  // not before finish's outputs
  FinishRun(*plan_, run);
  s = ReadRunStatus(run);
  EXPECT_TRUE(s.finished);
  EXPECT_EQ(s.pace.seconds_left, 0);
  EXPECT_GE(s.pace.last_ended_unix_s, s.pace.first_ended_unix_s);
  EXPECT_NE(std::find(s.outputs.begin(), s.outputs.end(), "dsm.tif"), s.outputs.end());
}

// A job's own record: log.txt (who, when, each step, the outcome) and, when an earlier attempt died
// mid-job (its temporary left behind), that attempt's holder in status.json, summed in report.json.
TEST_F(Stages, AJobRecordsItsLogAndTheAttemptsThatDied) {
  test::TempDir dir;
  const std::string run = NewRun(dir, *plan_);
  const fs::path jobs = fs::path(run) / "jobs";
  fs::create_directories(jobs / (".tmp-" + plan_->jobs[0].name + "-otherhost-99"));
  const RunJobsSummary s = RunJobs(*plan_, run, {0});
  ASSERT_EQ(s.done, 1);
  EXPECT_EQ(s.interrupted, 1);
  const std::optional<JobStatus> status = ReadJobStatus(*plan_, run, plan_->jobs[0]);
  ASSERT_TRUE(status);
  EXPECT_EQ(status->interrupted, std::vector<std::string>{"otherhost-99"});
  std::ifstream in(jobs / plan_->jobs[0].name / "log.txt");
  const std::string log((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(log.rfind("job " + plan_->jobs[0].name + " (", 0), 0u) << log;
  for (const char* expected :
       {"run by ", "the attempt of otherhost-99 died", "rectify ", "match ", "triangulate ", "done: "}) {
    EXPECT_NE(log.find(expected), std::string::npos) << expected << " not in\n" << log;
  }
  // The others, fused and finished: the report sums the interrupted attempts.
  const int n = static_cast<int>(plan_->jobs.size());
  RunJobs(*plan_, run, All(n));
  FuseTiles(*plan_, run, All(static_cast<int>(plan_->fusion_tiles.size())));
  const nlohmann::json report = nlohmann::json::parse(std::ifstream(FinishRun(*plan_, run).report));
  EXPECT_EQ(report["jobs"]["interrupted"], 1);
  EXPECT_EQ(report["jobs"]["retried"], 0);
}

// Reuse, as a report counts it: a job a later run keeps is recorded in its status.json, once; one that
// another worker of this run finished is that worker's, not a reuse.
TEST_F(Stages, AKeptJobIsRecordedAsReusedByALaterRunNotByAnotherWorkerOfThisOne) {
  test::TempDir dir;
  const std::string run = NewRun(dir, *plan_);
  const double before = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  ASSERT_EQ(RunJobs(*plan_, run, {0}).done, 1);
  RunJobsOptions same_run;
  same_run.started_unix_s = before;
  const RunJobsSummary other_worker = RunJobs(*plan_, run, {0}, same_run);
  EXPECT_EQ(other_worker.finished_elsewhere, 1);
  EXPECT_EQ(other_worker.reused, 0);
  EXPECT_EQ(ReadJobStatus(*plan_, run, plan_->jobs[0])->reused_after_unix_s, 0);
  const RunJobsSummary later = RunJobs(*plan_, run, {0});
  EXPECT_EQ(later.reused, 1);
  EXPECT_EQ(later.finished_elsewhere, 0);
  const double marked = ReadJobStatus(*plan_, run, plan_->jobs[0])->reused_after_unix_s;
  EXPECT_GT(marked, before);
  RunJobs(*plan_, run, {0});
  EXPECT_EQ(ReadJobStatus(*plan_, run, plan_->jobs[0])->reused_after_unix_s, marked);  // the first time only
  RunJobs(*plan_, run, All(static_cast<int>(plan_->jobs.size())));
  FuseTiles(*plan_, run, All(static_cast<int>(plan_->fusion_tiles.size())));
  const nlohmann::json report = nlohmann::json::parse(std::ifstream(FinishRun(*plan_, run).report));
  EXPECT_EQ(report["jobs"]["reused"], 1);  // job 0 only: the others ran once, in the last run
}

TEST_F(Stages, TheStagesOneByOneGiveTheBytesOfTheComposition) {
  test::TempDir dir;
  const std::string whole = dir.File("whole");
  RunPipeline(Config(), whole);
  const std::string run = NewRun(dir, MakePlan(Config()));
  const RunPlan plan = ReadPlanFile(PlanPath(run));
  const int n = static_cast<int>(plan.jobs.size()), tiles = static_cast<int>(plan.fusion_tiles.size());
  for (int share = 2; share >= 0; --share) RunJobs(plan, run, ShareOf(share, 3, n));  // any order
  FuseTiles(plan, run, ParseIdList("3-", tiles));
  FuseTiles(plan, run, ParseIdList("0-2", tiles));
  FinishRun(plan, run);
  for (const char* f : {"dsm.tif", "labels.tif", "count.tif", "spread.tif", "uncertainty.tif", "ortho.tif",
                        "labels.tif.aux.xml", "cloud.ply", "cloud.las", "preview.png", "config.effective.json"}) {
    const std::string a = Bytes(fs::path(whole) / f), b = Bytes(fs::path(run) / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs";
  }
  EXPECT_FALSE(fs::exists(fs::path(run) / ".staging"));
}

TEST(Schedule, IdListsAndShares) {
  EXPECT_EQ(ParseIdList("", 3), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(ParseIdList("4,0-2,1,8-", 10), (std::vector<int>{4, 0, 1, 2, 8, 9}));
  EXPECT_EQ(ShareOf(1, 3, 8), (std::vector<int>{1, 4, 7}));
  EXPECT_TRUE(ShareOf(5, 6, 3).empty());
  for (const char* bad : {"x", "1-0", "3", "-", "1,,2", "2-x", "99999999999999"}) {
    EXPECT_THROW(ParseIdList(bad, 3), Error) << bad;
  }
  EXPECT_THROW(ShareOf(2, 2, 5), Error);
  EXPECT_THROW(ShareOf(0, 0, 5), Error);
}

}  // namespace
}  // namespace satstereo
