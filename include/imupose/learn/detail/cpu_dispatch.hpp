// Runtime CPU dispatch for the few kernels that are worth it: the per-frame ones (kernel_exp.hpp,
// squared_distances.hpp, lower_solve.hpp, kernel_expansion.hpp), the SMO solver's inner passes
// (smo_working_set.hpp, kernel_row_gather.hpp) and the GP fit's GEMM micro-kernel (packed_gemm.hpp).
// Builds for baseline x86-64 (SSE2, the portable default) get an AVX2 version of each (the kernel
// expansion, the working-set passes and the GEMM micro-kernel also an AVX-512 one), compiled through
// the `target` function attribute and chosen once per process from
// CPUID; builds that already target AVX2 (-DIMUPOSE_NATIVE=ON) and other architectures use the plain
// (Eigen) code, which the compiler vectorises for them.
#pragma once

#if !defined(__AVX2__) && (defined(__x86_64__) || defined(__i386__)) && \
    (defined(__GNUC__) || defined(__clang__))
#define IMUPOSE_AVX2_DISPATCH 1
#include <immintrin.h>

#include <cstdlib>
#endif

namespace imupose::detail {

#ifdef IMUPOSE_AVX2_DISPATCH
/// True when the CPU and the OS support AVX2 and FMA (the compiler runtime's CPUID check includes the
/// OS's XSAVE state), read once. IMUPOSE_NO_AVX2=1 in the environment forces the portable path (for
/// benchmarks and the tests that compare both paths).
inline bool cpu_has_avx2() noexcept {
  static const bool has = [] {
    const char* off = std::getenv("IMUPOSE_NO_AVX2");
    if (off != nullptr && off[0] != '\0' && off[0] != '0') return false;
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0 && __builtin_cpu_supports("fma") != 0;
  }();
  return has;
}

/// True when cpu_has_avx2() and the CPU and the OS also support AVX-512F (the 512-bit registers and
/// their mask registers), read once. IMUPOSE_NO_AVX512=1 forces the AVX2 paths instead
/// (IMUPOSE_NO_AVX2=1 turns off both).
inline bool cpu_has_avx512() noexcept {
  static const bool has = [] {
    const char* off = std::getenv("IMUPOSE_NO_AVX512");
    if (off != nullptr && off[0] != '\0' && off[0] != '0') return false;
    __builtin_cpu_init();
    return cpu_has_avx2() && __builtin_cpu_supports("avx512f") != 0;
  }();
  return has;
}
#endif

}  // namespace imupose::detail
