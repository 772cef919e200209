// ByteStream over libserialport (the production serial transport): by port name or by USB serial
// number, 115200 8N1 raw by default, in the driver's low-latency mode where it has one.
#pragma once

#include <string>
#include <vector>

#include "sensors/byte_stream.hpp"

struct sp_port;

namespace imupose::sensors {

struct SerialPortInfo {
  std::string name;         ///< e.g. /dev/ttyUSB0
  std::string description;  ///< libserialport's description
  std::string usb_serial;   ///< empty when not USB
  int usb_vid = -1;
  int usb_pid = -1;
};

/// What libserialport enumerates (for --list-devices and for selection by serial number).
std::vector<SerialPortInfo> list_serial_ports();

class SerialPortStream final : public ByteStream {
 public:
  struct Selector {
    std::string port;        ///< port name (/dev/ttyUSB0); used when usb_serial is empty
    std::string usb_serial;  ///< select the USB port whose serial number matches (re-resolved on open)
  };
  explicit SerialPortStream(Selector selector, int baud = 115200);
  ~SerialPortStream() override;

  [[nodiscard]] std::string name() const override;
  /// Throws DeviceError: no port of that name / serial number, open or configuration failure.
  void open() override;
  void close() noexcept override;
  [[nodiscard]] bool is_open() const noexcept override { return port_ != nullptr; }
  [[nodiscard]] int fd() const noexcept override { return fd_; }
  std::ptrdiff_t read_some(std::uint8_t* buf, std::size_t n) noexcept override;

 private:
  Selector selector_;
  int baud_;
  sp_port* port_ = nullptr;
  int fd_ = -1;
};

}  // namespace imupose::sensors
