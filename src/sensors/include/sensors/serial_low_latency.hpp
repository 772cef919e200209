// Asks a serial driver to pass received bytes on at once. USB-serial adapters batch what they receive:
// an FTDI chip holds bytes for up to its latency timer, 16 ms by default, unless the port is in
// low-latency mode (ASYNC_LOW_LATENCY), which makes the driver set the timer to 1 ms. A 19-byte RVC
// packet at 100 Hz never fills the chip's buffer, so without it every packet waits for the timer.
// Drivers without the setting (ptys, CDC-ACM, most UARTs) refuse the request: that is not an error.
#pragma once

#include <linux/serial.h>

namespace imupose::sensors {

enum class LowLatency {
  kSet,          ///< the driver took the request
  kAlreadySet,   ///< the port was in low-latency mode already
  kUnsupported,  ///< the driver has no serial settings (ENOTTY, EINVAL): nothing to change
  kRefused,      ///< the driver has them but refused the change (e.g. EPERM)
};

/// TIOCGSERIAL / TIOCSSERIAL, as ioctl(2) does them; a seam for tests.
using SerialInfoIoctl = int (*)(int fd, unsigned long request, serial_struct* info);

/// Sets ASYNC_LOW_LATENCY on the serial port open on `fd` when its driver supports it; never throws,
/// never closes or otherwise changes `fd`.
LowLatency request_low_latency(int fd, SerialInfoIoctl serial_ioctl = nullptr) noexcept;

/// "set", "already_set", "unsupported" or "refused", for log lines.
const char* low_latency_name(LowLatency result) noexcept;

}  // namespace imupose::sensors
