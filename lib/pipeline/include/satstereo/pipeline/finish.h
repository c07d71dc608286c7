#pragma once

// The last stage of a run: the fused tiles assembled into the COG mosaics (dsm.tif, labels.tif,
// count.tif, spread.tif, filled.tif), with the flat regions levelled across tiles; cloud.ply streamed
// job by job; preview.png; report.json and config.effective.json. One fused tile is in memory at a
// time; the outputs are staged and moved into place together.

#include <map>
#include <string>
#include <vector>

#include "satstereo/core/progress.h"
#include "satstereo/core/schema.h"
#include "satstereo/pipeline/job_status.h"
#include "satstereo/pipeline/pipeline_summary.h"
#include "satstereo/pipeline/plan.h"

namespace satstereo {

struct FinishOptions {
  // A fusion tile that is missing (or fused from other jobs than those finished now) is refused with
  // its name; true leaves its cells empty and the report lists it.
  bool allow_missing = false;
  Progress progress;
  // The statuses of this process's jobs by job id (the report then says which were reused); empty:
  // as the job folders hold them.
  std::vector<JobStatus> job_statuses;
  // Wall seconds of the earlier stages when one process ran them ("tiles": the jobs, "fusion"), and
  // since the run began; without them the report gives the jobs' summed seconds.
  std::map<std::string, double> seconds;
  double seconds_before = 0;

  // The keys a user sets (`satstereo finish`'s flags); what one process hands from its earlier stages
  // is not one.
  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"allow_missing", "", 0, 0, "leave the cells of missing fusion tiles empty (the report lists them)"},
          o.allow_missing);
  }
};

// Errors: kInvalidInput (missing fusion tiles, named), kIo, kCancelled.
PipelineSummary FinishRun(const RunPlan& plan, const std::string& run_dir, const FinishOptions& options = {});

// The files a finished run holds, in the order they are moved into place.
const std::vector<std::string>& RunOutputNames();

}  // namespace satstereo
