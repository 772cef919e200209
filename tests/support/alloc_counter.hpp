// Counts heap allocations in a test binary, to assert that real-time paths are allocation-free.
// Include FIRST (before any Eigen header) in exactly ONE translation unit per test program: it replaces
// the global operator new and turns on Eigen's runtime malloc check (Eigen allocates with std::malloc,
// which operator new does not see), routing Eigen's check to a counter instead of an abort.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace imupose::test {
inline std::atomic<long>& allocation_count() {
  static std::atomic<long> n{0};
  return n;
}
inline void eigen_assert_failed() {
  ++allocation_count();
}
}  // namespace imupose::test

#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x)                               \
  do {                                                \
    if (!(x)) ::imupose::test::eigen_assert_failed(); \
  } while (false)

#include <Eigen/Core>

namespace imupose::test {
/// Allocations (operator new or Eigen heap) made while the scope is alive.
class AllocationScope {
 public:
  AllocationScope() : start_(allocation_count().load()) { Eigen::internal::set_is_malloc_allowed(false); }
  ~AllocationScope() { Eigen::internal::set_is_malloc_allowed(true); }
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;
  [[nodiscard]] long allocations() const { return allocation_count().load() - start_; }

 private:
  long start_;
};
}  // namespace imupose::test

// noinline: GCC's -Wmismatched-new-delete fires when an inlined delete calls free() on memory it
// traced to operator new; these replacements pair malloc/free on purpose.
__attribute__((noinline)) void* operator new(std::size_t size) {
  ++imupose::test::allocation_count();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void* operator new[](std::size_t size) {
  return operator new(size);
}
__attribute__((noinline)) void operator delete(void* p) noexcept {
  std::free(p);
}
__attribute__((noinline)) void operator delete[](void* p) noexcept {
  std::free(p);
}
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
__attribute__((noinline)) void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
