// Helpers of the end-to-end tests: child processes, pty-backed fake RVC sensors and file polling.
#pragma once

#include <fcntl.h>
#include <pty.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "imupose/sensors/rvc_parser.hpp"
#include "support/emulator.hpp"
#include "support/time_scale.hpp"

namespace imupose::e2e {

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Polls `pred` every 10 ms up to `limit_s` at native speed, scaled by test::time_scale() (a bound
/// against hangs; tests assert on the outcome only).
inline bool wait_for(const std::function<bool()>& pred, double limit_s = 20.0) {
  const double bound_s = test::scaled_seconds(limit_s);
  const auto t0 = std::chrono::steady_clock::now();
  while (!pred()) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > bound_s) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

inline int count_of(const std::string& text, const std::string& needle) {
  int n = 0;
  for (std::size_t p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path) {
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      const int o = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int e = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(o, 1);
      dup2(e, 2);
      // The test blocks no signals, but make sure the child starts with a clean mask.
      sigset_t none;
      sigemptyset(&none);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      test::exec_built(argv);  // cross builds: arm64 children run through the emulator
    }
  }
  ~Child() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  void signal(int sig) const { kill(pid_, sig); }
  /// Waits up to limit_s (scaled, as wait_for) for exit; returns the exit code, or -1 (still running,
  /// killed), or 128+signal.
  int wait(double limit_s = 10.0) {
    int status = 0;
    const bool ok = wait_for([&] { return waitpid(pid_, &status, WNOHANG) == pid_; }, limit_s);
    if (!ok) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      exited_ = true;
      return -1;
    }
    exited_ = true;
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
    return -2;
  }
  [[nodiscard]] bool running() {
    if (exited_) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      return false;
    }
    return true;
  }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
};

/// A fake BNO08x on a pty: the daemon opens a stable symlink to the slave. Writes are non-blocking
/// (a daemon that is not reading must not stall the test).
class FakeRvcSensor {
 public:
  explicit FakeRvcSensor(std::string link) : link_(std::move(link)) { plug(); }
  ~FakeRvcSensor() {
    unplug();
    ::unlink(link_.c_str());
  }
  void plug() {
    int slave = -1;
    char name[256] = {0};
    if (openpty(&master_, &slave, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    // Keep a slave fd open ourselves too: the line discipline then never hangs up between daemon opens.
    slave_ = slave;
    termios tio{};
    tcgetattr(slave, &tio);
    cfmakeraw(&tio);  // no echo/translation before the daemon configures the line itself
    tcsetattr(slave, TCSANOW, &tio);
    fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
    // Not inherited by the daemon or subscriber processes: else "unplugging" would not hang up the line.
    fcntl(master_, F_SETFD, FD_CLOEXEC);
    fcntl(slave_, F_SETFD, FD_CLOEXEC);
    ::unlink(link_.c_str());
    if (::symlink(name, link_.c_str()) != 0) throw std::runtime_error("symlink failed");
  }
  /// Closes the pty (the daemon's reads fail with EIO: an unplugged adapter).
  void unplug() {
    if (master_ >= 0) ::close(master_);
    if (slave_ >= 0) ::close(slave_);
    master_ = slave_ = -1;
  }
  [[nodiscard]] bool plugged() const { return master_ >= 0; }
  void write_bytes(const std::uint8_t* b, std::size_t n) {
    if (master_ < 0) return;
    while (n > 0) {
      const ssize_t w = ::write(master_, b, n);
      if (w <= 0) return;  // buffer full (daemon not reading): drop, like a UART overrun
      b += w;
      n -= static_cast<std::size_t>(w);
    }
  }
  void send(std::uint8_t index, const Eigen::Vector3d& ypr) {
    const auto p = encode_rvc(make_rvc_packet(index, ypr));
    write_bytes(p.data(), p.size());
  }
  [[nodiscard]] const std::string& link() const { return link_; }

 private:
  std::string link_;
  int master_ = -1;
  int slave_ = -1;
};

}  // namespace imupose::e2e
