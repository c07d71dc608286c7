#pragma once

// Matching in strips of rows, for both matchers: each strip computed on its rows and the overlap above
// and below, the strips in parallel (the strips do not depend on the thread count, so neither does
// the result), and what each found summed into the match's summary.

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <vector>

#include "satstereo/core/loop_failure.h"
#include "satstereo/core/progress.h"
#include "satstereo/sgm/sgm.h"

namespace satstereo::internal {

inline double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// What one strip found: its rejections and its thread-seconds (census and costs, the sweeps before
// the last, the last with the winners).
struct StripResult {
  std::int64_t lr_rejected = 0;
  std::int64_t uniqueness_rejected = 0;
  std::int64_t range_end_rejected = 0;
  double seconds_costs = 0, seconds_forward = 0, seconds_backward = 0;
  void AddTo(MatchSummary* s) const {
    s->lr_rejected += lr_rejected;
    s->uniqueness_rejected += uniqueness_rejected;
    s->range_end_rejected += range_end_rejected;
    s->thread_seconds_costs += seconds_costs;
    s->thread_seconds_forward += seconds_forward;
    s->thread_seconds_backward += seconds_backward;
  }
};

// Runs strip(a, b, y0, y1) for output rows [y0, y1) of `tile_rows`, computed on [a, b) (`overlap`
// rows more on each side), on `concurrent` threads; reports progress; the first exception of any
// strip stops the others and is thrown here. Adds the strips' results to *summary.
template <class Strip>
void MatchStrips(int height, int tile_rows, int overlap, int concurrent, const Progress& progress, Strip strip,
                 MatchSummary* summary) {
  const int strips = (height + tile_rows - 1) / tile_rows;
  std::vector<StripResult> results(strips);
  LoopFailure failure;
  std::atomic<int> done{0};
#pragma omp parallel for schedule(dynamic, 1) num_threads(concurrent)
  for (int s = 0; s < strips; ++s)
    failure.Run([&] {
      const int y0 = s * tile_rows, y1 = std::min(height, y0 + tile_rows);
      const int a = std::max(0, y0 - overlap), b = std::min(height, y1 + overlap);
      results[s] = strip(a, b, y0, y1);
      const int finished = ++done;
      if (omp_get_thread_num() == 0) progress.Report(static_cast<double>(finished) / strips, "matching");
    });
  failure.Rethrow();
  for (const StripResult& r : results) r.AddTo(summary);
}

}  // namespace satstereo::internal
