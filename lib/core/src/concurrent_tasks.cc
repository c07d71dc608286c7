#include "satstereo/core/concurrent_tasks.h"

#include <omp.h>

#include <algorithm>
#include <exception>

namespace satstereo {

void RunConcurrently(const std::vector<std::function<void()>>& tasks, int threads) {
  const int n = static_cast<int>(tasks.size());
  if (n == 0) return;
  if (threads <= 0) threads = omp_get_max_threads();
  threads = std::clamp(threads, 1, n);
  std::vector<std::exception_ptr> errors(tasks.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int k = 0; k < n; ++k) {
    try {
      tasks[static_cast<std::size_t>(k)]();
    } catch (...) {
      errors[static_cast<std::size_t>(k)] = std::current_exception();
    }
  }
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace satstereo
