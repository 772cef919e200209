#include "server/loop_wakeup.hpp"

#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "imupose/core/error.hpp"

namespace imupose::server {

sigset_t server_signal_set() noexcept {
  sigset_t set;
  sigemptyset(&set);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGUSR1}) sigaddset(&set, s);
  return set;
}

LoopWakeup::LoopWakeup(bool with_signals) {
  if (with_signals) {
    const sigset_t set = server_signal_set();
    signal_fd_ = signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC);
    if (signal_fd_ < 0) throw DeviceError(std::string("signalfd: ") + std::strerror(errno));
  }
  event_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (event_fd_ < 0) {
    const int err = errno;
    if (signal_fd_ >= 0) ::close(signal_fd_);
    throw DeviceError(std::string("eventfd: ") + std::strerror(err));
  }
}

LoopWakeup::~LoopWakeup() {
  if (signal_fd_ >= 0) ::close(signal_fd_);
  if (event_fd_ >= 0) ::close(event_fd_);
}

void LoopWakeup::request_stop() noexcept {
  post(kStop);
}

void LoopWakeup::request_reload() noexcept {
  post(kReload);
}

void LoopWakeup::request_calibration(double duration_s) noexcept {
  calibration_s_.store(duration_s);
  post(kCalibrate);
}

void LoopWakeup::post(std::uint64_t request) noexcept {
  requests_.fetch_or(request);
  const std::uint64_t one = 1;
  if (::write(event_fd_, &one, sizeof one) < 0) {
    // the counter is saturated: a wake-up is already pending
  }
}

int LoopWakeup::next_signal() noexcept {
  if (signal_fd_ < 0) return 0;
  signalfd_siginfo si{};
  if (::read(signal_fd_, &si, sizeof si) != static_cast<ssize_t>(sizeof si)) return 0;
  return static_cast<int>(si.ssi_signo);
}

LoopRequests LoopWakeup::take_requests() noexcept {
  std::uint64_t count = 0;
  if (::read(event_fd_, &count, sizeof count) < 0) count = 0;
  const std::uint64_t pending = requests_.exchange(0);
  LoopRequests r;
  r.stop = (pending & kStop) != 0;
  r.reload = (pending & kReload) != 0;
  r.calibrate = (pending & kCalibrate) != 0;
  r.calibration_s = calibration_s_.load();
  return r;
}

}  // namespace imupose::server
