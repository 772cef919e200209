// LRU cache of (partial) kernel rows with a byte budget, for the SMO solver (libsvm's Cache class).
//
// Row i holds Q(i, 0..len-1) in the solver's current (permuted) index order. A request for a longer
// prefix than is cached extends the row; the caller fills only the new tail. When the budget is
// exhausted the least recently used rows are freed. swap_index() follows the solver's index swaps
// (shrinking), exactly as libsvm: cached entries at both positions are swapped, and a row that covers
// only one of the two positions is dropped because its tail would be stale.
#pragma once

#include <algorithm>
#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace imupose::detail {

/// std::allocator whose value-initialisation is default-initialisation, so that a cached row grown by
/// resize() is not zeroed first: the caller writes every new entry, and the zeroing was 2.5 % of a
/// person's posetrain.
template <typename T>
struct UninitialisedAllocator : std::allocator<T> {
  template <typename U>
  struct rebind {
    using other = UninitialisedAllocator<U>;
  };
  UninitialisedAllocator() = default;
  template <typename U>
  explicit UninitialisedAllocator(const UninitialisedAllocator<U>& /*other*/) noexcept {}
  template <typename U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

class KernelRowCache {
 public:
  using Row = std::vector<double, UninitialisedAllocator<double>>;

  /// `count` rows of at most `count` entries; `budget_bytes` bounds the stored entries. The budget is
  /// raised to two full rows, because the solver holds the rows of both working-set indices at once.
  KernelRowCache(std::size_t count, std::size_t budget_bytes)
      : rows_(count), prev_(count + 1), next_(count + 1), n_(count) {
    const std::size_t entries = budget_bytes / sizeof(double);
    capacity_ = std::max(entries, 2 * count);
    free_ = capacity_;
    // Sentinel n_ closes the circular LRU list: next_[n_] is the oldest, prev_[n_] the newest.
    prev_[n_] = next_[n_] = n_;
  }

  /// Returns the row pointer and sets `have` to how many leading entries were already cached (the
  /// caller computes entries [have, len)). The pointer stays valid until a later get() evicts it; the
  /// two most recently requested rows are never evicted by one get() since capacity >= 2 full rows.
  double* get(std::size_t index, std::size_t len, std::size_t& have) {
    Row& row = rows_[index];
    if (!row.empty()) unlink(index);
    have = row.size();
    if (len > have) {
      const std::size_t more = len - have;
      while (free_ < more) {
        const std::size_t old = next_[n_];
        unlink(old);
        free_ += rows_[old].size();
        Row().swap(rows_[old]);
      }
      row.resize(len);
      free_ -= more;
    }
    link_newest(index);
    return row.data();
  }

  void swap_index(std::size_t i, std::size_t j) {
    if (i == j) return;
    if (!rows_[i].empty()) unlink(i);
    if (!rows_[j].empty()) unlink(j);
    std::swap(rows_[i], rows_[j]);
    if (!rows_[i].empty()) link_newest(i);
    if (!rows_[j].empty()) link_newest(j);
    if (i > j) std::swap(i, j);
    for (std::size_t h = next_[n_]; h != n_;) {
      const std::size_t following = next_[h];
      Row& row = rows_[h];
      if (row.size() > i) {
        if (row.size() > j) {
          std::swap(row[i], row[j]);
        } else {
          unlink(h);
          free_ += row.size();
          Row().swap(row);
        }
      }
      h = following;
    }
  }

  /// swap_index(i, j) for every pair of `swaps`, in order, with the same outcome (rows, entries, LRU
  /// order, budget) but one pass over the cached rows instead of one per pair. The shrinking swaps
  /// hundreds of indices at once, and each swap_index touches two entries of every cached row: one
  /// random cache miss after another, 9 % of a cross-validation's time. Here each row is visited once
  /// and takes all its swaps while it is in the cache. How a row fares depends only on its length:
  /// a swap exchanges its entries i < j when it covers j, drops it when it covers i but not j, and
  /// leaves it alone otherwise.
  void swap_indices(const std::vector<std::pair<std::size_t, std::size_t>>& swaps) {
    if (swaps.empty()) return;
    // The step at which each cached row (by its index before the swaps) is dropped, if any.
    constexpr std::size_t kNever = static_cast<std::size_t>(-1);
    std::vector<std::pair<std::size_t, std::size_t>> drops;  // (step, row)
    for (std::size_t h = next_[n_]; h != n_; h = next_[h]) {
      Row& row = rows_[h];
      const std::size_t len = row.size();
      std::size_t dropped_at = kNever;
      for (std::size_t step = 0; step < swaps.size(); ++step) {
        const auto [lo, hi] = std::minmax(swaps[step].first, swaps[step].second);
        if (lo == hi || len <= lo) continue;
        if (len <= hi) {
          dropped_at = step;
          break;
        }
        std::swap(row[lo], row[hi]);
      }
      if (dropped_at != kNever) drops.emplace_back(dropped_at, h);
    }
    std::sort(drops.begin(), drops.end());
    // The moves of the rows themselves and the LRU relinks, step by step, with each drop at its step.
    // at_[x]: the row (by its index before the swaps) now at index x; where_[h]: the inverse.
    at_.resize(n_);
    where_.resize(n_);
    for (std::size_t x = 0; x < n_; ++x) at_[x] = where_[x] = x;
    auto drop = drops.begin();
    for (std::size_t step = 0; step < swaps.size(); ++step) {
      const auto [i, j] = swaps[step];
      if (i != j) {
        if (!rows_[i].empty()) unlink(i);
        if (!rows_[j].empty()) unlink(j);
        std::swap(rows_[i], rows_[j]);
        std::swap(at_[i], at_[j]);
        where_[at_[i]] = i;
        where_[at_[j]] = j;
        if (!rows_[i].empty()) link_newest(i);
        if (!rows_[j].empty()) link_newest(j);
      }
      for (; drop != drops.end() && drop->first == step; ++drop) {
        const std::size_t x = where_[drop->second];
        unlink(x);
        free_ += rows_[x].size();
        Row().swap(rows_[x]);
      }
    }
  }

  /// The cached rows from the least to the most recently used, and the free budget (for the tests).
  [[nodiscard]] std::vector<std::size_t> rows_by_age() const {
    std::vector<std::size_t> out;
    for (std::size_t h = next_[n_]; h != n_; h = next_[h]) out.push_back(h);
    return out;
  }
  [[nodiscard]] std::size_t free_entries() const noexcept { return free_; }
  /// Row `index` as cached (empty when not cached).
  [[nodiscard]] const Row& cached_row(std::size_t index) const { return rows_[index]; }

  [[nodiscard]] std::size_t capacity_entries() const noexcept { return capacity_; }

 private:
  void unlink(std::size_t h) {
    next_[prev_[h]] = next_[h];
    prev_[next_[h]] = prev_[h];
  }
  void link_newest(std::size_t h) {
    next_[h] = n_;
    prev_[h] = prev_[n_];
    next_[prev_[h]] = h;
    prev_[n_] = h;
  }

  std::vector<Row> rows_;
  std::vector<std::size_t> prev_;
  std::vector<std::size_t> next_;
  std::vector<std::size_t> at_;     // swap_indices' scratch
  std::vector<std::size_t> where_;  // swap_indices' scratch
  std::size_t n_;
  std::size_t capacity_ = 0;
  std::size_t free_ = 0;
};

}  // namespace imupose::detail
