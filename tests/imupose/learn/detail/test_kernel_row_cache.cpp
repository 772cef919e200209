// detail::KernelRowCache: swap_indices (one pass for a whole shrinking) leaves the cache exactly as
// swap_index applied pair by pair: the same rows at the same indices with the same entries, the same
// LRU order and the same free budget, for random caches (rows of every length, some never cached) and
// random swap sequences (pairs in either order, repeated indices, i == j).
#include "imupose/learn/detail/kernel_row_cache.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace imupose::detail {
namespace {

// A cache of n rows filled by `requests` random get()s (lengths 1..n, entries that name their row and
// position), within a budget that forces evictions.
KernelRowCache random_cache(std::size_t n, std::mt19937_64& rng) {
  std::uniform_int_distribution<std::size_t> index(0, n - 1);
  std::uniform_int_distribution<std::size_t> length(1, n);
  KernelRowCache cache(n, (n * n / 3 + 2) * sizeof(double));
  for (int r = 0; r < static_cast<int>(2 * n); ++r) {
    const std::size_t i = index(rng);
    const std::size_t len = length(rng);
    std::size_t have = 0;
    double* row = cache.get(i, len, have);
    for (std::size_t k = have; k < len; ++k) row[k] = static_cast<double>(i * 1000 + k);
  }
  return cache;
}

void expect_same(const KernelRowCache& a, const KernelRowCache& b, std::size_t n, int trial) {
  ASSERT_EQ(a.rows_by_age(), b.rows_by_age()) << "trial " << trial;
  ASSERT_EQ(a.free_entries(), b.free_entries()) << "trial " << trial;
  for (std::size_t i = 0; i < n; ++i)
    ASSERT_EQ(a.cached_row(i), b.cached_row(i)) << "trial " << trial << " row " << i;
}

TEST(KernelRowCache, BatchedSwapsEqualSwapsOneByOne) {
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t n = 2 + static_cast<std::size_t>(trial % 40);
    std::uniform_int_distribution<std::size_t> index(0, n - 1);
    std::mt19937_64 fill(static_cast<std::uint64_t>(trial));
    KernelRowCache one_by_one = random_cache(n, fill);
    std::mt19937_64 same_fill(static_cast<std::uint64_t>(trial));
    KernelRowCache batched = random_cache(n, same_fill);
    expect_same(one_by_one, batched, n, trial);
    std::vector<std::pair<std::size_t, std::size_t>> swaps;
    const std::size_t count = static_cast<std::size_t>(trial % 13);
    for (std::size_t s = 0; s < count; ++s) swaps.emplace_back(index(rng), index(rng));
    for (const auto& [i, j] : swaps) one_by_one.swap_index(i, j);
    batched.swap_indices(swaps);
    expect_same(one_by_one, batched, n, trial);
  }
}

// The shrinking's own pattern: i ascending, each with the last index of a shrinking active set.
TEST(KernelRowCache, BatchedShrinkingSwapsEqualSwapsOneByOne) {
  std::mt19937_64 rng(22);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = 8 + static_cast<std::size_t>(trial % 60);
    std::mt19937_64 fill(static_cast<std::uint64_t>(trial) + 1000);
    KernelRowCache one_by_one = random_cache(n, fill);
    std::mt19937_64 same_fill(static_cast<std::uint64_t>(trial) + 1000);
    KernelRowCache batched = random_cache(n, same_fill);
    std::vector<std::pair<std::size_t, std::size_t>> swaps;
    std::size_t active = n;
    for (std::size_t i = 0; i + 1 < active; ++i)
      if (rng() % 3 == 0) swaps.emplace_back(i, --active);
    for (const auto& [i, j] : swaps) one_by_one.swap_index(i, j);
    batched.swap_indices(swaps);
    expect_same(one_by_one, batched, n, trial);
  }
}

}  // namespace
}  // namespace imupose::detail
