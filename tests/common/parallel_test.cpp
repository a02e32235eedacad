// parallelFor: every task once, and the error of the lowest failing task
// whatever the threads' timing.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/parallel.h"

namespace {

using ratvision::parallelFor;

TEST(ParallelFor, RunsEveryTaskExactlyOnceOnAnyThreadCount) {
  for (size_t threads : {1u, 2u, 8u}) {
    for (size_t n : {0u, 1u, 100u}) {
      std::vector<std::atomic<int>> runs(n);
      parallelFor(n, threads, [&](size_t k) { ++runs[k]; });
      for (size_t k = 0; k < n; ++k) EXPECT_EQ(runs[k], 1) << "task " << k << " of " << n << ", " << threads << " threads";
    }
  }
}

TEST(ParallelFor, RethrowsTheLowestFailingTaskNotTheFirstToFail) {
  // Task 3 fails at once, task 1 only after task 3 has failed.
  std::atomic<bool> three_failed{false};
  auto task = [&](size_t k) {
    if (k == 1) {
      while (!three_failed) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      throw std::runtime_error("task 1");
    }
    if (k == 3) {
      three_failed = true;
      throw std::runtime_error("task 3");
    }
  };
  try {
    parallelFor(6, 4, task);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "task 1");
  }
}

TEST(ParallelFor, NoTaskStartsAfterAFailure) {
  std::atomic<size_t> started{0};
  EXPECT_THROW(parallelFor(10, 1,
                           [&](size_t k) {
                             ++started;
                             if (k == 2) throw std::runtime_error("task 2");
                           }),
               std::runtime_error);
  EXPECT_EQ(started, 3u);
}

}  // namespace
