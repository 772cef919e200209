// Backs the process's anonymous memory with transparent huge pages (config key realtime.huge_pages).
//
// A frame's estimate reads the active GPs' model memory (the 6 x 500 test model: ~1 MB of Cholesky
// factor per GP for the variance). With CPU-bound neighbours the caches and the TLB are cold again by
// the next frame, 10 ms later; with 4 KiB pages that is one page walk per 4 KiB touched, and on a
// virtual machine each walk is two-dimensional. With 2 MiB pages the whole model takes a few TLB
// entries (measured: docs/poseserver.md, "Latency under load").
#pragma once

#include <cstddef>

namespace imupose::server {

struct HugePageOutcome {
  std::size_t bytes = 0;  ///< anonymous memory now in huge pages
  int error = 0;          ///< the last madvise() errno (0: none failed)
};

/// madvise(MADV_HUGEPAGE) and madvise(MADV_COLLAPSE) (Linux >= 6.1) on every private anonymous
/// read-write mapping of the process (the heap and malloc's own mappings: the model's matrices), each
/// shrunk to whole 2 MiB pages. Collapsing populates those pages, so the resident size can grow by up
/// to 2 MiB per mapping. Needs no privilege; refused when transparent huge pages are `never`. Call
/// after start-up (model loaded) and before mlockall(). Never throws.
HugePageOutcome back_with_huge_pages() noexcept;

}  // namespace imupose::server
