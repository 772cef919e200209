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
  ///
  /// The caller works on the tasks too and returns as soon as every task has finished: it waits only
  /// for a worker that is inside a task, never for one that has not woken up yet (on a loaded machine
  /// a wake-up can take a whole scheduler time slice, far longer than the tasks of one block step).
  /// A worker that wakes after the run ended finds the run's claim counter moved on and does nothing.
  void run(std::size_t count, const std::function<void(std::size_t, unsigned)>& fn) {
    if (count == 0) return;
    errors_.assign(count, nullptr);
    if (size_ == 1 || count == 1) {
      for (std::size_t t = 0; t < count; ++t) run_task(fn, t, 0);
    } else {
      std::uint64_t generation = 0;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        job_ = &fn;
        count_ = count;
        finished_.store(0);
        generation = ++generation_;
        claims_.store(claim_word(generation, 0));
      }
      wake_.notify_all();
      drain(generation, fn, count, 0);
      std::unique_lock<std::mutex> lock(mutex_);
      done_.wait(lock, [&] { return finished_.load() == count; });
      job_ = nullptr;
    }
    for (auto& e : errors_)
      if (e) std::rethrow_exception(e);
  }

 private:
  // claims_ holds the run's generation (low 32 bits of it) in its high half and the next unclaimed task
  // in its low half, so that a claim is valid only for the run it was meant for.
  static std::uint64_t claim_word(std::uint64_t generation, std::uint64_t task) noexcept {
    return (generation << 32) | task;
  }

  /// The next unclaimed task of run `generation`, or false when all are claimed or that run is over.
  bool claim(std::uint64_t generation, std::size_t count, std::size_t& task) noexcept {
    std::uint64_t word = claims_.load();
    while (true) {
      if ((word >> 32) != (generation & 0xffffffffU)) return false;
      const std::uint64_t next = word & 0xffffffffU;
      if (next >= count) return false;
      if (claims_.compare_exchange_weak(word, word + 1)) {
        task = static_cast<std::size_t>(next);
        return true;
      }
    }
  }

  void run_task(const std::function<void(std::size_t, unsigned)>& fn, std::size_t task, unsigned worker) {
    try {
      fn(task, worker);
    } catch (...) {
      errors_[task] = std::current_exception();
    }
  }

  void drain(std::uint64_t generation, const std::function<void(std::size_t, unsigned)>& fn,
             std::size_t count, unsigned worker) {
    std::size_t task = 0;
    while (claim(generation, count, task)) {
      run_task(fn, task, worker);
      if (finished_.fetch_add(1) + 1 == count) {
        std::lock_guard<std::mutex> lock(mutex_);
        done_.notify_one();
      }
    }
  }

  void work(unsigned worker) {
    std::uint64_t seen = 0;
    while (true) {
      const std::function<void(std::size_t, unsigned)>* job = nullptr;
      std::size_t count = 0;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
        job = job_;
        count = count_;
      }
      // job may belong to a run that has already ended: then no claim succeeds and it is not called.
      if (job != nullptr) drain(seen, *job, count, worker);
    }
  }

  unsigned size_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  const std::function<void(std::size_t, unsigned)>* job_ = nullptr;
  std::size_t count_ = 0;
  std::atomic<std::uint64_t> claims_{0};
  std::atomic<std::size_t> finished_{0};
  std::uint64_t generation_ = 0;
  bool stop_ = false;
  std::vector<std::exception_ptr> errors_;
};

}  // namespace imupose::detail
