#pragma once

// What a plan will cost before it runs (satstereo plan --dry-run): the jobs that will match (those
// whose left view sees their tile; the others end at once as "outside"), the memory of a worker with
// one job in flight, and the run's core-seconds. The memory adds what a job holds at its peak: the
// libraries, the matcher's strip budget, SIFT's block and the crops with their maps and points. The
// time scales the cost measured on the city preset by the tiles' area (README, "City scale": 1.86
// core-seconds per job of 768 px); a scene of wider height range matches more disparities per pixel,
// so take it as the order of the run, not its minute.

#include "satstereo/core/schema.h"
#include "satstereo/pipeline/plan.h"

namespace satstereo {

struct RunEstimate {
  int jobs = 0, jobs_outside = 0, fusion_tiles = 0;
  double worker_mb = 0;     // one worker, one job in flight
  double core_seconds = 0;  // the jobs that will match
  // The wall time on `cores` cores, one job per core.
  double WallSeconds(int cores) const { return cores > 0 ? core_seconds / cores : core_seconds; }

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"jobs", "", 0, 0, "the plan's"}, o.jobs);
    visit(Field{"jobs_outside", "", 0, 0, "jobs whose left view does not see their tile"}, o.jobs_outside);
    visit(Field{"fusion_tiles", "", 0, 0, "the plan's"}, o.fusion_tiles);
    visit(Field{"worker_mb", "MiB", 0, 0, "one worker, one job in flight"}, o.worker_mb);
    visit(Field{"core_seconds", "s", 0, 0, "the jobs that will match"}, o.core_seconds);
  }
};

RunEstimate EstimateRun(const RunPlan& plan);

}  // namespace satstereo
