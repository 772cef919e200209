#include "cli/batch_memory.hpp"

#include <cstddef>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace imupose::cli {

void keep_freed_memory_for_reuse() noexcept {
#if defined(__GLIBC__)
  // 32 MB is the largest mmap threshold glibc accepts on 64-bit (half its heap size); larger blocks
  // (the SVM kernel tables) are still mapped and unmapped, each on huge pages (huge_page_buffer.hpp).
  constexpr int kMmapThreshold = 32 << 20;
  // Never trim: a tool's heap shrinks at exit. (INT_MAX: the largest value the option takes.)
  constexpr int kTrimThreshold = 0x7fffffff;
  (void)::mallopt(M_MMAP_THRESHOLD, kMmapThreshold);
  (void)::mallopt(M_TRIM_THRESHOLD, kTrimThreshold);
#endif
}

}  // namespace imupose::cli
