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
};

struct RunStatus {
  std::vector<WorkItemStatus> jobs, tiles;  // by id
  int jobs_done = 0, jobs_outside = 0, jobs_failed = 0, jobs_running = 0, jobs_waiting = 0;
  int tiles_fused = 0, tiles_running = 0, tiles_waiting = 0;
  int workers = 0;                // distinct holders of the jobs running now
  double job_seconds = 0;         // the done jobs' seconds, summed
  double first_ended_unix_s = 0;  // of the done jobs (0: none)
  double last_ended_unix_s = 0;
  double seconds_left = -1;          // estimate: the mean done job over the jobs left, per worker; -1: none
  bool finished = false;             // every job done or outside, every tile fused, and finish's outputs written
  std::vector<std::string> outputs;  // finish's outputs present (RunOutputNames)
  bool failed() const { return jobs_failed > 0; }
};

// Reads `run_dir` (holding plan.json). Throws Error(kIo) / Error(kInvalidInput) as ReadPlanFile.
RunStatus ReadRunStatus(const std::string& run_dir);

}  // namespace satstereo
