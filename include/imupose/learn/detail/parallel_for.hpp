// Minimal deterministic task parallelism with std::thread for training (never on the real-time path).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace imupose::detail {

inline unsigned resolve_threads(unsigned threads) {
  if (threads == 0) threads = std::max(1U, std::thread::hardware_concurrency());
  return threads;
}

/// Runs fn(task) for task in [0, count) on up to `threads` threads (0: hardware concurrency). Callers
/// write results to per-task slots, so the outcome does not depend on scheduling. An exception thrown by
/// a task is rethrown (the one of the lowest task index) after all threads joined.
template <typename Fn>
void parallel_for(std::size_t count, unsigned threads, Fn&& fn) {
  if (count == 0) return;
  std::vector<std::exception_ptr> errors(count);
  auto run = [&](std::size_t task) {
    try {
      fn(task);
    } catch (...) {
      errors[task] = std::current_exception();
    }
  };
  threads = std::max(1U, std::min<unsigned>(resolve_threads(threads), static_cast<unsigned>(count)));
  if (threads == 1) {
    for (std::size_t t = 0; t < count; ++t) run(t);
  } else {
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> pool;
    pool.reserve(threads);
    for (unsigned k = 0; k < threads; ++k)
      pool.emplace_back([&] {
        for (std::size_t t = next++; t < count; t = next++) run(t);
      });
    for (auto& th : pool) th.join();
  }
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace imupose::detail
