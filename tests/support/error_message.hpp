// The message of the error a call throws, so that tests can compare whole messages (EXPECT_EQ,
// HasSubstr) instead of only the type. A different error type is not caught: the test fails on it.
#pragma once

#include <functional>
#include <string>

#include "imupose/core/error.hpp"

namespace imupose::test {

/// what() of the E that `f` throws, or "(no error)" when it returns.
template <typename E = Error>
std::string error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace imupose::test
