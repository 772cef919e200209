// Time source of the daemon and its sensor inputs, injectable so that timing logic (replay schedule,
// frame rate, ages, timeouts, backoff) is tested without sleeping.
#pragma once

#include <cstdint>
#include <ctime>

namespace imupose::sensors {

class Clock {
 public:
  virtual ~Clock() = default;
  Clock() = default;
  Clock(const Clock&) = delete;
  Clock& operator=(const Clock&) = delete;
  /// Microseconds. The system clock is wall time (LCM's utime convention, comparable with logs).
  [[nodiscard]] virtual std::int64_t now_us() const noexcept = 0;
};

/// CLOCK_REALTIME in microseconds since the Unix epoch (what LCM tools expect in utime fields).
class SystemClock final : public Clock {
 public:
  [[nodiscard]] std::int64_t now_us() const noexcept override {
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
  }
  /// The process-wide instance.
  static SystemClock& instance() noexcept {
    static SystemClock clock;
    return clock;
  }
};

/// A clock the test moves by hand.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(std::int64_t t0 = 0) : t_(t0) {}
  [[nodiscard]] std::int64_t now_us() const noexcept override { return t_; }
  void set(std::int64_t t) noexcept { t_ = t; }
  void advance(std::int64_t dt) noexcept { t_ += dt; }

 private:
  std::int64_t t_;
};

}  // namespace imupose::sensors
