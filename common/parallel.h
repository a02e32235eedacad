#pragma once

// Independent tasks on a few threads, with one answer: each task writes
// only its own results, and when tasks fail the error rethrown is the one of
// the lowest-numbered failing task, whatever the thread count. Tasks are
// handed out in order, so every task below one that has started runs to its
// end; no task starts after a failure.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <future>
#include <vector>

namespace ratvision {

template <class F>
void parallelFor(size_t n, size_t threads, F&& task) {
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::vector<std::exception_ptr> errors(n);
  auto worker = [&] {
    for (size_t k = next++; k < n && !failed; k = next++) {
      try {
        task(k);
      } catch (...) {
        errors[k] = std::current_exception();
        failed = true;
      }
    }
  };
  const size_t n_threads = std::max<size_t>(1, std::min(threads, n));
  std::vector<std::future<void>> workers;
  for (size_t t = 1; t < n_threads; ++t) workers.push_back(std::async(std::launch::async, worker));
  worker();
  for (auto& w : workers) w.get();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace ratvision
