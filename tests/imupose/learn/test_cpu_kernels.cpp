// The per-frame kernels with a runtime-dispatched AVX2 path (detail/kernel_exp.hpp,
// squared_distances.hpp, lower_solve.hpp): values, the subnormal flush, and that the AVX2 path gives
// bitwise the same numbers as the portable one (exp, distances) or agrees to rounding (the solve).
// The AVX2 comparisons run where the build dispatches (portable x86-64) and the CPU has AVX2.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "imupose/learn/detail/kernel_exp.hpp"
#include "imupose/learn/detail/lower_solve.hpp"
#include "imupose/learn/detail/squared_distances.hpp"

namespace imupose::detail {
namespace {

bool bitwise_equal(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

double ulps(double got, double want) {
  return std::abs(got - want) / (std::nextafter(want, HUGE_VAL) - want);
}

#ifdef IMUPOSE_AVX2_DISPATCH
#define SKIP_WITHOUT_AVX2() \
  if (!cpu_has_avx2()) GTEST_SKIP() << "CPU without AVX2/FMA (or IMUPOSE_NO_AVX2 set)"
#else
#define SKIP_WITHOUT_AVX2() GTEST_SKIP() << "build targets AVX2 itself or is not x86: no dispatched path"
#endif

TEST(KernelExp, WithinTwoUlpsOfStdExpAboveTheFlush) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-690.0, 709.0);
  std::vector<double> x(4099);
  for (double& v : x) v = u(rng);
  std::vector<double> y = x;
  kernel_exp(y.data(), static_cast<Eigen::Index>(y.size()));
  double worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i) worst = std::max(worst, ulps(y[i], std::exp(x[i])));
  EXPECT_LE(worst, 2.0);
  double one = 0.0;
  kernel_exp(&one, 1);
  EXPECT_EQ(one, 1.0);
}

TEST(KernelExp, FlushesBelowTheNormalRangeAndNeverReturnsASubnormal) {
  std::vector<double> x;
  for (double v = -760.0; v <= -680.0; v += 0.01) x.push_back(v);
  x.push_back(-1e300);
  std::vector<double> y = x;
  kernel_exp(y.data(), static_cast<Eigen::Index>(y.size()));
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_NE(std::fpclassify(y[i]), FP_SUBNORMAL) << "x = " << x[i];
    if (x[i] <= kKernelExpClampBelow) {
      ASSERT_EQ(y[i], 0.0) << "x = " << x[i];
    }
    if (std::exp(x[i]) >= 2 * kKernelExpFlushBelow) {
      ASSERT_GT(y[i], 0.0) << "x = " << x[i];
    }
    if (y[i] != 0.0) {
      ASSERT_GE(y[i], kKernelExpFlushBelow);
    }
  }
}

// Apart from the flush the values are Eigen's own array exp, bit for bit (any ISA Eigen compiles for).
TEST(KernelExp, EqualsEigensExpBitwiseAboveTheFlush) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-680.0, 700.0);
  for (Eigen::Index n : {1, 2, 3, 5, 8, 13, 500, 2205}) {
    Eigen::ArrayXd x = Eigen::ArrayXd::NullaryExpr(n, [&] { return u(rng); });
    const Eigen::ArrayXd want = x.exp();
    kernel_exp(x.data(), n);
    for (Eigen::Index i = 0; i < n; ++i) ASSERT_TRUE(bitwise_equal(x(i), want(i))) << "n " << n << " i " << i;
  }
}

TEST(KernelExp, Avx2PathEqualsPortablePathBitwise) {
  SKIP_WITHOUT_AVX2();
#ifdef IMUPOSE_AVX2_DISPATCH
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-760.0, 709.0);
  for (int rep = 0; rep < 400; ++rep) {
    const Eigen::Index n = static_cast<Eigen::Index>(rng() % 70);
    const std::size_t offset = rng() % 2;  // 16-byte aligned or not: Eigen peels a scalar head then
    std::vector<double> a(static_cast<std::size_t>(n) + 2);
    for (double& v : a) v = rep % 2 == 0 ? u(rng) : -std::abs(u(rng)) / 30.0;
    std::vector<double> b = a;
    kernel_exp_generic(a.data() + offset, n);
    kernel_exp_avx2(b.data() + offset, n);
    for (std::size_t i = 0; i < a.size(); ++i)
      ASSERT_TRUE(bitwise_equal(a[i], b[i])) << "n " << n << " i " << i;
  }
#endif
}

Eigen::MatrixXd random_matrix(Eigen::Index rows, Eigen::Index cols, std::mt19937_64& rng) {
  std::normal_distribution<double> n01;
  return Eigen::MatrixXd::NullaryExpr(rows, cols, [&] { return n01(rng); });
}

TEST(SquaredDistances, AreTheWeightedSumOverFeatures) {
  std::mt19937_64 rng(4);
  const Eigen::MatrixXd x = random_matrix(37, 5, rng);
  const Eigen::VectorXd z = random_matrix(5, 1, rng);
  const Eigen::VectorXd w = random_matrix(5, 1, rng).array().abs();
  Eigen::VectorXd plain(37);
  Eigen::VectorXd weighted(37);
  weighted_squared_distances(x, z.data(), nullptr, plain);
  weighted_squared_distances(x, z.data(), w.data(), weighted);
  for (Eigen::Index s = 0; s < 37; ++s) {
    const Eigen::ArrayXd diff = x.row(s).transpose() - z;
    EXPECT_NEAR(plain(s), diff.square().sum(), 1e-12);
    EXPECT_NEAR(weighted(s), (w.array() * diff.square()).sum(), 1e-12);
  }
}

TEST(SquaredDistances, Avx2PathEqualsPortablePathBitwise) {
  SKIP_WITHOUT_AVX2();
#ifdef IMUPOSE_AVX2_DISPATCH
  std::mt19937_64 rng(5);
  for (int rep = 0; rep < 200; ++rep) {
    const Eigen::Index n = static_cast<Eigen::Index>(rng() % 41);
    const Eigen::Index d = 1 + static_cast<Eigen::Index>(rng() % 13);
    const Eigen::MatrixXd big = random_matrix(n + 3, d, rng);
    const auto x = big.topRows(n);  // outer stride n + 3, as a block of a larger matrix
    const Eigen::VectorXd z = random_matrix(d, 1, rng);
    const Eigen::VectorXd w = random_matrix(d, 1, rng).array().abs();
    for (const double* weights : {static_cast<const double*>(nullptr), w.data()}) {
      Eigen::VectorXd a(n);
      Eigen::VectorXd b(n);
      weighted_squared_distances_generic(x, z.data(), weights, a);
      weighted_squared_distances_avx2(x.data(), big.outerStride(), n, d, z.data(), weights, b.data());
      for (Eigen::Index s = 0; s < n; ++s) ASSERT_TRUE(bitwise_equal(a(s), b(s))) << "n " << n << " d " << d;
    }
  }
#endif
}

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
