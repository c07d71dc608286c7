#pragma once

// What a run folder holds now, for an operator (satstereo status): each job and fusion tile done,
// running (the temporary its holder builds, named with its host and pid), failed (with the reason),
// or waiting; the time its jobs took and an estimate of the time left. It only reads: it takes no
// lock, so watching a run never stands in a worker's way.

#include <string>
#include <vector>

#include "satstereo/core/schema.h"

namespace satstereo {

enum class WorkState { kDone, kOutside, kFailed, kRunning, kWaiting };

template <>
struct EnumNames<WorkState> {
  static constexpr EnumEntry<WorkState> kValues[] = {{WorkState::kDone, "done"},
                                                     {WorkState::kOutside, "outside"},
                                                     {WorkState::kFailed, "failed"},
                                                     {WorkState::kRunning, "running"},
                                                     {WorkState::kWaiting, "waiting"}};
};

struct WorkItemStatus {
  int id = 0;
  std::string name;
  WorkState state = WorkState::kWaiting;
  std::string reason;        // a failed job's
  std::string host;          // running: its holder's, from the temporary's name
  int pid = 0;               //   and its process id (0 when the name holds none)
  double since_unix_s = 0;   //   since when (the temporary's time)
  bool holder_gone = false;  // waiting: a temporary of a holder on this host that no longer runs
  double seconds = 0;        // a done job's

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"id", "", 0, 0, "the job's or tile's id"}, o.id);
    visit(Field{"name", "", 0, 0, "its name"}, o.name);
    visit(Field{"state", "", 0, 0, "done, outside, failed, running or waiting"}, o.state);
    visit(Field{"reason", "", 0, 0, "a failed job's"}, o.reason);
    visit(Field{"host", "", 0, 0, "running: its holder's host"}, o.host);
    visit(Field{"pid", "", 0, 0, "running: its holder's process id (0: unknown)"}, o.pid);
    visit(Field{"since_unix_s", "s", 0, 0, "running: since when"}, o.since_unix_s);
    visit(Field{"holder_gone", "", 0, 0, "waiting: a temporary of a holder on this host that no longer runs"},
          o.holder_gone);
    visit(Field{"seconds", "s", 0, 0, "a done job's"}, o.seconds);
  }
};

// How fast a run goes: its workers, the done jobs' time, and what is left.
struct RunPace {
  int workers = 0;                // distinct holders of the jobs running now
  double job_seconds = 0;         // the done jobs' seconds, summed
  double first_ended_unix_s = 0;  // of the done jobs (0: none)
  double last_ended_unix_s = 0;
  double seconds_left = -1;  // estimate: the mean done job over the jobs left, per worker; -1: none

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"workers", "", 0, 0, "distinct holders of the jobs running now"}, o.workers);
    visit(Field{"job_seconds", "s", 0, 0, "the done jobs' seconds, summed"}, o.job_seconds);
    visit(Field{"first_ended_unix_s", "s", 0, 0, "when the first done job ended; 0: none"}, o.first_ended_unix_s);
    visit(Field{"last_ended_unix_s", "s", 0, 0, "when the last one did"}, o.last_ended_unix_s);
    visit(Field{"seconds_left", "s", 0, 0, "estimate per worker; -1: none"}, o.seconds_left);
  }
};

struct RunStatus {
  std::vector<WorkItemStatus> jobs, tiles;  // by id
  int jobs_done = 0, jobs_outside = 0, jobs_failed = 0, jobs_running = 0, jobs_waiting = 0;
  int tiles_fused = 0, tiles_running = 0, tiles_waiting = 0;
  RunPace pace;
  bool finished = false;             // every job done or outside, every tile fused, and finish's outputs written
  std::vector<std::string> outputs;  // finish's outputs present (RunOutputNames)
  bool failed() const { return jobs_failed > 0; }
};

// Reads `run_dir` (holding plan.json). Throws Error(kIo) / Error(kInvalidInput) as ReadPlanFile.
RunStatus ReadRunStatus(const std::string& run_dir);

// A run's status as `satstereo status --json` prints it: the counts, and of the items only those
// running or failed (a city has thousands).
struct WorkCounts {
  int total = 0, done = 0, outside = 0, failed = 0, running = 0, waiting = 0;
  std::vector<WorkItemStatus> running_or_failed;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"total", "", 0, 0, "in the plan"}, o.total);
    visit(Field{"done", "", 0, 0, "finished (jobs) or fused (tiles)"}, o.done);
    visit(Field{"outside", "", 0, 0, "jobs whose pair does not see their tile"}, o.outside);
    visit(Field{"failed", "", 0, 0, "failed jobs"}, o.failed);
    visit(Field{"running", "", 0, 0, "held by a worker now"}, o.running);
    visit(Field{"waiting", "", 0, 0, "not started"}, o.waiting);
    visit(Field{"running_or_failed", "", 0, 0, "those running or failed"}, o.running_or_failed);
  }
};

struct RunStatusRecord {
  std::string state;  // finished, failed or incomplete
  WorkCounts jobs, fusion_tiles;
  RunPace pace;
  std::vector<std::string> outputs;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"state", "", 0, 0, "finished, failed or incomplete"}, o.state);
    visit(Field{"jobs", "", 0, 0, "the jobs"}, o.jobs);
    visit(Field{"fusion_tiles", "", 0, 0, "the fusion tiles"}, o.fusion_tiles);
    RunPace::Fields(o.pace, visit);  // its keys beside the counts
    visit(Field{"outputs", "", 0, 0, "finish's outputs present"}, o.outputs);
  }
};

RunStatusRecord StatusRecord(const RunStatus& status);

}  // namespace satstereo
