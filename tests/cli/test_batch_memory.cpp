// cli::keep_freed_memory_for_reuse (glibc): afterwards a 16 MB block comes from the heap, not from a
// fresh mapping, and freeing it leaves the heap as large as it was (nothing given back to the OS), so
// the next block of that size takes no page faults. Without the call glibc maps a block that large.
#include "cli/batch_memory.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace {

TEST(BatchMemory, LargeBlocksComeFromTheHeapAndStayThereWhenFreed) {
#if !defined(__GLIBC__) || !(__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 33))
  GTEST_SKIP() << "needs glibc >= 2.33 (mallinfo2)";
#else
  constexpr std::size_t kBytes = std::size_t{16} << 20U;
  {
    // glibc's default: a block this large is mapped on its own.
    const std::size_t mapped = mallinfo2().hblkhd;
    void* p = std::malloc(kBytes);
    ASSERT_NE(p, nullptr);
    EXPECT_GE(mallinfo2().hblkhd, mapped + kBytes);
    std::free(p);
  }
  imupose::cli::keep_freed_memory_for_reuse();
  const std::size_t mapped = mallinfo2().hblkhd;
  void* p = std::malloc(kBytes);
  ASSERT_NE(p, nullptr);
  std::memset(p, 1, kBytes);
  EXPECT_EQ(mallinfo2().hblkhd, mapped) << "the block was mapped, not taken from the heap";
  const std::size_t heap = mallinfo2().arena;
  EXPECT_GE(heap, kBytes);
  std::free(p);
  EXPECT_EQ(mallinfo2().arena, heap) << "freeing the block shrank the heap";
#endif
}

}  // namespace
