// satstereo status DIR [--json] [--watch S]: where a run stands, for an operator: its jobs and fusion
// tiles done, running (host and pid), failed (reason) or waiting, the time spent and left, and its
// outputs once finished. Exit 0 finished, 11 incomplete, 12 failed jobs. It only reads the folder.

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <thread>

#include "cli_support.h"
#include "command.h"
#include "satstereo/core/invocation.h"
#include "satstereo/io/options_json.h"
#include "satstereo/pipeline/run_status.h"

namespace satstereo::cli {
namespace {

constexpr int kIncomplete = 11, kFailed = 12;

int ExitCodeOf(const RunStatus& s) { return s.finished ? 0 : s.failed() ? kFailed : kIncomplete; }

void PrintStatus(const std::string& dir, const RunStatus& s) {
  std::printf("%s: %s\n", dir.c_str(), s.finished ? "finished" : s.failed() ? "failed jobs" : "incomplete");
  std::printf("  jobs         %zu: %d done, %d outside, %d failed, %d running, %d waiting\n", s.jobs.size(),
              s.jobs_done, s.jobs_outside, s.jobs_failed, s.jobs_running, s.jobs_waiting);
  const double now = UnixSecondsNow();
  int shown = 0;
  for (const WorkItemStatus& w : s.jobs) {
    if (w.state != WorkState::kRunning || ++shown > 10) continue;
    std::printf("    running    %s on %s (pid %d) for %.0f s\n", w.name.c_str(), w.host.c_str(), w.pid,
                std::max(0.0, now - w.since_unix_s));
  }
  shown = 0;
  for (const WorkItemStatus& w : s.jobs) {
    if (w.state != WorkState::kFailed || ++shown > 10) continue;
    std::printf("    failed     %s: %s\n", w.name.c_str(), w.reason.c_str());
  }
  int gone = 0;
  for (const WorkItemStatus& w : s.jobs) gone += w.holder_gone;
  if (gone > 0) std::printf("    %d waiting jobs were left by a worker of this host that died\n", gone);
  std::printf("  fusion tiles %zu: %d fused, %d running, %d waiting\n", s.tiles.size(), s.tiles_fused, s.tiles_running,
              s.tiles_waiting);
  if (s.jobs_done > 0) {
    std::printf("  time         %.0f s in %d jobs (%.1f s each), %.0f s from the first job's end to the last's\n",
                s.pace.job_seconds, s.jobs_done, s.pace.job_seconds / s.jobs_done,
                s.pace.last_ended_unix_s - s.pace.first_ended_unix_s);
  }
  if (s.pace.seconds_left > 0) {
    std::printf("  left         about %.0f s (the mean job over the %d left, %d worker%s running)\n",
                s.pace.seconds_left, s.jobs_waiting + s.jobs_running, std::max(1, s.pace.workers),
                s.pace.workers == 1 ? "" : "s");
  }
  if (s.finished) {
    std::string names;
    for (const std::string& n : s.outputs) names += (names.empty() ? "" : ", ") + n;
    std::printf("  outputs      %s\n", names.c_str());
  }
}

class StatusCommand : public LeafCommand {
 public:
  StatusCommand()
      : LeafCommand("status",
                    "Where a run stands: jobs and fusion tiles done, running, failed or waiting; time spent and left") {
  }

  void AddOptions(CLI::App* c) override {
    c->add_option("dir", dir_, "Run folder (holds plan.json)")->required();
    c->add_option("--watch", watch_s_, "Print again every S seconds until the run is finished or has failed jobs")
        ->check(CLI::PositiveNumber);
    c->footer(
        "Exit 0 when the run is finished (every job done or outside, every tile fused, finish's outputs\n"
        "written), 11 when it is incomplete, 12 when jobs failed. It only reads the folder (no lock): a\n"
        "job is running while its holder builds its temporary, named with the host and pid.");
  }
  void Execute() override {
    for (;;) {
      const RunStatus s = ReadRunStatus(dir_);
      if (common_.json) {
        std::cout << RecordToJson(StatusRecord(s)).dump(watch_s_ > 0 ? -1 : 2) << std::endl;
      } else {
        PrintStatus(dir_, s);
        std::fflush(stdout);
      }
      const int code = ExitCodeOf(s);
      if (watch_s_ <= 0 || code != kIncomplete) {
        if (code != 0) throw ExitStatus{code};
        return;
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(watch_s_));
    }
  }

 private:
  std::string dir_;
  double watch_s_ = 0;
};

}  // namespace

std::unique_ptr<Command> MakeStatusCommand() { return std::make_unique<StatusCommand>(); }

}  // namespace satstereo::cli
