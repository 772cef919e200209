// The seam between poseserver's loop and every sensor input (serial RVC, tty, HID, replay, LCM log).
//
// A source owns its transport and parser. The daemon's single poll() loop asks each source for a
// pollable fd (or a timeout when it has none, e.g. hidapi) and calls read_available() when it may have
// data; the source appends parsed samples and never throws or blocks there. open() may throw
// DeviceError (the daemon then retries with backoff); a source that loses its device reports it through
// state() and is re-opened by the daemon.
#pragma once

#include "imupose/sensors/site_sample.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace imupose::sensors {

/// Per-source counters (published in imupose.status_t).
struct SourceCounters {
  std::uint64_t bytes = 0;            ///< raw bytes (or reports) received
  std::uint64_t packets = 0;          ///< packets/reports parsed and accepted
  std::uint64_t corrupt_packets = 0;  ///< checksum/CRC/length/descriptor mismatches
  std::uint64_t skipped_bytes = 0;    ///< bytes discarded while resynchronising
  std::uint64_t read_errors = 0;      ///< transport errors (EIO, disconnect)
  std::uint64_t reconnects = 0;       ///< successful re-opens after a loss
  std::uint64_t lost_packets = 0;     ///< packets missing on the wire (gaps in a packet counter), if known
};

enum class SourceState { kClosed, kOpen, kLost };

class SensorSource {
 public:
  virtual ~SensorSource() = default;
  SensorSource() = default;
  SensorSource(const SensorSource&) = delete;
  SensorSource& operator=(const SensorSource&) = delete;

  /// Human-readable identity for logs, e.g. "rvc:/dev/ttyUSB0".
  [[nodiscard]] virtual std::string name() const = 0;
  /// Opens and configures the device. Throws DeviceError with the reason.
  virtual void open() = 0;
  /// Closes the device; safe to call when closed.
  virtual void close() noexcept = 0;
  [[nodiscard]] virtual SourceState state() const noexcept = 0;
  /// File descriptor to poll for POLLIN, or -1 if the source must be polled by timeout.
  [[nodiscard]] virtual int fd() const noexcept = 0;
  /// Longest the loop may wait before calling read_available() again (ms); -1: only when fd is ready.
  [[nodiscard]] virtual int poll_timeout_ms() const noexcept { return -1; }
  /// Reads what is available without blocking, appends parsed samples to `out`. Never throws; on a
  /// transport failure the state becomes kLost.
  virtual void read_available(std::vector<SiteSample>& out) noexcept = 0;
  [[nodiscard]] virtual SourceCounters counters() const noexcept = 0;
  /// True once the input has ended for good (a replay without loop that emitted its last record); a
  /// device never ends, it may only be lost.
  [[nodiscard]] virtual bool finished() const noexcept { return false; }
};

}  // namespace imupose::sensors
