// What wakes the daemon's loop besides its sources and LCM: a signalfd for SIGINT/SIGTERM (stop),
// SIGHUP (reload) and SIGUSR1 (calibrate), and an eventfd through which other threads (or tests) post
// stop/reload/calibrate requests. The signals must be blocked in every thread first
// (block_server_signals(), server.hpp), so that only the signalfd sees them.
#pragma once

#include <signal.h>

#include <atomic>
#include <cstdint>

namespace imupose::server {

/// SIGINT, SIGTERM, SIGHUP, SIGUSR1: the signals the daemon handles.
sigset_t server_signal_set() noexcept;

/// The requests posted since the loop last looked.
struct LoopRequests {
  bool stop = false;
  bool reload = false;
  bool calibrate = false;
  double calibration_s = 0.0;  ///< with `calibrate`: the requested duration (0: the configured one)
};

class LoopWakeup {
 public:
  /// `with_signals`: also create the signalfd. Throws DeviceError when a descriptor cannot be created.
  explicit LoopWakeup(bool with_signals);
  ~LoopWakeup();
  LoopWakeup(const LoopWakeup&) = delete;
  LoopWakeup& operator=(const LoopWakeup&) = delete;

  /// The signalfd to poll, -1 without signal handling.
  [[nodiscard]] int signal_fd() const noexcept { return signal_fd_; }
  /// The eventfd to poll.
  [[nodiscard]] int request_fd() const noexcept { return event_fd_; }

  /// Thread-safe: post a request and wake the loop.
  void request_stop() noexcept;
  void request_reload() noexcept;
  void request_calibration(double duration_s) noexcept;

  /// The next pending signal's number, 0 when none is pending.
  int next_signal() noexcept;
  /// Drains the eventfd and takes the pending requests.
  LoopRequests take_requests() noexcept;

 private:
  static constexpr std::uint64_t kStop = 1;
  static constexpr std::uint64_t kReload = 2;
  static constexpr std::uint64_t kCalibrate = 4;
  void post(std::uint64_t request) noexcept;

  int signal_fd_ = -1;
  int event_fd_ = -1;
  std::atomic<std::uint64_t> requests_{0};
  std::atomic<double> calibration_s_{0.0};
};

}  // namespace imupose::server
