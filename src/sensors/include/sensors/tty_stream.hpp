// ByteStream over a POSIX path with termios: serial character devices, pseudo-terminals, FIFOs.
#pragma once

#include <string>

#include "sensors/byte_stream.hpp"
#include "sensors/serial_low_latency.hpp"

namespace imupose::sensors {

class TtyStream final : public ByteStream {
 public:
  /// `path`: e.g. /dev/ttyUSB0, a pty slave (or a symlink to one), a FIFO. `baud` is applied when the
  /// path is a terminal (raw 8N1, no flow control, VMIN=0/VTIME=0, and the driver's low-latency mode
  /// where it has one: serial_low_latency.hpp); other files are read as they are.
  explicit TtyStream(std::string path, int baud = 115200);
  ~TtyStream() override;

  [[nodiscard]] std::string name() const override { return "tty:" + path_; }
  void open() override;
  void close() noexcept override;
  [[nodiscard]] bool is_open() const noexcept override { return fd_ >= 0; }
  [[nodiscard]] int fd() const noexcept override { return fd_; }
  std::ptrdiff_t read_some(std::uint8_t* buf, std::size_t n) noexcept override;

  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  /// What the last open() got from the driver's low-latency mode (kUnsupported for non-terminals).
  [[nodiscard]] LowLatency low_latency() const noexcept { return low_latency_; }

 private:
  std::string path_;
  int baud_;
  int fd_ = -1;
  LowLatency low_latency_ = LowLatency::kUnsupported;
};

/// Puts an open terminal fd into raw 8N1 mode at `baud` (throws DeviceError naming `what` on failure).
void configure_raw_tty(int fd, int baud, const std::string& what);

}  // namespace imupose::sensors
