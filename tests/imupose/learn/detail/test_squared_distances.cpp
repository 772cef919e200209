// detail::weighted_squared_distances: the weighted sum over features, and the dispatched AVX2 path
// bitwise equal to the portable one.
#include "imupose/learn/detail/squared_distances.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <random>

#include "support/cpu_kernel_checks.hpp"

namespace imupose::detail {
namespace {

using testing::bitwise_equal;
using testing::random_matrix;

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

}  // namespace
}  // namespace imupose::detail
