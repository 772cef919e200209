// One BNO08x in UART-RVC mode on one body site, over any ByteStream (libserialport, tty, pty, FIFO).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "imupose/sensors/rvc_parser.hpp"
#include "sensors/byte_stream.hpp"
#include "sensors/clock.hpp"
#include "sensors/sensor_source.hpp"

namespace imupose::sensors {

class RvcSource final : public SensorSource {
 public:
  /// `clock` stamps each packet with its host receive time (must outlive the source).
  RvcSource(std::unique_ptr<ByteStream> stream, int site, const Clock& clock = SystemClock::instance());
  ~RvcSource() override;

  [[nodiscard]] std::string name() const override { return "rvc:" + stream_->name(); }
  void open() override;
  void close() noexcept override;
  [[nodiscard]] SourceState state() const noexcept override { return state_; }
  [[nodiscard]] int fd() const noexcept override { return stream_->fd(); }
  void read_available(std::vector<SiteSample>& out) noexcept override;
  [[nodiscard]] SourceCounters counters() const noexcept override;

  [[nodiscard]] const RvcParserCounters& parser_counters() const noexcept { return parser_.counters(); }
  /// errno of the read failure that made the source kLost (0 otherwise), for the log line.
  [[nodiscard]] int last_errno() const noexcept { return last_errno_; }
  /// Host time (clock) of the last byte of the most recent accepted packet (benchmarks: latency start).
  [[nodiscard]] std::int64_t last_packet_utime() const noexcept { return last_packet_utime_; }

 private:
  std::unique_ptr<ByteStream> stream_;
  int site_;
  const Clock* clock_;
  RvcParser parser_;
  SourceState state_ = SourceState::kClosed;
  std::uint64_t read_errors_ = 0;
  std::uint64_t reconnects_ = 0;
  bool was_open_ = false;
  int last_errno_ = 0;
  std::int64_t last_packet_utime_ = 0;
  std::array<std::uint8_t, 512> buf_{};
};

}  // namespace imupose::sensors
