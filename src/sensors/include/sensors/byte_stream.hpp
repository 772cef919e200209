// The byte-stream seam under serial sensor protocols (RVC): a non-blocking, pollable source of bytes.
//
// Production uses libserialport (SerialPortStream); TtyStream is plain POSIX termios on any path (pty,
// FIFO, character device) for platforms without libserialport and for tests, since libserialport
// refuses pseudo-terminals.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace imupose::sensors {

class ByteStream {
 public:
  virtual ~ByteStream() = default;
  ByteStream() = default;
  ByteStream(const ByteStream&) = delete;
  ByteStream& operator=(const ByteStream&) = delete;

  [[nodiscard]] virtual std::string name() const = 0;
  /// Opens (or re-opens) the device, configured and non-blocking. Throws DeviceError with the reason.
  virtual void open() = 0;
  virtual void close() noexcept = 0;
  [[nodiscard]] virtual bool is_open() const noexcept = 0;
  /// Pollable descriptor (POLLIN), -1 when closed.
  [[nodiscard]] virtual int fd() const noexcept = 0;
  /// Reads up to n bytes without blocking. Returns the count (> 0), 0 when nothing is available, or
  /// -1 when the device failed or went away (then the caller closes and re-opens with backoff); errno
  /// is preserved for the log line.
  virtual std::ptrdiff_t read_some(std::uint8_t* buf, std::size_t n) noexcept = 0;
};

}  // namespace imupose::sensors
