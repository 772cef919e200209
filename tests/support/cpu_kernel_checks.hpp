// Shared by the tests of the per-frame kernels with a run-time dispatched AVX2 path
// (tests/imupose/learn/detail/): bitwise and ulp comparisons, random matrices, and the skip of the AVX2
// comparisons where the build does not dispatch (it targets AVX2 itself or is not x86) or the CPU lacks
// AVX2 (or, for the kernel expansion's eight-lane path, AVX-512F).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <cstring>
#include <random>

#include "imupose/learn/detail/cpu_dispatch.hpp"

namespace imupose::testing {

inline bool bitwise_equal(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

inline double ulps(double got, double want) {
  return std::abs(got - want) / (std::nextafter(want, HUGE_VAL) - want);
}

inline Eigen::MatrixXd random_matrix(Eigen::Index rows, Eigen::Index cols, std::mt19937_64& rng) {
  std::normal_distribution<double> n01;
  return Eigen::MatrixXd::NullaryExpr(rows, cols, [&] { return n01(rng); });
}

}  // namespace imupose::testing

#ifdef IMUPOSE_AVX2_DISPATCH
#define SKIP_WITHOUT_AVX2() \
  if (!cpu_has_avx2()) GTEST_SKIP() << "CPU without AVX2/FMA (or IMUPOSE_NO_AVX2 set)"
#define SKIP_WITHOUT_AVX512() \
  if (!cpu_has_avx512()) GTEST_SKIP() << "CPU without AVX-512F (or IMUPOSE_NO_AVX512 / IMUPOSE_NO_AVX2 set)"
#else
#define SKIP_WITHOUT_AVX2() GTEST_SKIP() << "build targets AVX2 itself or is not x86: no dispatched path"
#define SKIP_WITHOUT_AVX512() GTEST_SKIP() << "build targets AVX2 itself or is not x86: no dispatched path"
#endif
