#include "server/cpu_latency.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

namespace imupose::server {

bool CpuLatencyRequest::acquire(const std::string& path, int max_us, std::string& error) {
  release();
  if (max_us < 0) {
    error = "negative latency";
    return false;
  }
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    error = std::string("open: ") + std::strerror(errno);
    return false;
  }
  // The kernel takes a binary s32 (or a hex string); binary is what every PM QoS client writes.
  const std::int32_t v = max_us;
  if (::write(fd, &v, sizeof v) != static_cast<ssize_t>(sizeof v)) {
    error = std::string("write: ") + std::strerror(errno);
    ::close(fd);
    return false;
  }
  fd_ = fd;
  value_us_ = max_us;
  return true;
}

void CpuLatencyRequest::release() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  value_us_ = -1;
}

}  // namespace imupose::server
