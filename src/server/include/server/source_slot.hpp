// One configured sensor input in the daemon's loop: its source, the global sites it serves, and its
// reconnect policy. A source that fails to open, or is lost while open, is closed and re-opened with
// exponential backoff (timeouts.reconnect_min .. reconnect_max); each outage is logged once.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sensors/sensor_source.hpp"
#include "server/config.hpp"

namespace spdlog {
class logger;
}

namespace imupose::server {

/// Delay before the next open attempt: reconnect_min after a loss or a first failure, doubling with
/// each further failure up to reconnect_max; back to the start after a successful open.
class ReconnectBackoff {
 public:
  explicit ReconnectBackoff(const TimeoutConfig& timeouts) noexcept
      : min_us_(timeouts.reconnect_min_us), max_us_(timeouts.reconnect_max_us) {}
  /// An open attempt failed: the delay until the next one.
  std::int64_t after_failure() noexcept {
    delay_us_ = delay_us_ == 0 ? min_us_ : std::min(2 * delay_us_, max_us_);
    return delay_us_;
  }
  /// An open source was lost: the delay until the first attempt.
  std::int64_t after_loss() noexcept {
    delay_us_ = min_us_;
    return delay_us_;
  }
  void reset() noexcept { delay_us_ = 0; }

 private:
  std::int64_t min_us_;
  std::int64_t max_us_;
  std::int64_t delay_us_ = 0;
};

class SourceSlot {
 public:
  /// `sites`: the global site indices the source serves (status_t lists them by name).
  SourceSlot(std::unique_ptr<sensors::SensorSource> source, std::vector<int> sites,
             const TimeoutConfig& timeouts);

  [[nodiscard]] sensors::SensorSource& source() noexcept { return *source_; }
  [[nodiscard]] const sensors::SensorSource& source() const noexcept { return *source_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] const std::vector<int>& sites() const noexcept { return sites_; }
  /// When a closed source is tried again (host time, µs).
  [[nodiscard]] std::int64_t next_retry() const noexcept { return next_retry_; }

  /// Opens the source; on failure logs the first failure of an outage and schedules the next attempt.
  void try_open(std::int64_t now, spdlog::logger& log);
  /// Once per loop round: a lost source is closed (logged once) and retried after reconnect_min; a
  /// closed one whose retry time has come is opened again.
  void keep_connected(std::int64_t now, spdlog::logger& log);
  /// Logs the final counters (once) and closes the source (shutdown, reload).
  void close(const char* why, spdlog::logger& log);
  /// Packets per second over the `dt_s` since the previous call (status_t.packet_rate_hz).
  double packet_rate_hz(double dt_s) noexcept;
  /// What status_t.sensor_state reports: 1 open; 2 lost (reconnecting) from a loss or a failed open
  /// until the next successful open (the source itself is closed meanwhile, so its own state would say
  /// "closed" and a monitor would never see the outage); 0 closed or ended (a finished replay).
  [[nodiscard]] std::int8_t status_state() const noexcept;
  /// Logs `replay_finished` once when the source has ended; true from then on.
  bool note_finished(spdlog::logger& log);

 private:
  std::unique_ptr<sensors::SensorSource> source_;
  std::string name_;
  std::vector<int> sites_;
  ReconnectBackoff backoff_;
  std::int64_t next_retry_ = 0;
  bool failing_logged_ = false;  // the current outage has been logged
  bool ever_open_ = false;
  bool closed_logged_ = false;  // final counters logged (shutdown/reload)
  bool reconnecting_ = false;   // lost or failed to open, retrying with backoff
  bool finished_logged_ = false;
  std::uint64_t packets_at_rate_ = 0;
};

}  // namespace imupose::server
