// A large array of doubles on transparent huge pages where the OS offers them (Linux, THP in
// "madvise" or "always" mode): 2 MB pages instead of 4 KB ones. For the SVM kernel tables
// (rbf_kernel_table.hpp: 72 MB for 3000 frames, read row by row in an order set by the SMO working
// sets) this takes two costs away: the page fault per 4 KB written on the first fill (18 000 per table,
// 7 % of posetrain's CPU time in system calls), and the TLB misses of reading rows spread over more
// memory than the 4 KB-page TLB covers. Elsewhere, or when the kernel refuses, it is ordinary memory:
// the values and every result are the same, only the paging differs.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace imupose::detail {

class HugePageBuffer {
 public:
  /// Huge pages are 2 MB on x86-64 and on arm64 with 4 KB base pages.
  static constexpr std::size_t kHugePage = std::size_t{2} << 20U;

  /// kOrdinary asks for 4 KB pages even where THP is "always": for memory that is written once and
  /// read briefly, where the first fill's cost decides (see below).
  enum class Pages { kHuge, kOrdinary };

  HugePageBuffer() = default;
  /// `count` doubles, uninitialised. Throws std::bad_alloc when the memory is not there.
  explicit HugePageBuffer(std::size_t count, Pages pages = Pages::kHuge) : count_(count) {
    if (count == 0) return;
    const std::size_t bytes = count * sizeof(double);
    if (bytes < kHugePage) {
      data_ = Storage(static_cast<double*>(::operator new(bytes)), Free{false});
      return;
    }
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (p == nullptr) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE) && defined(MADV_NOHUGEPAGE)
    // Advice only: refused, the pages are 4 KB ones.
    (void)::madvise(p, rounded, pages == Pages::kHuge ? MADV_HUGEPAGE : MADV_NOHUGEPAGE);
#else
    (void)pages;
#endif
    data_ = Storage(static_cast<double*>(p), Free{true});
  }

  [[nodiscard]] double* data() noexcept {
    return data_.get();
  }
  [[nodiscard]] const double* data() const noexcept {
    return data_.get();
  }
  [[nodiscard]] std::size_t size() const noexcept {
    return count_;
  }

 private:
  /// std::aligned_alloc memory goes back through std::free, the rest through operator delete.
  struct Free {
    bool aligned = false;
    void operator()(double* p) const noexcept {
      if (aligned)
        std::free(p);
      else
        ::operator delete(p);
    }
  };
  using Storage = std::unique_ptr<double, Free>;
  std::size_t count_ = 0;
  Storage data_{nullptr, Free{}};
};

}  // namespace imupose::detail
