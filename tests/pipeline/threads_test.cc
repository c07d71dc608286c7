// UseThreads: --threads binds OpenCV's pool as well as OpenMP's.

#include "satstereo/pipeline/threads.h"

#include <gtest/gtest.h>

#include <omp.h>
#include <algorithm>

#include <mutex>
#include <opencv2/core.hpp>
#include <set>
#include <thread>

#include "satstereo/core/thread_count.h"

namespace satstereo {
namespace {

// The threads an OpenCV parallel loop of `n` slow items runs on.
int OpenCvThreadsUsed(int n) {
  std::mutex mutex;
  std::set<std::thread::id> ids;
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      const std::lock_guard<std::mutex> lock(mutex);
      ids.insert(std::this_thread::get_id());
    }
  });
  return static_cast<int>(ids.size());
}

TEST(UseThreads, BindsOpenMpAndOpenCv) {
  UseThreads(1);
  EXPECT_EQ(omp_get_max_threads(), 1);
  EXPECT_EQ(cv::getNumThreads(), 1);
  EXPECT_EQ(OpenCvThreadsUsed(64), 1);
  int used = 0;
#pragma omp parallel
  {
#pragma omp atomic
    ++used;
  }
  EXPECT_EQ(used, 1);

  // OpenCV gets at most the hardware's threads (TBB warns past its workers and gains nothing).
  const int hardware = UsableThreadCount(0);
  UseThreads(3);
  EXPECT_EQ(omp_get_max_threads(), 3);
  EXPECT_EQ(cv::getNumThreads(), std::min(3, hardware));
  EXPECT_LE(OpenCvThreadsUsed(64), 3);

  UseThreads(0);  // leaves both as they are
  EXPECT_EQ(omp_get_max_threads(), 3);
  EXPECT_EQ(cv::getNumThreads(), std::min(3, hardware));

  UseThreads(1 << 20);  // capped, with a note
  EXPECT_EQ(omp_get_max_threads(), MaxThreadCount());
  EXPECT_EQ(cv::getNumThreads(), hardware);
}

}  // namespace
}  // namespace satstereo
