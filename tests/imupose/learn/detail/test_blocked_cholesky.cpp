// The blocked dense kernels of the GP likelihood against Eigen's dense equivalents, for sizes below,
// at and across the block sizes, and bitwise independence of the thread count.
#include "imupose/learn/detail/blocked_cholesky.hpp"

#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace imupose::detail {
namespace {

// An SE kernel matrix of m random 3-d points plus a nugget: SPD with a condition number near 1e4.
Eigen::MatrixXd spd(Eigen::Index m, unsigned seed) {
  std::srand(seed);
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(m, 3) * 2.0;
  Eigen::MatrixXd k(m, m);
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index i = 0; i < m; ++i) k(i, j) = std::exp(-0.5 * (x.row(i) - x.row(j)).squaredNorm());
  k.diagonal().array() += 1e-2;
  return k;
}

Eigen::MatrixXd lower(const Eigen::MatrixXd& a) {
  return a.triangularView<Eigen::Lower>();
}

TEST(PackedGemm, MatchesEigenForEveryLayoutAndEdgeShape) {
  std::srand(3);
  GemmScratch scratch;
  for (const Eigen::Index m : {1, 7, 8, 9, 61})
    for (const Eigen::Index n : {1, 5, 6, 13})
      for (const Eigen::Index k : {1, 3, 255, 256, 300}) {
        const Eigen::MatrixXd a = Eigen::MatrixXd::Random(m, k), at = a.transpose();
        const Eigen::MatrixXd b = Eigen::MatrixXd::Random(k, n), bt = b.transpose();
        const Eigen::MatrixXd c0 = Eigen::MatrixXd::Random(m, n);
        const Eigen::MatrixXd want = c0 - 0.5 * a * b;
        Eigen::MatrixXd c = c0;
        gemm_add(m, n, k, -0.5, StridedView::col_major(a.data(), m, 0, 0),
                 StridedView::col_major(b.data(), k, 0, 0), c.data(), m, scratch);
        EXPECT_LT((c - want).cwiseAbs().maxCoeff(), 1e-12 * static_cast<double>(k))
            << m << " " << n << " " << k;
        c = c0;
        gemm_add(m, n, k, -0.5, StridedView::col_major_transposed(at.data(), k, 0, 0),
                 StridedView::col_major_transposed(bt.data(), n, 0, 0), c.data(), m, scratch);
        EXPECT_LT((c - want).cwiseAbs().maxCoeff(), 1e-12 * static_cast<double>(k))
            << m << " " << n << " " << k;
      }
}

