#include "satstereo/core/loop_failure.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <stdexcept>
#include <string>

namespace satstereo {
namespace {

TEST(LoopFailure, AnExceptionOfAnyTypeLeavesTheParallelLoopAndIsRethrownAfterIt) {
  for (const int threads : {1, 2, 4}) {
    LoopFailure failure;
    std::atomic<int> ran{0};
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int k = 0; k < 64; ++k) {
      failure.Run([&] {
        ++ran;
        if (k == 5) throw std::out_of_range("iteration 5");
      });
    }
    EXPECT_TRUE(failure.failed());
    EXPECT_LE(ran.load(), 64);
    try {
      failure.Rethrow();
      ADD_FAILURE() << "nothing rethrown on " << threads << " threads";
    } catch (const std::out_of_range& e) {
      EXPECT_EQ(std::string(e.what()), "iteration 5");
    }
  }
}

TEST(LoopFailure, WithoutAFailureEveryIterationRunsAndNothingIsThrown) {
  LoopFailure failure;
  std::atomic<int> ran{0};
#pragma omp parallel for num_threads(3)
  for (int k = 0; k < 100; ++k) failure.Run([&] { ++ran; });
  EXPECT_FALSE(failure.failed());
  EXPECT_NO_THROW(failure.Rethrow());
  EXPECT_EQ(ran.load(), 100);
}

TEST(LoopFailure, IterationsAfterTheFailureAreSkipped) {
  LoopFailure failure;
  int ran = 0;
  for (int k = 0; k < 10; ++k) {
    failure.Run([&] {
      ++ran;
      if (k == 2) throw 7;  // not even a std::exception
    });
  }
  EXPECT_EQ(ran, 3);
  EXPECT_THROW(failure.Rethrow(), int);
}

}  // namespace
}  // namespace satstereo
