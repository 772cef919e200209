#include "server/huge_pages.hpp"

#include <sys/mman.h>

#include <cerrno>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace imupose::server {

namespace {
#ifdef MADV_COLLAPSE
constexpr int kMadvCollapse = MADV_COLLAPSE;
#else
constexpr int kMadvCollapse = 25;  // Linux 6.1 (uapi asm-generic/mman-common.h); older kernels: EINVAL
#endif
}  // namespace

HugePageOutcome back_with_huge_pages() noexcept {
  constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;
  HugePageOutcome out;
  std::FILE* maps = std::fopen("/proc/self/maps", "re");
  if (maps == nullptr) {
    out.error = errno;
    return out;
  }
  char line[4096];
  while (std::fgets(line, sizeof line, maps) != nullptr) {
    std::uintptr_t begin = 0;
    std::uintptr_t end = 0;
    char perms[8] = {0};
    int path_at = 0;
    // "begin-end perms offset dev inode [path]"
    if (std::sscanf(line, "%" SCNxPTR "-%" SCNxPTR " %7s %*s %*s %*s %n", &begin, &end, perms, &path_at) < 3)
      continue;
    const char* path = line + path_at;
    const bool anonymous = path[0] == '\n' || path[0] == '\0' || std::strncmp(path, "[heap]", 6) == 0;
    if (std::strcmp(perms, "rw-p") != 0 || !anonymous) continue;  // not stacks ([stack]) or files
    begin = (begin + kHugePage - 1) & ~(kHugePage - 1);
    end &= ~(kHugePage - 1);
    if (end <= begin) continue;
    void* p = reinterpret_cast<void*>(begin);  // NOLINT(performance-no-int-to-ptr): from /proc/self/maps
    const std::size_t n = end - begin;
    if (::madvise(p, n, MADV_HUGEPAGE) != 0 || ::madvise(p, n, kMadvCollapse) != 0) {
      out.error = errno;
      continue;
    }
    out.bytes += n;
  }
  std::fclose(maps);
  return out;
}

}  // namespace imupose::server
