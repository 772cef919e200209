// A version counter that readers can wait on: the LCM side bumps it on every pose, status or skeleton,
// each page stream waits for a new version (or its heartbeat timeout), so no stream polls and all wake
// on shutdown. A stream that sleeps out its display period waits on a second condition that only the
// shutdown signals, so poses arriving faster than the display rate do not wake it for nothing.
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
      ++version_;
    }
    cv_.notify_all();
  }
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
  bool shut_down_ = false;
};

}  // namespace imupose::viewer
