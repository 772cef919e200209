// Which per-frame kernels a build compiles: baseline x86-64 builds carry the run-time AVX2 versions;
// every other target (arm64 above all, the wearable) compiles them away and runs the plain Eigen
// code, which Eigen vectorises with the target's SIMD (NEON on arm64, always present there).
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <string>

#include "imupose/learn/detail/cpu_dispatch.hpp"

namespace {

TEST(CpuDispatch, RunTimeAvx2KernelsOnlyInBaselineX86Builds) {
#if (defined(__x86_64__) || defined(__i386__)) && !defined(__AVX2__)
#ifndef IMUPOSE_AVX2_DISPATCH
  FAIL() << "a baseline x86 build must carry the AVX2 kernels";
#endif
#else
#ifdef IMUPOSE_AVX2_DISPATCH
  FAIL() << "the AVX2 dispatch must compile away outside baseline x86 builds";
#endif
#endif
  SUCCEED();
}

TEST(CpuDispatch, EigenUsesNeonOnArm64) {
#if defined(__aarch64__)
#ifndef EIGEN_VECTORIZE_NEON
  FAIL() << "Eigen is not vectorised with NEON in this arm64 build";
#endif
  EXPECT_NE(std::string(Eigen::SimdInstructionSetsInUse()).find("NEON"), std::string::npos)
      << Eigen::SimdInstructionSetsInUse();
#else
  GTEST_SKIP() << "not an arm64 build (Eigen uses " << Eigen::SimdInstructionSetsInUse() << ")";
#endif
}

}  // namespace
