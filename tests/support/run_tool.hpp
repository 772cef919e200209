// Runs a tool as a user would (a shell command starting with a built program, which a cross build
// runs through its emulator), capturing its stdout and stderr together.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

#include "support/emulator.hpp"

namespace imupose::test_support {

/// Exit code of `cmd` (-1 when it did not exit normally); its output into `*output` when given.
inline int run_tool(const std::string& cmd, std::string* output = nullptr) {
  FILE* pipe = ::popen((test::through_emulator(cmd) + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  char buf[4096];
  std::size_t n = 0;
  std::string out;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int status = ::pclose(pipe);
  if (output != nullptr) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace imupose::test_support
