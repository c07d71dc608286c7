#pragma once

// Independent pieces of work (a run's output files, for example) run side by side.

#include <functional>
#include <vector>

namespace satstereo {

// Runs every task once on up to `threads` threads (0: OpenMP's count). A task starts when a thread is
// free, in the order given: put the longest first. A task that throws stops no other; once all have
// run, the exception of the first task (in the given order) that threw is rethrown.
void RunConcurrently(const std::vector<std::function<void()>>& tasks, int threads = 0);

}  // namespace satstereo
