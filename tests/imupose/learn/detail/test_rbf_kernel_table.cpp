// detail::RbfKernelTable and rbf_kernel_row: the RBF values, symmetry, and the property the SMO solver's
// bit-identity rests on: an entry does not depend on the row, its position in a request or the length.
#include "imupose/learn/detail/rbf_kernel_table.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <random>

namespace imupose::detail {
namespace {

RowMajorSamples random_samples(Eigen::Index n, Eigen::Index d, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  RowMajorSamples x(n, d);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index k = 0; k < d; ++k) x(i, k) = normal(rng);
  return x;
}

TEST(RbfKernelTable, HoldsTheRbfKernelOfEveryPair) {
  // 41 samples: within one tile of the mirror step; 150: tiles of 64 with a ragged last one.
  for (const Eigen::Index n : {Eigen::Index{41}, Eigen::Index{150}}) {
    const RowMajorSamples x = random_samples(n, 7, 1);
    const double gamma = 0.3;
    const RbfKernelTable table(x, gamma, 2);
    ASSERT_EQ(table.rows(), n);
    EXPECT_EQ(table.gamma(), gamma);
    EXPECT_EQ(RbfKernelTable::bytes_for(static_cast<std::size_t>(n)),
              static_cast<std::size_t>(n * n) * sizeof(double));
    for (Eigen::Index i = 0; i < n; ++i) {
      EXPECT_EQ(table.row(i)[i], 1.0);
      for (Eigen::Index k = 0; k < n; ++k) {
        const double arg = -gamma * (x.row(i) - x.row(k)).squaredNorm();
        const double expected = std::exp(arg);
        // The distance's rounding (summation order) is scaled by |arg| in exp's relative error.
        ASSERT_NEAR(table.row(i)[k], expected, 1e-15 * (1 + std::abs(arg)) * expected) << i << "," << k;
        ASSERT_EQ(table.row(i)[k], table.row(k)[i]) << "symmetric bit for bit";
      }
    }
  }
}

TEST(RbfKernelTable, ThreadCountDoesNotChangeAnEntry) {
  const RowMajorSamples x = random_samples(133, 5, 2);
  const RbfKernelTable one(x, 0.7, 1);
  const RbfKernelTable three(x, 0.7, 3);
  for (Eigen::Index i = 0; i < 133; ++i)
    for (Eigen::Index k = 0; k < 133; ++k) ASSERT_EQ(one.row(i)[k], three.row(i)[k]);
}

TEST(RbfKernelRow, EntryIsIndependentOfPositionAndLength) {
  // The solver asks for row prefixes of any length in a permuted order; every request must give the
  // table's doubles, including the last entry of an odd-length request.
  const RowMajorSamples x = random_samples(29, 9, 3);
  const double gamma = 0.45;
  const RbfKernelTable table(x, gamma, 1);
  std::mt19937_64 rng(4);
  Eigen::ArrayXd out(30);
  for (int rep = 0; rep < 300; ++rep) {
    const auto i = static_cast<Eigen::Index>(rng() % 29);
    const auto start = static_cast<Eigen::Index>(rng() % 29);
    const auto n = static_cast<Eigen::Index>(1 + rng() % static_cast<unsigned>(29 - start));
    rbf_kernel_row(x.middleRows(start, n), x.row(i), gamma, out);
    for (Eigen::Index k = 0; k < n; ++k)
      ASSERT_EQ(out(k), table.row(i)[start + k]) << "row " << i << " entry " << start + k << " of " << n;
  }
}

}  // namespace
}  // namespace imupose::detail
