// Shared helpers for the GP tests (test_gp_model.cpp, test_gp_training.cpp): smooth synthetic training
// data, and the message of the InvalidArgument a call throws.
#pragma once

#include <Eigen/Core>

#include <cstdlib>
#include <string>
#include <utility>

#include "imupose/core/error.hpp"

namespace imupose::testing {

struct GpData {
  Eigen::MatrixXd x, y;
};

/// m frames of d inputs uniform in [-2, 2] and dd targets sin(x W) plus uniform noise of half-width
/// `noise`; reproducible from `seed` (Eigen's Random draws from std::rand).
inline GpData smooth_data(int m, int d, int dd, double noise, unsigned seed) {
  std::srand(seed);
  GpData out;
  out.x = Eigen::MatrixXd::Random(m, d) * 2.0;
  const Eigen::MatrixXd w = Eigen::MatrixXd::Random(d, dd);
  out.y = (out.x * w).array().sin().matrix() + noise * Eigen::MatrixXd::Random(m, dd);
  return out;
}

/// What the InvalidArgument thrown by f() says, or "<no InvalidArgument>".
template <typename F>
std::string invalid_argument_message(F&& f) {
  try {
    std::forward<F>(f)();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "<no InvalidArgument>";
}

}  // namespace imupose::testing
