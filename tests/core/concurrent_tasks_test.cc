#include "satstereo/core/concurrent_tasks.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>

namespace satstereo {
namespace {

TEST(RunConcurrently, RunsEveryTaskOnceOnAnyThreadCount) {
  for (const int threads : {1, 2, 5, 0}) {
    std::vector<std::atomic<int>> runs(7);
    std::vector<std::function<void()>> tasks;
    for (std::size_t k = 0; k < runs.size(); ++k) tasks.push_back([&runs, k] { ++runs[k]; });
    RunConcurrently(tasks, threads);
    for (const std::atomic<int>& r : runs) EXPECT_EQ(r.load(), 1) << threads << " threads";
  }
  RunConcurrently({}, 2);  // nothing to run
}

TEST(RunConcurrently, AFailureStopsNoOtherTaskAndTheFirstInOrderIsRethrown) {
  for (const int threads : {1, 3}) {
    std::atomic<int> done{0};
    const std::vector<std::function<void()>> tasks = {
        [&] { ++done; }, [] { throw std::runtime_error("second"); },
        [&] { ++done; }, [] { throw std::logic_error("fourth"); },
        [&] { ++done; },
    };
    try {
      RunConcurrently(tasks, threads);
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "second");
    }
    EXPECT_EQ(done.load(), 3) << threads << " threads";
  }
}

}  // namespace
}  // namespace satstereo
