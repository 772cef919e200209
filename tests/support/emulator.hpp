// Cross-built test runs (scripts/test-arm64): the test program runs under user-mode emulation, and so
// must every program it starts, which the kernel cannot exec itself (no binfmt_misc on CI machines).
// tests/CMakeLists.txt passes the build's CMAKE_CROSSCOMPILING_EMULATOR (empty in native builds) as
// IMUPOSE_TEST_EMULATOR, space-separated.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace imupose::test {

/// The emulator command words to put before a built program, empty in a native build.
inline std::vector<std::string> emulator_words() {
  std::vector<std::string> words;
#ifdef IMUPOSE_TEST_EMULATOR
  std::istringstream in(IMUPOSE_TEST_EMULATOR);
  for (std::string w; in >> w;) words.push_back(w);
#endif
  return words;
}

/// `argv` (a built program and its arguments) run through the emulator: the emulator's words first.
inline std::vector<std::string> through_emulator(const std::vector<std::string>& argv) {
  std::vector<std::string> words = emulator_words();
  words.insert(words.end(), argv.begin(), argv.end());
  return words;
}

/// `command` (a shell command line starting with a built program) run through the emulator.
inline std::string through_emulator(const std::string& command) {
  std::string prefix;
  for (const auto& w : emulator_words()) prefix += w + " ";
  return prefix + command;
}

/// In a forked child: replaces it with the built program `argv` (through the emulator); never returns
/// (exit code 127 when the program cannot be started).
[[noreturn]] inline void exec_built(const std::vector<std::string>& argv) {
  const std::vector<std::string> words = through_emulator(argv);
  std::vector<char*> args;
  for (const auto& a : words) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  ::execv(args[0], args.data());
  ::_exit(127);
}

/// In a forked child, before exec_built(): preloads the shared library `path` into the built program.
/// Under emulation LD_PRELOAD would reach the (host) emulator's own loader, which cannot load a
/// target library; QEMU_SET_ENV sets it in the emulated program's environment only.
inline void set_preload(const std::string& path) {
  if (emulator_words().empty()) {
    ::setenv("LD_PRELOAD", path.c_str(), 1);
  } else {
    ::setenv("QEMU_SET_ENV", ("LD_PRELOAD=" + path).c_str(), 1);
  }
}

}  // namespace imupose::test
