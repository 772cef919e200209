// detail::lower_solve_in_place: solves L v = b, the dispatched AVX2 path agrees with Eigen's solve to
// rounding, and the packed factor gives bitwise the same solution as reading L.
#include "imupose/learn/detail/lower_solve.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <random>

#include "support/cpu_kernel_checks.hpp"

namespace imupose::detail {
namespace {

using testing::bitwise_equal;
using testing::random_matrix;

// L of a kernel-like SPD matrix (condition number ~1e6), as a block of a larger matrix.
Eigen::MatrixXd cholesky_factor(Eigen::Index n, std::mt19937_64& rng) {
  const Eigen::MatrixXd a = random_matrix(n, n, rng);
  const Eigen::MatrixXd k =
      a * a.transpose() / static_cast<double>(n) + 1e-6 * Eigen::MatrixXd::Identity(n, n);
  return k.llt().matrixL();
}

TEST(LowerSolve, SolvesTheLowerTriangularSystem) {
  std::mt19937_64 rng(6);
  for (Eigen::Index n : {1, 7, 8, 9, 17, 64, 301}) {
    const Eigen::MatrixXd l = cholesky_factor(n, rng);
    const Eigen::VectorXd b = random_matrix(n, 1, rng);
    Eigen::VectorXd v = b;
    lower_solve_in_place(l, v);
    EXPECT_LE((l.triangularView<Eigen::Lower>() * v - b).norm(), 1e-10 * b.norm() * l.norm()) << n;
  }
}

TEST(LowerSolve, Avx2PathAgreesWithEigensSolveToRounding) {
  SKIP_WITHOUT_AVX2();
#ifdef IMUPOSE_AVX2_DISPATCH
  std::mt19937_64 rng(7);
  for (Eigen::Index n : {0, 1, 3, 8, 9, 15, 16, 17, 64, 500}) {
    Eigen::MatrixXd big = Eigen::MatrixXd::Zero(n + 5, n + 5);
    big.topLeftCorner(n, n) = cholesky_factor(n, rng);
    big.bottomRows(5).setConstant(1e9);  // outside the block: must not be read
    const auto l = big.topLeftCorner(n, n);
    const Eigen::VectorXd b = random_matrix(n, 1, rng);
    Eigen::VectorXd want = b;
    lower_solve_in_place_generic(l, want);
    Eigen::VectorXd got = b;
    lower_solve_in_place_avx2(l.data(), big.outerStride(), n, got.data());
    if (n == 0) continue;
    // Same conditioning, other rounding: relative agreement of the solution and of |L⁻¹b|² (what
    // the GP variance uses).
    EXPECT_LE((got - want).norm(), 1e-12 * want.norm()) << n;
    EXPECT_NEAR(got.squaredNorm(), want.squaredNorm(), 1e-12 * want.squaredNorm()) << n;
  }
#endif
}

TEST(LowerSolve, PackedFactorGivesBitwiseTheSameSolution) {
  SKIP_WITHOUT_AVX2();
#ifdef IMUPOSE_AVX2_DISPATCH
  std::mt19937_64 rng(8);
  for (Eigen::Index n : {0, 1, 5, 8, 9, 11, 12, 15, 16, 17, 31, 64, 203, 500}) {
    Eigen::MatrixXd big = Eigen::MatrixXd::Constant(n + 3, n + 3, 1e9);
    big.topLeftCorner(n, n) = cholesky_factor(n, rng);
    const auto l = big.topLeftCorner(n, n);
    const PackedLowerFactor packed(l);
    ASSERT_EQ(packed.size(), n);
    const Eigen::VectorXd b = random_matrix(n, 1, rng);
    Eigen::VectorXd want = b;
    lower_solve_in_place_avx2(l.data(), big.outerStride(), n, want.data());
    Eigen::VectorXd got = b;
    packed_lower_solve_avx2(packed, got.data());
    for (Eigen::Index i = 0; i < n; ++i)
      ASSERT_TRUE(bitwise_equal(got(i), want(i))) << "n " << n << " i " << i;
    // The dispatching entry point takes the packed copy only when it matches L's size.
    Eigen::VectorXd through = b;
    lower_solve_in_place(l, &packed, through);
    EXPECT_EQ(through, want);
  }
#endif
}

}  // namespace
}  // namespace imupose::detail
