#include "satstereo/pipeline/run_status.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include "satstereo/mvs/fused_tile_file.h"
#include "satstereo/pipeline/finish.h"
#include "satstereo/pipeline/fusion_run.h"
#include "satstereo/pipeline/job.h"
#include "satstereo/pipeline/plan.h"
#include "work_item.h"

namespace satstereo {

namespace fs = std::filesystem;

namespace {

double UnixSeconds(fs::file_time_type t) {
  const auto system = std::chrono::file_clock::to_sys(t);
  return std::chrono::duration<double>(system.time_since_epoch()).count();
}

// The jobs' temporaries in `folder` by job name (work_item.h's TemporaryName), with their times.
struct Temporary {
  internal::TemporaryHolder holder;
  double since_unix_s = 0;
};

std::map<std::string, Temporary> JobTemporaries(const fs::path& folder, const std::vector<std::string>& names) {
  std::map<std::string, Temporary> found;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string file = it->path().filename().string();
    if (file.rfind(".tmp-", 0) != 0) continue;
    for (const std::string& name : names) {
      const std::optional<internal::TemporaryHolder> holder = internal::HolderOfTemporary(file, name);
      if (!holder) continue;
      std::error_code time_ec;
      found[name] = {*holder, UnixSeconds(fs::last_write_time(it->path(), time_ec))};
    }
  }
  return found;
}

// Whether the process `pid` of this host still runs (kill(pid, 0): EPERM means it runs as another user).
bool Runs(int pid) { return pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM); }

}  // namespace

RunStatus ReadRunStatus(const std::string& run_dir) {
  const RunPlan plan = ReadPlanFile(PlanPath(run_dir));
  RunStatus out;
  const std::string host = internal::HostName();
  std::vector<std::string> job_names;
  for (const PlannedJob& job : plan.jobs) job_names.push_back(job.name);
  const std::map<std::string, Temporary> temporaries = JobTemporaries(fs::path(run_dir) / "jobs", job_names);
  std::set<std::pair<std::string, int>> holders;
  std::vector<std::optional<JobState>> states(plan.jobs.size());
  for (std::size_t k = 0; k < plan.jobs.size(); ++k) {
    const PlannedJob& job = plan.jobs[k];
    WorkItemStatus item;
    item.id = job.id;
    item.name = job.name;
    const std::optional<JobStatus> status = ReadJobStatus(plan, run_dir, job);
    const auto temporary = temporaries.find(job.name);
    const bool held =
        temporary != temporaries.end() && (temporary->second.holder.host != host || Runs(temporary->second.holder.pid));
    if (held) {
      // Running now (a failed or stale result beside it is being replaced).
      item.state = WorkState::kRunning;
      item.host = temporary->second.holder.host;
      item.pid = temporary->second.holder.pid;
      item.since_unix_s = temporary->second.since_unix_s;
      holders.insert({item.host, item.pid});
    } else if (status) {
      states[k] = status->state;
      item.state = status->state == JobState::kFailed    ? WorkState::kFailed
                   : status->state == JobState::kOutside ? WorkState::kOutside
                                                         : WorkState::kDone;
      item.reason = status->state == JobState::kFailed ? status->reason : "";
      item.seconds = status->seconds;
      if (status->state == JobState::kDone) {
        out.pace.job_seconds += status->seconds;
        if (status->ended_unix_s > 0) {
          out.pace.first_ended_unix_s = out.pace.first_ended_unix_s > 0
                                            ? std::min(out.pace.first_ended_unix_s, status->ended_unix_s)
                                            : status->ended_unix_s;
          out.pace.last_ended_unix_s = std::max(out.pace.last_ended_unix_s, status->ended_unix_s);
        }
      }
    } else {
      item.state = WorkState::kWaiting;
      item.holder_gone = temporary != temporaries.end();  // on this host, its process gone
    }
    out.jobs_done += item.state == WorkState::kDone;
    out.jobs_outside += item.state == WorkState::kOutside;
    out.jobs_failed += item.state == WorkState::kFailed;
    out.jobs_running += item.state == WorkState::kRunning;
    out.jobs_waiting += item.state == WorkState::kWaiting;
    out.jobs.push_back(item);
  }
  out.pace.workers = static_cast<int>(holders.size());
  if (out.jobs_done > 0 && out.jobs_running + out.jobs_waiting > 0) {
    const double mean = out.pace.job_seconds / out.jobs_done;
    out.pace.seconds_left = mean * (out.jobs_waiting + 0.5 * out.jobs_running) / std::max(1, out.pace.workers);
  } else if (out.jobs_running + out.jobs_waiting == 0) {
    out.pace.seconds_left = 0;
  }

  // The fusion tiles: fused when their file holds the key of the jobs finished now.
  std::error_code ec;
  const fs::path fused = fs::path(run_dir) / "fused";
  std::set<std::string> tile_temporaries;
  for (fs::directory_iterator it(fused, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string file = it->path().filename().string();
    const std::size_t tmp = file.find(".tmp-");  // ".NAME.tmp-PID-N.tile" (AtomicOutput's)
    if (file.size() > 1 && file[0] == '.' && tmp != std::string::npos && tmp > 1) {
      tile_temporaries.insert(file.substr(1, tmp - 1));
    }
  }
  for (const FusionTilePlan& tile : plan.fusion_tiles) {
    WorkItemStatus item;
    item.id = tile.id;
    item.name = tile.name;
    std::vector<int> finished, missing;
    SplitTileJobs(tile, states, &finished, &missing);
    if (missing.empty() && ReadFusedTileKey(FusedTilePath(run_dir, tile)) == FusedTileKey(plan, finished)) {
      item.state = WorkState::kDone;
    } else if (tile_temporaries.count(tile.name) != 0) {
      item.state = WorkState::kRunning;
    }
    out.tiles_fused += item.state == WorkState::kDone;
    out.tiles_running += item.state == WorkState::kRunning;
    out.tiles_waiting += item.state == WorkState::kWaiting;
    out.tiles.push_back(item);
  }

  for (const std::string& name : RunOutputNames()) {
    if (fs::exists(fs::path(run_dir) / name, ec)) out.outputs.push_back(name);
  }
  const bool reported = std::find(out.outputs.begin(), out.outputs.end(), "report.json") != out.outputs.end() &&
                        std::find(out.outputs.begin(), out.outputs.end(), "dsm.tif") != out.outputs.end();
  out.finished = reported && out.jobs_failed == 0 && out.jobs_running == 0 && out.jobs_waiting == 0 &&
                 out.tiles_fused == static_cast<int>(plan.fusion_tiles.size());
  return out;
}

RunStatusRecord StatusRecord(const RunStatus& s) {
  RunStatusRecord r;
  r.state = s.finished ? "finished" : s.failed() ? "failed" : "incomplete";
  const auto some = [](const std::vector<WorkItemStatus>& items) {
    std::vector<WorkItemStatus> out;
    for (const WorkItemStatus& w : items) {
      if (w.state == WorkState::kRunning || w.state == WorkState::kFailed) out.push_back(w);
    }
    return out;
  };
  r.jobs = {static_cast<int>(s.jobs.size()),
            s.jobs_done,
            s.jobs_outside,
            s.jobs_failed,
            s.jobs_running,
            s.jobs_waiting,
            some(s.jobs)};
  r.fusion_tiles = {
      static_cast<int>(s.tiles.size()), s.tiles_fused, 0, 0, s.tiles_running, s.tiles_waiting, some(s.tiles)};
  r.pace = s.pace;
  r.outputs = s.outputs;
  return r;
}

}  // namespace satstereo
