#pragma once

// The third stage of a run: the plan's fusion tiles, any subset, in any number of processes. Each
// tile reads only the jobs whose points can reach it (FusionTilePlan::jobs) and writes
// fused/NAME.tile under a lock, atomically; a tile already fused from the same jobs is not fused again.

#include <optional>
#include <string>
#include <vector>

#include "satstereo/core/progress.h"
#include "satstereo/core/schema.h"
#include "satstereo/pipeline/job.h"
#include "satstereo/pipeline/plan.h"

namespace satstereo {

struct FuseTilesOptions {
  // A tile whose jobs are not all finished (failed, or not run yet) is refused with the list of the
  // missing jobs; true fuses what exists, and the tile records the jobs it missed.
  bool allow_missing = false;
  std::optional<int> threads;  // unset: the plan's (config.threads); 0: all
  Progress progress;

  bool Check(std::string* why) const;

  // The keys a user sets (`satstereo fuse`'s flags); the callback is not one.
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"allow_missing", "", 0, 0,
                "fuse the jobs that finished when some have not (the tile records the missing ones)"},
          o.allow_missing);
    visit(Field{"threads", "", 0, kUnbounded, "threads of the fusion (OpenMP); default: the plan's; 0: all"},
          o.threads);
  }
};

struct FuseTilesSummary {
  int selected = 0, fused = 0, reused = 0, busy = 0;
  std::vector<int> missing_jobs;  // jobs the fused tiles had to do without (allow_missing)
  FusedTileCounts counts;         // of the tiles fused or reused
  double seconds = 0;
  double peak_rss_mb = 0;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"selected", "", 0, 0, "fusion tiles asked for"}, o.selected);
    visit(Field{"fused", "", 0, 0, "fused here"}, o.fused);
    visit(Field{"reused", "", 0, 0, "fused before, kept"}, o.reused);
    visit(Field{"busy", "", 0, 0, "fused by another worker now"}, o.busy);
    visit(Field{"missing_jobs", "", 0, 0, "jobs the fused tiles had to do without (allow_missing)"}, o.missing_jobs);
    visit(Field{"counts", "", 0, 0, "of the tiles fused or reused"}, o.counts);
    visit(Field{"seconds", "s", 0, 0, "the stage's time"}, o.seconds);
    visit(Field{"peak_rss_mb", "MiB", 0, 0, "of the process"}, o.peak_rss_mb);
  }
};

// Errors: kInvalidInput (an id not in the plan; missing jobs without allow_missing, named), kIo,
// kCancelled.
FuseTilesSummary FuseTiles(const RunPlan& plan, const std::string& run_dir, const std::vector<int>& ids,
                           const FuseTilesOptions& options = {});

std::string FusedTilePath(const std::string& run_dir, const FusionTilePlan& tile);

// The key a fused tile of the plan holds when fused from `used_jobs` (FusionKey plus those ids).
std::string FusedTileKey(const RunPlan& plan, const std::vector<int>& used_jobs);

// The jobs of a tile that hold no finished result yet (failed, or not run), and those that do, from
// the jobs' states by job id (nullopt: no result of this plan).
void SplitTileJobs(const FusionTilePlan& tile, const std::vector<std::optional<JobState>>& states,
                   std::vector<int>* finished, std::vector<int>* missing);

}  // namespace satstereo
