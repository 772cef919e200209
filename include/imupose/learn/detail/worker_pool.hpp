// A fixed set of worker threads for the many short parallel steps of one GP fit (a blocked Cholesky has
// two per block column): parallel_for.hpp starts threads per call, which at M = 500 would cost as much as
// the arithmetic. Training only, never the real-time path.
//
// Determinism: run() hands out task indices, and callers write each result to a slot of its task (or
// reduce per-task partial results in task order afterwards), so the outcome does not depend on the
// number of threads or on scheduling. The worker index passed to the task only selects scratch memory.
#pragma once

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "imupose/learn/detail/parallel_for.hpp"

namespace imupose::detail {

class WorkerPool {
 public:
  /// `threads` in total, the calling thread included (0: hardware concurrency).
  explicit WorkerPool(unsigned threads = 1) : size_(resolve_threads(threads)) {
    for (unsigned w = 1; w < size_; ++w) workers_.emplace_back([this, w] { work(w); });
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : workers_) t.join();
  }

  [[nodiscard]] unsigned size() const noexcept { return size_; }

  /// Runs fn(task, worker) for task in [0, count), worker in [0, size()); returns when all are done.
  /// An exception of a task is rethrown (the one of the lowest task index) after all tasks ended.
  void run(std::size_t count, const std::function<void(std::size_t, unsigned)>& fn) {
    if (count == 0) return;
    errors_.assign(count, nullptr);
    if (size_ == 1 || count == 1) {
      for (std::size_t t = 0; t < count; ++t) run_task(fn, t, 0);
    } else {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        job_ = &fn;
        count_ = count;
        next_.store(0);
        busy_ = static_cast<unsigned>(workers_.size());
        ++generation_;
      }
      wake_.notify_all();
      drain(0);
      std::unique_lock<std::mutex> lock(mutex_);
      done_.wait(lock, [this] { return busy_ == 0; });
      job_ = nullptr;
    }
    for (auto& e : errors_)
      if (e) std::rethrow_exception(e);
  }

 private:
  void run_task(const std::function<void(std::size_t, unsigned)>& fn, std::size_t task, unsigned worker) {
    try {
      fn(task, worker);
    } catch (...) {
      errors_[task] = std::current_exception();
    }
  }

  void drain(unsigned worker) {
    for (std::size_t t = next_++; t < count_; t = next_++) run_task(*job_, t, worker);
  }

  void work(unsigned worker) {
    std::uint64_t seen = 0;
    while (true) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      drain(worker);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        --busy_;
      }
      done_.notify_one();
    }
  }

  unsigned size_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  const std::function<void(std::size_t, unsigned)>* job_ = nullptr;
  std::size_t count_ = 0;
  std::atomic<std::size_t> next_{0};
  unsigned busy_ = 0;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
  std::vector<std::exception_ptr> errors_;
};

}  // namespace imupose::detail
