// The bounds of the tests' waits (polls that guard against hangs, deadlines of tool runs) are sized for
// native speed. Under user-mode emulation (scripts/test-arm64: qemu-aarch64 translates every
// instruction) the same programs run many times slower, so those bounds are multiplied by a factor:
// IMUPOSE_TEST_TIME_SCALE from the environment, else the build's default (tests/CMakeLists.txt: 1
// natively, more in a cross build with an emulator). Only bounds scale: no test asserts on time, and
// what a test asserts stays the same.
#pragma once

#include <cstdlib>
#include <stdexcept>
#include <string>

#ifndef IMUPOSE_TEST_DEFAULT_TIME_SCALE
#define IMUPOSE_TEST_DEFAULT_TIME_SCALE 1.0
#endif

namespace imupose::test {

/// The factor for wait bounds: IMUPOSE_TEST_TIME_SCALE (a number in [1, 1000]) or the build's default.
/// A malformed value throws, so that a typo does not silently run with native bounds.
inline double time_scale() {
  const char* v = std::getenv("IMUPOSE_TEST_TIME_SCALE");
  if (v == nullptr || *v == '\0') return IMUPOSE_TEST_DEFAULT_TIME_SCALE;
  char* end = nullptr;
  const double f = std::strtod(v, &end);
  if (end == v || *end != '\0' || !(f >= 1.0 && f <= 1000.0))
    throw std::invalid_argument(std::string("IMUPOSE_TEST_TIME_SCALE='") + v +
                                "': expected a number from 1 to 1000");
  return f;
}

/// `seconds`, a bound sized for native speed, scaled for this run.
inline double scaled_seconds(double seconds) {
  return seconds * time_scale();
}

}  // namespace imupose::test
