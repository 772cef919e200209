// Cross-built test runs (scripts/test-arm64): the test program runs under user-mode emulation, and so
// must every program it starts, which the kernel cannot exec itself (no binfmt_misc on CI machines).
// tests/CMakeLists.txt passes the build's CMAKE_CROSSCOMPILING_EMULATOR (empty in native builds) as
// IMUPOSE_TEST_EMULATOR, space-separated.
#pragma once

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

/// `command` (a shell command line starting with a built program) run through the emulator.
inline std::string through_emulator(const std::string& command) {
  std::string prefix;
  for (const auto& w : emulator_words()) prefix += w + " ";
  return prefix + command;
}

}  // namespace imupose::test
