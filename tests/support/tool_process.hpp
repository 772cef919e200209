// Runs a tool as a user does, with a deadline: its exit code and what it printed (stdout and stderr
// together). A tool still running at the deadline is killed and reported as timed out, so a test of
// "fails at once" cannot hang, and does not depend on how fast the machine is. In a cross build the
// tool runs through the emulator, and the deadline (sized for native speed) is scaled by
// test::time_scale().
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

#include "support/emulator.hpp"
#include "support/time_scale.hpp"

namespace imupose::test {

struct ToolResult {
  int exit_code = -1;  ///< -1: killed by a signal or timed out
  bool timed_out = false;
  std::string output;
};

inline ToolResult run_tool_process(const std::vector<std::string>& argv, double deadline_s = 30.0,
                                   const std::string& cwd = "") {
  ToolResult r;
  int fds[2];
  if (::pipe(fds) != 0) return r;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) ::_exit(127);
    exec_built(argv);
  }
  ::close(fds[1]);
  const auto end =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(scaled_seconds(deadline_s));
  char buf[4096];
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      r.timed_out = true;
      ::kill(pid, SIGKILL);
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n <= 0) break;
    r.output.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!r.timed_out && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  return r;
}

}  // namespace imupose::test
