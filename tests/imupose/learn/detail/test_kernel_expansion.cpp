// detail::PackedKernelExpansion: equal to the straightforward Eigen expression C^T exp(o - r) on every
// dispatch path (portable, AVX2, AVX-512; the last with the AVX2 kernel values bit for bit), for sizes that
// are and are not multiples of the lane width and the chunk; kernel values written for exactly n centres;
// exact zeros far from every centre.
#include "imupose/learn/detail/kernel_expansion.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "support/cpu_kernel_checks.hpp"

namespace imupose::detail {
namespace {

using testing::random_matrix;

struct Problem {
  Eigen::MatrixXd centres;       // n x d
  Eigen::VectorXd scale;         // d
  double offset = 0.0;           // o
  Eigen::MatrixXd coefficients;  // n x D
  Eigen::VectorXd z;             // d
};

Problem make_problem(Eigen::Index n, Eigen::Index d, Eigen::Index outputs, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.2, 1.2);
  Problem p;
  p.centres = random_matrix(n, d, rng);
  p.scale = Eigen::VectorXd::NullaryExpr(d, [&] { return u(rng); });
  p.offset = std::log(u(rng));
  p.coefficients = random_matrix(n, outputs, rng);
  p.z = random_matrix(d, 1, rng);
  return p;
}

// The reference: k = exp(o - sum_f s_f^2 (z_f - X_if)^2) and C^T k in plain Eigen.
Eigen::VectorXd reference_kernel(const Problem& p) {
  const Eigen::ArrayXXd diff = p.centres.rowwise() - p.z.transpose();
  const Eigen::ArrayXd r = (diff.square().rowwise() * p.scale.array().square().transpose()).rowwise().sum();
  return (p.offset - r).exp().matrix();
}

enum class Path { kDispatched, kGeneric, kAvx2, kAvx512 };

void evaluate(const PackedKernelExpansion& e, Path path, const Eigen::VectorXd& z, Eigen::VectorXd& scaled,
              double* kernel, Eigen::VectorXd& out) {
  switch (path) {
    case Path::kDispatched:
      e.evaluate(z.data(), scaled.data(), kernel, out.data());
      break;
    case Path::kGeneric:
      e.evaluate_generic(z.data(), scaled.data(), kernel, out.data());
      break;
    case Path::kAvx2:
#ifdef IMUPOSE_AVX2_DISPATCH
      e.evaluate_avx2(z.data(), scaled.data(), kernel, out.data());
#endif
      break;
    case Path::kAvx512:
#ifdef IMUPOSE_AVX2_DISPATCH
      e.evaluate_avx512(z.data(), scaled.data(), kernel, out.data());
#endif
      break;
  }
}

// Both the kernel values (to 1e-12 relative) and the outputs (to 1e-12 of sum_i |C_ij| k_i, the
// scale of the rounding of any summation order) on the given path, for n in {1, 3, 17, 256, 257, 500,
// 1001} (lanes of four and eight, chunks of 256), d = 1..14 (the AVX2 exponent unrolls 12 features, loops
// over more) and D from 1 to 80 (every width of a 36-output panel, one to three panels); the kernel buffer is
// written for n values only.
void expect_reference_values(Path path) {
  std::mt19937_64 rng(11);
  for (const Eigen::Index n : {1, 3, 17, 256, 257, 500, 1001})
    for (Eigen::Index d = 1; d <= 14; ++d) {
      const Eigen::Index outputs = d == 14 ? 80 : 1 + (n + d) % 37;
      const Problem p = make_problem(n, d, outputs, rng);
      const PackedKernelExpansion e(p.centres, p.scale, p.offset, p.coefficients);
      ASSERT_EQ(e.size(), n);
      ASSERT_EQ(e.dim(), d);
      ASSERT_EQ(e.outputs(), outputs);
      const double sentinel = -12345.0;
      std::vector<double> kernel(static_cast<std::size_t>(n) + 5, sentinel);
      Eigen::VectorXd scaled(d);
      Eigen::VectorXd out(outputs);
      evaluate(e, path, p.z, scaled, kernel.data(), out);
      const Eigen::VectorXd want_k = reference_kernel(p);
      for (Eigen::Index i = 0; i < n; ++i)
        ASSERT_NEAR(kernel[static_cast<std::size_t>(i)], want_k(i), 1e-12 * want_k(i))
            << "n " << n << " d " << d << " i " << i;
      for (std::size_t i = static_cast<std::size_t>(n); i < kernel.size(); ++i)
        ASSERT_EQ(kernel[i], sentinel) << "written past n = " << n;
      const Eigen::VectorXd want = p.coefficients.transpose() * want_k;
      const Eigen::VectorXd scale = p.coefficients.cwiseAbs().transpose() * want_k;
      for (Eigen::Index j = 0; j < outputs; ++j)
        ASSERT_NEAR(out(j), want(j), 1e-12 * scale(j)) << "n " << n << " d " << d << " j " << j;
      // Without a kernel buffer the outputs are the same, bit for bit.
      Eigen::VectorXd again(outputs);
      evaluate(e, path, p.z, scaled, nullptr, again);
      ASSERT_EQ(again, out);
    }
}

TEST(KernelExpansion, DispatchedPathEqualsTheEigenExpression) {
  expect_reference_values(Path::kDispatched);
}

TEST(KernelExpansion, PortablePathEqualsTheEigenExpression) {
  expect_reference_values(Path::kGeneric);
}

TEST(KernelExpansion, Avx2PathEqualsTheEigenExpression) {
  SKIP_WITHOUT_AVX2();
  expect_reference_values(Path::kAvx2);
}

TEST(KernelExpansion, Avx512PathEqualsTheEigenExpression) {
  SKIP_WITHOUT_AVX512();
  expect_reference_values(Path::kAvx512);
}

// Path `b` against path `a` on 100 random problems (n < 700, d <= max_d, D <= max_outputs): outputs
// within 1e-12 of sum_i |C_ij| k_i (the rounding of any summation order); kernel values bitwise equal
// when `same_kernel`, else within 1e-12 relative.
void expect_paths_agree(Path a, Path b, bool same_kernel, Eigen::Index max_d, Eigen::Index max_outputs,
                        std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (int rep = 0; rep < 100; ++rep) {
    const Eigen::Index n = 1 + static_cast<Eigen::Index>(rng() % 700);
    const Eigen::Index d = 1 + static_cast<Eigen::Index>(rng() % static_cast<std::uint64_t>(max_d));
    const Eigen::Index outputs =
        1 + static_cast<Eigen::Index>(rng() % static_cast<std::uint64_t>(max_outputs));
    const Problem p = make_problem(n, d, outputs, rng);
    const PackedKernelExpansion e(p.centres, p.scale, p.offset, p.coefficients);
    Eigen::VectorXd scaled(d);
    Eigen::VectorXd ka(n);
    Eigen::VectorXd kb(n);
    Eigen::VectorXd fa(outputs);
    Eigen::VectorXd fb(outputs);
    evaluate(e, a, p.z, scaled, ka.data(), fa);
    evaluate(e, b, p.z, scaled, kb.data(), fb);
    for (Eigen::Index i = 0; i < n; ++i) {
      if (same_kernel)
        ASSERT_TRUE(testing::bitwise_equal(kb(i), ka(i))) << "n " << n << " d " << d << " i " << i;
      else
        ASSERT_NEAR(kb(i), ka(i), 1e-12 * ka(i)) << "n " << n << " d " << d;
    }
    const Eigen::VectorXd scale = p.coefficients.cwiseAbs().transpose() * ka;
    for (Eigen::Index j = 0; j < outputs; ++j) ASSERT_NEAR(fb(j), fa(j), 1e-12 * scale(j)) << "n " << n;
  }
}

// The eight-lane path computes the four-lane path's kernel values bit for bit (the same operations
// per lane) and sums the rows in another order; D up to 80 covers further panels.
TEST(KernelExpansion, Avx512PathHasTheAvx2KernelValues) {
  SKIP_WITHOUT_AVX512();
  expect_paths_agree(Path::kAvx2, Path::kAvx512, true, 14, 80, 15);
}

// The paths agree with each other as closely as each agrees with the reference.
TEST(KernelExpansion, Avx2PathEqualsPortablePath) {
  SKIP_WITHOUT_AVX2();
  expect_paths_agree(Path::kGeneric, Path::kAvx2, false, 12, 40, 12);
}

// Far from every centre each kernel value is below the flush (exp(-700) clamp, kernel_exp.hpp): the
// values and the outputs are exactly 0 on every path, and never subnormal.
TEST(KernelExpansion, FarFromEveryCentreEverythingIsExactlyZero) {
  std::mt19937_64 rng(13);
  const Problem p = make_problem(37, 5, 6, rng);
  const PackedKernelExpansion e(p.centres, p.scale, p.offset, p.coefficients);
  const Eigen::VectorXd far = Eigen::VectorXd::Constant(5, 1e3);
  for (const Path path : {Path::kGeneric, Path::kAvx2, Path::kAvx512}) {
#ifdef IMUPOSE_AVX2_DISPATCH
    if (path == Path::kAvx2 && !cpu_has_avx2()) continue;
    if (path == Path::kAvx512 && !cpu_has_avx512()) continue;
#else
    if (path != Path::kGeneric) continue;
#endif
    Eigen::VectorXd scaled(5);
    Eigen::VectorXd k = Eigen::VectorXd::Constant(37, 1.0);
    Eigen::VectorXd out = Eigen::VectorXd::Constant(6, 1.0);
    evaluate(e, path, far, scaled, k.data(), out);
    EXPECT_EQ(k, Eigen::VectorXd::Zero(37));
    EXPECT_EQ(out, Eigen::VectorXd::Zero(6));
  }
}

// At a centre the exponent is o (up to the rounding of the expanded form, about 4 eps |u|^2): never
// above it, so the kernel value stays within exp's own rounding of exp(o).
TEST(KernelExpansion, AtACentreTheKernelValueIsExpOffset) {
  std::mt19937_64 rng(14);
  const Problem p = make_problem(9, 7, 2, rng);
  const PackedKernelExpansion e(p.centres, p.scale, p.offset, p.coefficients);
  for (Eigen::Index i = 0; i < 9; ++i) {
    const Eigen::VectorXd z = p.centres.row(i).transpose();
    Eigen::VectorXd scaled(7);
    Eigen::VectorXd k(9);
    Eigen::VectorXd out(2);
    e.evaluate(z.data(), scaled.data(), k.data(), out.data());
    EXPECT_LE(k(i), std::exp(p.offset) * (1 + 1e-15));
    EXPECT_NEAR(k(i), std::exp(p.offset), 1e-13 * std::exp(p.offset));
  }
}

}  // namespace
}  // namespace imupose::detail