#ifdef IMUPOSE_AVX2_DISPATCH
TEST(PackedGemm, Avx2MicroKernelAgreesWithThePortableOneToRounding) {
  if (!cpu_has_avx2()) GTEST_SKIP() << "no AVX2/FMA on this CPU";
  std::srand(5);
  const Eigen::Index depth = 200;
  const Eigen::VectorXd a = Eigen::VectorXd::Random(kGemmRows * depth);
  const Eigen::VectorXd b = Eigen::VectorXd::Random(kGemmCols * depth);
  Eigen::MatrixXd c1 = Eigen::MatrixXd::Random(kGemmRows + 3, kGemmCols);  // leading dimension 11
  Eigen::MatrixXd c2 = c1;
  gemm_micro_generic(a.data(), b.data(), depth, 2.0, c1.data(), c1.rows());
  gemm_micro_avx2(a.data(), b.data(), depth, 2.0, c2.data(), c2.rows());
  EXPECT_LT((c1 - c2).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(c1.bottomRows(3), c2.bottomRows(3));  // rows beyond the tile untouched
}

TEST(PackedGemm, Avx512MicroKernelIsBitwiseTheAvx2One) {
  if (!cpu_has_avx512()) GTEST_SKIP() << "no AVX-512F on this CPU (or IMUPOSE_NO_AVX512 set)";
  std::srand(6);
  for (const Eigen::Index depth : {Eigen::Index{1}, Eigen::Index{7}, Eigen::Index{256}}) {
    const Eigen::VectorXd a = Eigen::VectorXd::Random(kGemmRows * depth);
    const Eigen::VectorXd b = Eigen::VectorXd::Random(kGemmCols * depth);
    Eigen::MatrixXd c1 = Eigen::MatrixXd::Random(kGemmRows + 3, kGemmCols);
    Eigen::MatrixXd c2 = c1;
    gemm_micro_avx2(a.data(), b.data(), depth, -0.75, c1.data(), c1.rows());
    gemm_micro_avx512(a.data(), b.data(), depth, -0.75, c2.data(), c2.rows());
    EXPECT_EQ(c1, c2) << "depth " << depth;  // rows beyond the tile untouched too
  }
}
#endif

class BlockedCholesky : public ::testing::TestWithParam<int> {};

TEST_P(BlockedCholesky, FactorInverseGramAndSolvesMatchEigen) {
  const Eigen::Index m = GetParam();
  const Eigen::MatrixXd k = spd(m, 11);
  DenseWorkers dw(2);
  Eigen::MatrixXd l = k;
  ASSERT_TRUE(cholesky_lower(l, dw));
  const Eigen::MatrixXd want_l = k.llt().matrixL();
  EXPECT_LT((lower(l) - want_l).cwiseAbs().maxCoeff(), 1e-11);

  Eigen::MatrixXd li(m, m);
  invert_lower(l, li, dw);
  EXPECT_EQ(li.triangularView<Eigen::StrictlyUpper>().toDenseMatrix(), Eigen::MatrixXd::Zero(m, m));
  EXPECT_LT((li * lower(l) - Eigen::MatrixXd::Identity(m, m)).cwiseAbs().maxCoeff(), 1e-10);

  Eigen::MatrixXd gram(m, m);
  for (Eigen::Index jb = 0; jb < block_count(m); ++jb) lower_gram_block_column(li, jb, gram, dw.scratch[0]);
  const Eigen::MatrixXd k_inv = k.inverse();
  EXPECT_LT((lower(gram) - lower(k_inv)).cwiseAbs().maxCoeff(), 1e-9 * k_inv.cwiseAbs().maxCoeff());

  const Eigen::MatrixXd y = Eigen::MatrixXd::Random(m, 35);
  Eigen::MatrixXd z = y;
  solve_lower(l, z, dw);
  EXPECT_LT((lower(l) * z - y).cwiseAbs().maxCoeff(), 1e-10);
  solve_lower_transposed(l, z, dw);
  EXPECT_LT((k * z - y).cwiseAbs().maxCoeff(), 1e-9);
}

// Below one block, exactly one, a partial last block, several; 1100 uses the larger block of M >= 1024.
INSTANTIATE_TEST_SUITE_P(Sizes, BlockedCholesky, ::testing::Values(1, 5, 64, 65, 200, 1100));

TEST(BlockedCholesky, ResultsAreBitwiseTheSameForAnyThreadCount) {
  const Eigen::Index m = 300;
  const Eigen::MatrixXd k = spd(m, 13);
  const Eigen::MatrixXd y = Eigen::MatrixXd::Random(m, 20);
  auto run = [&](unsigned threads) {
    DenseWorkers dw(threads);
    Eigen::MatrixXd l = k;
    EXPECT_TRUE(cholesky_lower(l, dw));
    Eigen::MatrixXd li(m, m), gram(m, m), z = y;
    invert_lower(l, li, dw);
    dw.pool.run(static_cast<std::size_t>(block_count(m)), [&](std::size_t jb, unsigned w) {
      lower_gram_block_column(li, static_cast<Eigen::Index>(jb), gram, dw.scratch[w]);
    });
    solve_lower(l, z, dw);
    solve_lower_transposed(l, z, dw);
    return std::make_tuple(lower(l), lower(li), lower(gram), z);
  };
  const auto one = run(1);
  const auto two = run(2);
  const auto three = run(3);
  EXPECT_TRUE(one == two);
  EXPECT_TRUE(one == three);
}

TEST(BlockedCholesky, ReportsAMatrixThatIsNotPositiveDefinite) {
  Eigen::MatrixXd k = spd(150, 17);
  k(100, 100) = -1.0;  // a negative pivot in the second block
  DenseWorkers dw(2);
  EXPECT_FALSE(cholesky_lower(k, dw));
  Eigen::MatrixXd nan = spd(70, 19);
  nan(3, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(cholesky_lower(nan, dw));
}

TEST(WorkerPool, RunsEveryTaskOnceAndRethrowsTheFirstError) {
  WorkerPool pool(3);
  EXPECT_EQ(pool.size(), 3U);
  std::vector<int> hits(100, 0);
  pool.run(hits.size(), [&](std::size_t t, unsigned w) {
    EXPECT_LT(w, 3U);
    ++hits[t];
  });
  EXPECT_EQ(std::count(hits.begin(), hits.end(), 1), 100);
  try {
    pool.run(10, [](std::size_t t, unsigned) {
      if (t == 4 || t == 7) throw std::runtime_error(std::to_string(t));
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "4");
  }
  pool.run(5, [&](std::size_t t, unsigned) { hits[t] = 0; });  // still usable afterwards
  EXPECT_EQ(hits[4], 0);
}

TEST(WorkerPool, BackToBackRunsNeverMixTheirTasks) {
  // Thousands of short runs in a row, as a blocked factorisation makes them: a worker that wakes for a
  // run the caller already finished must not run a later run's tasks, and no task may run twice or be
  // missed. Each run adds its own number to its tasks' slots, so the sums show any mix-up.
  WorkerPool pool(3);
  std::vector<std::uint64_t> sums(8, 0), want(8, 0);
  for (std::uint64_t r = 1; r <= 5000; ++r) {
    const std::size_t count = 2 + r % 7;
    pool.run(count, [&, r](std::size_t t, unsigned) { sums[t] += r; });
    for (std::size_t t = 0; t < count; ++t) want[t] += r;
    ASSERT_EQ(sums, want) << "after run " << r;
  }
}

}  // namespace
}  // namespace imupose::detail
