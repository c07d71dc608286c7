#include "satstereo/pipeline/threads.h"

#include <omp.h>

#include <algorithm>
#include <opencv2/core.hpp>
#include <string>

#include "satstereo/core/log.h"
#include "satstereo/core/thread_count.h"

namespace satstereo {

void UseThreads(int requested) {
  if (requested <= 0) return;
  std::string note;
  const int threads = UsableThreadCount(requested, &note);
  if (!note.empty()) LogInfo(note);  // what was asked is done as well as it can be: not a warning
  omp_set_num_threads(threads);
  // OpenCV's TBB backend gains nothing past the hardware's threads and warns on stderr (under -q too)
  // when asked for more workers than its limit.
  cv::setNumThreads(std::min(threads, UsableThreadCount(0)));
}

}  // namespace satstereo
