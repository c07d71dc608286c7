#include "satstereo/pipeline/threads.h"

#include <omp.h>

#include <opencv2/core.hpp>
#include <string>

#include "satstereo/core/log.h"
#include "satstereo/core/thread_count.h"

namespace satstereo {

void UseThreads(int requested) {
  if (requested <= 0) return;
  std::string note;
  const int threads = UsableThreadCount(requested, &note);
  if (!note.empty()) LogWarning(note);
  omp_set_num_threads(threads);
  cv::setNumThreads(threads);
}

}  // namespace satstereo
