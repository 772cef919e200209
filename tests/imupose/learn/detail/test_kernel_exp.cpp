// detail::kernel_exp: within 2 ulps of std::exp, Eigen's own array exp bit for bit apart from the
// subnormal flush, the flush itself, and the dispatched AVX2 path bitwise equal to the portable one;
// kernel_exp_fma_lanes within 2 ulps of std::exp with the same flush, and its eight-lane AVX-512 form
// bitwise equal to it.
#include "imupose/learn/detail/kernel_exp.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "support/cpu_kernel_checks.hpp"

namespace imupose::detail {
namespace {

#ifdef IMUPOSE_AVX2_DISPATCH
__attribute__((target("avx2,fma"))) void exp_fma_four(const double* x, double* y) {
  _mm256_storeu_pd(y, kernel_exp_fma_lanes(_mm256_loadu_pd(x)));
}

__attribute__((target("avx2,fma"))) void exp_bounded_four(const double* x, double* y) {
  _mm256_storeu_pd(y, kernel_exp_fma_lanes_bounded(_mm256_loadu_pd(x)));
}

__attribute__((target("avx512f,avx2,fma"))) void exp_bounded_eight(const double* x, double* y) {
  _mm512_storeu_pd(y, kernel_exp_fma_lanes_bounded_avx512(_mm512_loadu_pd(x)));
}
#endif

using testing::bitwise_equal;
using testing::ulps;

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

#ifdef IMUPOSE_AVX2_DISPATCH
std::vector<double> fma_lanes(const std::vector<double>& x) {
  std::vector<double> y(x.size() + 3, 0.0);
  std::vector<double> padded = x;
  padded.resize(y.size(), 0.0);
  for (std::size_t i = 0; i < x.size(); i += 4) exp_fma_four(padded.data() + i, y.data() + i);
  y.resize(x.size());
  return y;
}
#endif

// The division-free exp of the kernel expansions: within 2 ulps of std::exp (the same bound as the
// Eigen-equal one above) over the whole range from the flush to the overflow clamp.
TEST(KernelExp, FmaLanesWithinTwoUlpsOfStdExpAboveTheFlush) {
  SKIP_WITHOUT_AVX2();
#ifdef IMUPOSE_AVX2_DISPATCH
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-690.0, 709.0);
  std::uniform_real_distribution<double> small(-1.0, 1.0);
  std::vector<double> x(40000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = i % 2 == 0 ? u(rng) : small(rng);
  for (double v : {0.0, -0.0, 1.0, -1.0, 0.5 * std::log(2.0), -0.5 * std::log(2.0), 709.0, -690.0})
    x.push_back(v);
  const std::vector<double> y = fma_lanes(x);
  double worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i) worst = std::max(worst, ulps(y[i], std::exp(x[i])));
  EXPECT_LE(worst, 2.0);
  EXPECT_EQ(fma_lanes({0.0})[0], 1.0);
#endif
}

TEST(KernelExp, FmaLanesFlushAndClampLikeKernelExp) {
  SKIP_WITHOUT_AVX2();
#ifdef IMUPOSE_AVX2_DISPATCH
  std::vector<double> x;
  for (double v = -760.0; v <= -680.0; v += 0.01) x.push_back(v);
  x.push_back(-1e300);
  x.push_back(-std::numeric_limits<double>::infinity());
  x.push_back(1e300);
  const std::vector<double> y = fma_lanes(x);
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_NE(std::fpclassify(y[i]), FP_SUBNORMAL) << "x = " << x[i];
    if (x[i] <= kKernelExpClampBelow) {
      ASSERT_EQ(y[i], 0.0) << "x = " << x[i];
    }
    if (x[i] < 709 && std::exp(x[i]) >= 2 * kKernelExpFlushBelow) {
      ASSERT_GT(y[i], 0.0) << "x = " << x[i];
    }
    if (y[i] != 0.0) {
      ASSERT_GE(y[i], kKernelExpFlushBelow);
    }
  }
  EXPECT_EQ(y.back(), fma_lanes({709.0})[0]);  // clamped above: finite, not inf
  EXPECT_TRUE(std::isfinite(y.back()));
  // The flush is decided on the exponent: just below kKernelExpFlushExponent exactly 0, just above
  // it a normal value of at least 1e-300; a NaN exponent (inf - inf from absurd inputs) gives 0.
  const double below = std::nextafter(kKernelExpFlushExponent, -HUGE_VAL);
  const std::vector<double> edge =
      fma_lanes({below, kKernelExpFlushExponent, std::numeric_limits<double>::quiet_NaN()});
  EXPECT_EQ(edge[0], 0.0);
  EXPECT_GE(edge[1], kKernelExpFlushBelow);
  EXPECT_NEAR(edge[1], std::exp(kKernelExpFlushExponent), 2e-16 * std::exp(kKernelExpFlushExponent));
  EXPECT_EQ(edge[2], 0.0);
#endif
}

}  // namespace
}  // namespace imupose::detail

namespace imupose::detail {
namespace {

// The eight-lane exp is the four-lane one lane by lane: every value bitwise equal, over the whole
// range, across the flush exponent, at the special values and at NaN.
TEST(KernelExp, EightLanesEqualFourLanesBitwise) {
  SKIP_WITHOUT_AVX512();
#ifdef IMUPOSE_AVX2_DISPATCH
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-760.0, 709.0);
  std::uniform_real_distribution<double> small(-1.0, 1.0);
  std::vector<double> x(40000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = i % 2 == 0 ? u(rng) : small(rng);
  for (double v : {0.0, -0.0, 1.0, -1.0, 709.0, -690.0, kKernelExpFlushExponent,
                   std::nextafter(kKernelExpFlushExponent, -HUGE_VAL), -1e300,
                   -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()})
    x.push_back(v);
  while (x.size() % 8 != 0) x.push_back(0.25);
  std::vector<double> four(x.size());
  std::vector<double> eight(x.size());
  for (std::size_t i = 0; i < x.size(); i += 4) exp_bounded_four(x.data() + i, four.data() + i);
  for (std::size_t i = 0; i < x.size(); i += 8) exp_bounded_eight(x.data() + i, eight.data() + i);
  for (std::size_t i = 0; i < x.size(); ++i)
    ASSERT_TRUE(testing::bitwise_equal(eight[i], four[i]))
        << "x = " << x[i] << ": " << eight[i] << " vs " << four[i];
#endif
}

}  // namespace
}  // namespace imupose::detail
