// Frame assembly across sensors with independent clocks.
//
// Each site keeps its latest sample. A frame is taken either at a fixed output rate (host clock) or on
// the arrival of a chosen master site's sample (then the frame time is that sample's time, which also
// works for as-fast-as-possible replays in recorded time). Per site the frame carries the sample age
// (frame time - sample time). A site older than `degraded_us` marks the frame degraded; its last value
// is held, but only up to `hold_us`: past that (or before the first sample) the site is missing and
// the frame is not usable for estimation. Allocation-free after construction.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "sensors/sensor_source.hpp"

namespace imupose::server {

struct AssembledFrame {
  std::int64_t frame_time = 0;             ///< when the frame was taken (clock of the samples)
  std::int64_t newest_utime = 0;           ///< newest sample used
  std::int64_t newest_arrival = 0;         ///< host time the newest sample was read (latency start)
  Eigen::Matrix3Xd ypr;                    ///< 3 x sites, radians (held values for degraded sites)
  std::vector<std::int64_t> sample_utime;  ///< per site, 0 when never received
  std::vector<std::int32_t> age_us;        ///< per site (saturated), -1 when never received
  std::uint32_t degraded_mask = 0;         ///< older than degraded_us, or missing
  std::uint32_t missing_mask = 0;          ///< older than hold_us, or never received
  std::uint32_t held_mask = 0;             ///< value is not fresh (no new sample since the previous frame)
  [[nodiscard]] bool usable() const noexcept { return missing_mask == 0; }
};

class FrameAssembler {
 public:
  struct Settings {
    int sites = 0;
    std::int64_t degraded_us = 50000;
    std::int64_t hold_us = 500000;
  };
  explicit FrameAssembler(const Settings& s);

  /// Records a sample (ignored if its site is out of range or its time is older than the held one).
  /// `arrival_us`: host time it was read.
  void add(const SiteSample& s, std::int64_t arrival_us) noexcept;
  /// Fills `out` (pre-sized by make_frame()) for `frame_time`. Returns out.usable().
  bool assemble(std::int64_t frame_time, AssembledFrame& out) noexcept;
  /// A frame buffer sized for this assembler (allocates: call at start-up).
  [[nodiscard]] AssembledFrame make_frame() const;
  /// Forgets all samples (e.g. after a config reload).
  void clear() noexcept;

  [[nodiscard]] int sites() const noexcept { return settings_.sites; }
  [[nodiscard]] const Settings& settings() const noexcept { return settings_; }
  /// Time of the latest sample of a site (0: none).
  [[nodiscard]] std::int64_t sample_utime(int site) const noexcept;
  /// Host time the latest sample of a site was read (0: none).
  [[nodiscard]] std::int64_t arrival_us(int site) const noexcept;

 private:
  Settings settings_;
  Eigen::Matrix3Xd ypr_;
  std::vector<std::int64_t> utime_;
  std::vector<std::int64_t> arrival_;
  std::vector<std::uint8_t> fresh_;
};

/// Fixed-rate frame clock: frames at t0 + k * period. If the loop falls behind by more than one period
/// the missed ticks are skipped (counted), never bunched.
class RateTimer {
 public:
  RateTimer(double rate_hz, std::int64_t t0) noexcept;
  /// True (and advances) when a frame is due at `now`.
  bool due(std::int64_t now) noexcept;
  /// Microseconds until the next frame (>= 0).
  [[nodiscard]] std::int64_t until_next(std::int64_t now) const noexcept;
  [[nodiscard]] std::int64_t next() const noexcept { return next_; }
  [[nodiscard]] std::uint64_t skipped() const noexcept { return skipped_; }
  [[nodiscard]] std::int64_t period_us() const noexcept { return period_us_; }

 private:
  std::int64_t period_us_;
  std::int64_t next_;
  std::uint64_t skipped_ = 0;
};

}  // namespace imupose::server
