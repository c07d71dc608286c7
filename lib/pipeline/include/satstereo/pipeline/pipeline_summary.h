#pragma once

// What a finished run counts (FinishRun's and RunPipeline's summary, and report.json's figures).

#include <cstdint>
#include <string>

#include "satstereo/core/schema.h"

namespace satstereo {

struct PipelineSummary {
  int jobs = 0, done = 0, failed = 0, outside = 0, reused = 0;
  std::int64_t points = 0;
  double completeness = 0;  // share of the grid's cells with a height
  std::string report;       // path of report.json
  double seconds = 0;

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"jobs", "", 0, 0, "the plan's"}, o.jobs);
    visit(Field{"done", "", 0, 0, "jobs with points"}, o.done);
    visit(Field{"failed", "", 0, 0, "jobs that failed"}, o.failed);
    visit(Field{"outside", "", 0, 0, "jobs whose pair does not see the tile"}, o.outside);
    visit(Field{"reused", "", 0, 0, "jobs finished by an earlier run"}, o.reused);
    visit(Field{"points", "", 0, 0, "points fused"}, o.points);
    visit(Field{"completeness", "", 0, 0, "share of the grid's cells with a height"}, o.completeness);
    visit(Field{"report", "", 0, 0, "path of report.json"}, o.report);
    visit(Field{"seconds", "s", 0, 0, "the stage's time"}, o.seconds);
  }
};

}  // namespace satstereo
