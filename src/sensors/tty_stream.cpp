#include "sensors/tty_stream.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "imupose/core/error.hpp"
#include "sensors/serial_low_latency.hpp"

namespace imupose::sensors {

namespace {
speed_t baud_constant(int baud, const std::string& what) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
    default:
      throw DeviceError(what + ": unsupported baud rate " + std::to_string(baud));
  }
}
}  // namespace

void configure_raw_tty(int fd, int baud, const std::string& what) {
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) throw DeviceError(what + ": tcgetattr: " + std::strerror(errno));
  cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS | CSIZE);
  tio.c_cflag |= CS8 | CREAD | CLOCAL;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  // Non-blocking reads return what is there: the poll() loop does the waiting.
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  const speed_t s = baud_constant(baud, what);
  cfsetispeed(&tio, s);
  cfsetospeed(&tio, s);
  if (tcsetattr(fd, TCSANOW, &tio) != 0) throw DeviceError(what + ": tcsetattr: " + std::strerror(errno));
}

TtyStream::TtyStream(std::string path, int baud) : path_(std::move(path)), baud_(baud) {
  (void)baud_constant(baud_, name());  // reject a bad rate at configuration time, not at open
}

TtyStream::~TtyStream() {
  close();
}

void TtyStream::open() {
  close();
  const int fd = ::open(path_.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw DeviceError(name() + ": open: " + std::strerror(errno));
  if (isatty(fd)) {
    try {
      configure_raw_tty(fd, baud_, name());
    } catch (...) {
      ::close(fd);
      throw;
    }
    tcflush(fd, TCIFLUSH);  // bytes queued before we were ready belong to no packet we can time
    low_latency_ = request_low_latency(fd);
  }
  fd_ = fd;
}

void TtyStream::close() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

std::ptrdiff_t TtyStream::read_some(std::uint8_t* buf, std::size_t n) noexcept {
  if (fd_ < 0) return -1;
  for (;;) {
    const ssize_t r = ::read(fd_, buf, n);
    if (r > 0) return r;
    if (r == 0) {
      // A terminal in VMIN=0 mode returns 0 for "no data"; a FIFO or file returns 0 at end of stream
      // (writer gone). Distinguish by isatty.
      // A hung-up terminal (USB serial adapter unplugged) also reads 0 but polls POLLHUP.
      if (isatty(fd_)) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 0) == 1 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
          errno = EIO;
          return -1;
        }
        return 0;
      }
      errno = EPIPE;
      return -1;
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
    return -1;  // EIO: pty master closed, USB serial unplugged
  }
}

}  // namespace imupose::sensors
