// A version counter that readers can wait on: the LCM side bumps it on every pose, status or skeleton,
// each page stream waits for a new version (or its heartbeat timeout), so no stream polls and all wake
// on shutdown. A source that hands over messages in batches holds the signal for the batch (Batch):
// the batch's bumps make one new version at its end, so the streams wake once per batch, not once per
// message, and never see a version in the middle of one. A stream that sleeps out the rest of its
// display period waits on a second condition that only the shutdown signals.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace imupose::viewer {

class ChangeSignal {
 public:
  void bump() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (held_ > 0) {
        pending_ = true;
        return;
      }
      ++version_;
    }
    cv_.notify_all();
  }

  /// Holds the bumps for its lifetime: if there was any, its end makes one new version and wakes the
  /// waiters once. Nests (the outermost end counts).
  class Batch {
   public:
    explicit Batch(ChangeSignal& signal) : signal_(signal) {
      std::lock_guard<std::mutex> lock(signal_.mutex_);
      ++signal_.held_;
    }
    ~Batch() {
      bool changed = false;
      {
        std::lock_guard<std::mutex> lock(signal_.mutex_);
        changed = --signal_.held_ == 0 && signal_.pending_;
        if (changed) {
          signal_.pending_ = false;
          ++signal_.version_;
        }
      }
      if (changed) signal_.cv_.notify_all();
    }
    Batch(const Batch&) = delete;
    Batch& operator=(const Batch&) = delete;

   private:
    ChangeSignal& signal_;
  };
  /// Wakes every waiter for good; later waits return at once.
  void shut_down() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      shut_down_ = true;
    }
    cv_.notify_all();
    stop_cv_.notify_all();
  }
  [[nodiscard]] bool is_shut_down() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return shut_down_;
  }
  [[nodiscard]] std::uint64_t version() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return version_;
  }
  /// Waits until the version differs from `seen`, shut-down, or `timeout`; returns the version.
  std::uint64_t wait_newer(std::uint64_t seen, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, timeout, [&] { return version_ != seen || shut_down_; });
    return version_;
  }
  /// Sleeps until `deadline` unless shut down first; false when shut down.
  bool sleep_until(std::chrono::steady_clock::time_point deadline) {
    std::unique_lock<std::mutex> lock(mutex_);
    return !stop_cv_.wait_until(lock, deadline, [&] { return shut_down_; });
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::condition_variable stop_cv_;
  std::uint64_t version_ = 0;
  int held_ = 0;          ///< open Batch scopes
  bool pending_ = false;  ///< bumped while held
  bool shut_down_ = false;
};

}  // namespace imupose::viewer
