// detail::gather_q_row: Q_ik = y_i y_k K_ik read from a kernel table row at permuted positions, the
// scalar path against the plain product and the AVX2 path against the scalar one, bit for bit, for
// every offset and length mod 4 and kernel values that include exact zeros (an underflowed exp).
#include "imupose/learn/detail/kernel_row_gather.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <random>
#include <vector>

#include "support/cpu_kernel_checks.hpp"

namespace imupose::detail {
namespace {

using testing::bitwise_equal;

struct GatherCase {
  std::vector<double> kernel_row;
  std::vector<Eigen::Index> column;
  std::vector<signed char> label;
};

GatherCase random_case(std::size_t table, std::size_t n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> coin(0, 9);
  GatherCase c;
  for (std::size_t k = 0; k < table; ++k) c.kernel_row.push_back(coin(rng) == 0 ? 0.0 : u(rng));
  std::vector<Eigen::Index> all(table);
  std::iota(all.begin(), all.end(), Eigen::Index{0});
  std::shuffle(all.begin(), all.end(), rng);
  c.column.assign(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(n));
  for (std::size_t k = 0; k < n; ++k) c.label.push_back(coin(rng) % 2 == 0 ? 1 : -1);
  return c;
}

TEST(KernelRowGather, ScalarPathIsTheSignedProduct) {
  std::mt19937_64 rng(3);
  const GatherCase c = random_case(300, 200, rng);
  for (const signed char y_i : {1, -1}) {
    std::vector<double> out(200, -7.0);
    gather_q_row_generic(c.kernel_row.data(), c.column.data(), c.label.data(), y_i, 5, 190, out.data());
    for (std::size_t k = 0; k < 200; ++k) {
      const double want = k < 5 || k >= 190 ? -7.0 : y_i * c.label[k] * c.kernel_row[c.column[k]];
      ASSERT_TRUE(bitwise_equal(out[k], want)) << "k " << k;
    }
  }
}

TEST(KernelRowGather, Avx2PathGivesTheScalarDoubles) {
  SKIP_WITHOUT_AVX2();
#ifdef IMUPOSE_AVX2_DISPATCH
  std::mt19937_64 rng(4);
  for (std::size_t n = 0; n < 40; ++n) {
    const GatherCase c = random_case(64, n, rng);
    for (std::size_t first = 0; first <= std::min<std::size_t>(n, 5); ++first) {
      for (const signed char y_i : {1, -1}) {
        std::vector<double> want(n + 1, 3.0);
        std::vector<double> got(n + 1, 3.0);
        gather_q_row_generic(c.kernel_row.data(), c.column.data(), c.label.data(), y_i, first, n,
                             want.data());
        gather_q_row_avx2(c.kernel_row.data(), c.column.data(), c.label.data(), y_i, first, n, got.data());
        for (std::size_t k = 0; k <= n; ++k)
          ASSERT_TRUE(bitwise_equal(got[k], want[k])) << "n " << n << " first " << first << " k " << k;
      }
    }
  }
#endif
}

}  // namespace
}  // namespace imupose::detail
