// Memory behaviour for the training tools (posetrain, poseeval). Training allocates and frees the
// same large blocks thousands of times: the SMO solver's kernel-row cache (up to its byte budget,
// rows of 10-40 KB) once per binary problem, and the GP fits' M×M matrices once per likelihood
// evaluation. glibc's default gives memory back to the OS once 128 KB are free at the top of a heap,
// and serves blocks above a (dynamic) threshold by mmap, so every new problem faulted its pages in
// again: about 150 000 page faults, 0.4-0.5 s of system time in posetrain for one person. Keeping
// freed memory for reuse removes them; the peak stays what the tool allocates at once.
#pragma once

namespace imupose::cli {

/// Tunes the C allocator (glibc: mallopt) to keep freed memory for reuse and to serve blocks up to
/// 32 MB from its heaps. Without glibc it does nothing. Call once, early in main().
void keep_freed_memory_for_reuse() noexcept;

}  // namespace imupose::cli
