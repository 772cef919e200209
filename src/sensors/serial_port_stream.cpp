#include "sensors/serial_port_stream.hpp"

#include <libserialport.h>
#include <poll.h>

#include <cerrno>
#include <utility>

#include "imupose/core/error.hpp"
#include "sensors/serial_low_latency.hpp"

namespace imupose::sensors {

namespace {
std::string sp_message() {
  char* m = sp_last_error_message();
  std::string s = m != nullptr ? m : "unknown error";
  sp_free_error_message(m);
  return s;
}

void check(sp_return r, const std::string& what, const char* call) {
  if (r == SP_OK) return;
  if (r == SP_ERR_FAIL) throw DeviceError(what + ": " + call + ": " + sp_message());
  throw DeviceError(what + ": " + call + " failed (libserialport code " +
                    std::to_string(static_cast<int>(r)) + ")");
}

std::string or_empty(const char* s) {
  return s != nullptr ? s : "";
}
}  // namespace

std::vector<SerialPortInfo> list_serial_ports() {
  std::vector<SerialPortInfo> out;
  sp_port** ports = nullptr;
  if (sp_list_ports(&ports) != SP_OK) return out;
  for (sp_port** p = ports; *p != nullptr; ++p) {
    SerialPortInfo info;
    info.name = or_empty(sp_get_port_name(*p));
    info.description = or_empty(sp_get_port_description(*p));
    if (sp_get_port_transport(*p) == SP_TRANSPORT_USB) {
      info.usb_serial = or_empty(sp_get_port_usb_serial(*p));
      sp_get_port_usb_vid_pid(*p, &info.usb_vid, &info.usb_pid);
    }
    out.push_back(std::move(info));
  }
  sp_free_port_list(ports);
  return out;
}

SerialPortStream::SerialPortStream(Selector selector, int baud)
    : selector_(std::move(selector)), baud_(baud) {
  if (selector_.port.empty() && selector_.usb_serial.empty())
    throw InvalidArgument("serial port: neither a port name nor a USB serial number given");
}

SerialPortStream::~SerialPortStream() {
  close();
}

std::string SerialPortStream::name() const {
  return selector_.usb_serial.empty() ? "serial:" + selector_.port
                                      : "serial:usb-serial=" + selector_.usb_serial;
}

void SerialPortStream::open() {
  close();
  std::string port_name = selector_.port;
  if (!selector_.usb_serial.empty()) {
    // Re-resolved on every open: after a replug the adapter may come back as another ttyUSBn.
    port_name.clear();
    for (const auto& p : list_serial_ports())
      if (p.usb_serial == selector_.usb_serial) port_name = p.name;
    if (port_name.empty())
      throw DeviceError(name() + ": no USB serial port with serial number '" + selector_.usb_serial + "'");
  }
  sp_port* port = nullptr;
  if (sp_get_port_by_name(port_name.c_str(), &port) != SP_OK || port == nullptr)
    throw DeviceError(name() + ": no such serial port '" + port_name + "'");
  try {
    check(sp_open(port, SP_MODE_READ), name(), "sp_open");
    check(sp_set_baudrate(port, baud_), name(), "sp_set_baudrate");
    check(sp_set_bits(port, 8), name(), "sp_set_bits");
    check(sp_set_parity(port, SP_PARITY_NONE), name(), "sp_set_parity");
    check(sp_set_stopbits(port, 1), name(), "sp_set_stopbits");
    check(sp_set_flowcontrol(port, SP_FLOWCONTROL_NONE), name(), "sp_set_flowcontrol");
    int fd = -1;
    check(sp_get_port_handle(port, &fd), name(), "sp_get_port_handle");
    sp_flush(port, SP_BUF_INPUT);
    (void)request_low_latency(fd);  // best effort: e.g. an FTDI adapter's latency timer 16 -> 1 ms
    fd_ = fd;
  } catch (...) {
    sp_close(port);
    sp_free_port(port);
    throw;
  }
  port_ = port;
}

void SerialPortStream::close() noexcept {
  if (port_ != nullptr) {
    sp_close(port_);
    sp_free_port(port_);
    port_ = nullptr;
  }
  fd_ = -1;
}

std::ptrdiff_t SerialPortStream::read_some(std::uint8_t* buf, std::size_t n) noexcept {
  if (port_ == nullptr) return -1;
  const int r = sp_nonblocking_read(port_, buf, n);
  if (r > 0) return r;
  if (r < 0) {
    errno = EIO;
    return -1;
  }
  // 0 bytes: no data, or a hung-up port (unplugged adapter) that polls POLLHUP.
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, 0) == 1 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
    errno = EIO;
    return -1;
  }
  return 0;
}

}  // namespace imupose::sensors
