// Replays recorded site samples: the raw sensor log (`utime,site,yaw,pitch,roll`, what posesynth writes
// and the daemon records) or imupose.sensor_frame_t messages from an LCM log, at recorded speed,
// scaled, or as fast as possible.
//
// Timing: at speed s > 0 record i is due at t_start + (utime_i - utime_0) / s on the injected clock
// and is emitted with that host time as its utime (so ages and timeouts mean the same as for live
// sensors). At speed 0 records are emitted as fast as the loop runs, in batches, with their recorded
// utime: pair that with `trigger: master` so frames follow recorded time. No fd: the loop polls by
// timeout (poll_timeout_ms()).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "sensors/clock.hpp"
#include "sensors/sensor_source.hpp"

namespace imupose::sensors {

struct ReplayRecord {
  std::int64_t utime = 0;  ///< recorded time (us), non-decreasing
  int site = -1;           ///< index into the configured sites
  Eigen::Vector3d ypr{0, 0, 0};
};

/// Reads a raw sensor log CSV: header `utime,site,yaw,pitch,roll` (angles in radians, site by name).
/// Only sites in `sites` are kept (mapped to their index; empty names are not served); rows of other
/// sites are skipped. Throws FormatError naming file and line (bad number, decreasing utime, missing
/// column), and naming the site when a site of `sites` has no rows (it would never be served).
std::vector<ReplayRecord> load_sensor_log_csv(const std::string& path, const std::vector<std::string>& sites);

/// Reads imupose.sensor_frame_t events of `channel` from an LCM log file; a site is emitted when its
/// sample_utime changes (a held value is not a new sample). Throws FormatError / DeviceError, also
/// naming a site of `sites` without samples.
std::vector<ReplayRecord> load_sensor_frames_lcm_log(const std::string& path, const std::string& channel,
                                                     const std::vector<std::string>& sites);

class ReplaySource final : public SensorSource {
 public:
  /// speed: 1 = recorded speed, 2 = twice as fast, 0 = as fast as possible. loop: restart at the end
  /// (times keep increasing); a pass lasts at least kMinLoopPassUs of host time. Throws
  /// InvalidArgument on an empty record list, a negative speed, or loop at speed 0 (endless busy work).
  ReplaySource(std::string name, std::vector<ReplayRecord> records, double speed, bool loop,
               const Clock& clock = SystemClock::instance());

  [[nodiscard]] std::string name() const override { return name_; }
  void open() override;
  void close() noexcept override { state_ = SourceState::kClosed; }
  [[nodiscard]] SourceState state() const noexcept override { return state_; }
  [[nodiscard]] int fd() const noexcept override { return -1; }
  [[nodiscard]] int poll_timeout_ms() const noexcept override;
  void read_available(std::vector<SiteSample>& out) noexcept override;
  [[nodiscard]] SourceCounters counters() const noexcept override { return counters_; }

  /// True once every record was emitted (never when looping).
  [[nodiscard]] bool finished() const noexcept override { return finished_; }
  /// Host time record `next` is due (speed > 0).
  [[nodiscard]] std::int64_t next_due() const noexcept;
  /// Records emitted per read_available() call at speed 0.
  static constexpr std::size_t kBatch = 64;
  /// Shortest host time one pass of a looping replay takes: a one-row log with `loop: 1` would
  /// otherwise repeat every microsecond (about 1.4 million samples per second).
  static constexpr std::int64_t kMinLoopPassUs = 10000;

 private:
  std::string name_;
  std::vector<ReplayRecord> records_;
  double speed_;
  bool loop_;
  const Clock* clock_;
  SourceState state_ = SourceState::kClosed;
  SourceCounters counters_{};
  std::size_t next_ = 0;
  std::int64_t t_start_ = 0;      // host time of record 0 (of the current pass)
  std::int64_t pass_offset_ = 0;  // recorded-time offset added per loop pass
  std::int64_t span_ = 0;         // recorded duration of one pass + one mean period
  bool finished_ = false;
};

}  // namespace imupose::sensors
