#include "sensors/serial_low_latency.hpp"

#include <sys/ioctl.h>

#include <cerrno>

namespace imupose::sensors {

namespace {
int system_serial_ioctl(int fd, unsigned long request, serial_struct* info) {
  return ::ioctl(fd, request, info);
}
}  // namespace

LowLatency request_low_latency(int fd, SerialInfoIoctl serial_ioctl) noexcept {
  if (serial_ioctl == nullptr) serial_ioctl = &system_serial_ioctl;
  const int saved_errno = errno;
  serial_struct info{};
  LowLatency result = LowLatency::kUnsupported;
  if (serial_ioctl(fd, TIOCGSERIAL, &info) == 0) {
    if ((info.flags & ASYNC_LOW_LATENCY) != 0) {
      result = LowLatency::kAlreadySet;
    } else {
      info.flags |= ASYNC_LOW_LATENCY;
      result = serial_ioctl(fd, TIOCSSERIAL, &info) == 0 ? LowLatency::kSet
               : (errno == ENOTTY || errno == EINVAL)    ? LowLatency::kUnsupported
                                                         : LowLatency::kRefused;
    }
  }
  errno = saved_errno;  // callers report their own errors; this request is best effort
  return result;
}

const char* low_latency_name(LowLatency result) noexcept {
  switch (result) {
    case LowLatency::kSet:
      return "set";
    case LowLatency::kAlreadySet:
      return "already_set";
    case LowLatency::kUnsupported:
      return "unsupported";
    case LowLatency::kRefused:
      return "refused";
  }
  return "unsupported";
}

}  // namespace imupose::sensors
