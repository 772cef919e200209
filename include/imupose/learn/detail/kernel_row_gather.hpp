// A row of the SMO matrix Q_ik = y_i y_k K_ik read from a shared kernel table (rbf_kernel_table.hpp):
// the solver's variables are a permuted subset of the table's samples, so row i of Q is a gather of
// table row i at the variables' table positions, with the sign of y_i y_k. Computing such rows is a
// tenth of a cross-validation's time; on AVX2 CPUs (portable x86-64 builds, cpu_dispatch.hpp) four
// entries go at a time. The sign is applied by flipping the sign bit where
// y_k differs from y_i, which for a kernel value (never negative, never NaN) is exactly the product
// (y_i y_k) K_ik of the scalar code: both paths give the same doubles (test_kernel_row_gather.cpp).
//
// A cross-validation's table is larger than the last-level cache (3000 frames: 72 MB), so a gather's
// entries come from memory, each one a dependent miss at a position the hardware prefetcher cannot
// guess. The whole table row (3000 frames: 24 KB) is therefore requested first, one prefetch per cache
// line, which lets the misses overlap: the CV benchmark took 0.69× the time with it on a machine with
// a 32 MB L3 (docs/training.md).
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstring>

#include "imupose/learn/detail/cpu_dispatch.hpp"

namespace imupose::detail {

/// out[k] = y_i y[k] kernel_row[column[k]] for k in [first, last), scalar (the portable path).
inline void gather_q_row_generic(const double* kernel_row, const Eigen::Index* column, const signed char* y,
                                 signed char y_i, std::size_t first, std::size_t last, double* out) {
  const double yi = y_i;
  for (std::size_t k = first; k < last; ++k) out[k] = yi * static_cast<double>(y[k]) * kernel_row[column[k]];
}

#ifdef IMUPOSE_AVX2_DISPATCH
/// The same, four entries at a time.
__attribute__((target("avx2"))) inline void gather_q_row_avx2(const double* kernel_row,
                                                              const Eigen::Index* column,
                                                              const signed char* y, signed char y_i,
                                                              std::size_t first, std::size_t last,
                                                              double* out) {
  static_assert(sizeof(Eigen::Index) == 8, "the gather reads 64-bit table positions");
  const __m256i label_i = _mm256_set1_epi64x(y_i);
  const __m256d sign = _mm256_set1_pd(-0.0);
  std::size_t k = first;
  for (; k + 4 <= last; k += 4) {
    int labels = 0;
    std::memcpy(&labels, y + k, 4);
    const __m256i same = _mm256_cmpeq_epi64(_mm256_cvtepi8_epi64(_mm_cvtsi32_si128(labels)), label_i);
    // Four plain loads, not vgatherqpd: the hardware gather took 1.5x their time on an AMD Zen 5
    // (2400-entry rows of a 72 MB table: 3.7 against 2.4 us cold, 2.0 against 1.2 us in cache).
    const __m256d value = _mm256_set_pd(kernel_row[column[k + 3]], kernel_row[column[k + 2]],
                                        kernel_row[column[k + 1]], kernel_row[column[k]]);
    _mm256_storeu_pd(out + k, _mm256_xor_pd(value, _mm256_andnot_pd(_mm256_castsi256_pd(same), sign)));
  }
  gather_q_row_generic(kernel_row, column, y, y_i, k, last, out);
}
#endif

/// Asks for the `length` doubles from `row` in the cache ahead of their use (a hint, no effect on
/// results).
inline void prefetch_row(const double* row, std::size_t length) {
#if defined(__GNUC__) || defined(__clang__)
  constexpr std::size_t kLine = 64 / sizeof(double);
  for (std::size_t c = 0; c < length; c += kLine) __builtin_prefetch(row + c, 0, 3);
#else
  (void)row;
  (void)length;
#endif
}

/// out[k] = y_i y[k] kernel_row[column[k]] for k in [first, last), on the CPU's best path;
/// `row_length` is the table row's length (every column[k] is below it), prefetched first.
inline void gather_q_row(const double* kernel_row, std::size_t row_length, const Eigen::Index* column,
                         const signed char* y, signed char y_i, std::size_t first, std::size_t last,
                         double* out) {
  prefetch_row(kernel_row, row_length);
#ifdef IMUPOSE_AVX2_DISPATCH
  if (cpu_has_avx2()) {
    gather_q_row_avx2(kernel_row, column, y, y_i, first, last, out);
    return;
  }
#endif
  gather_q_row_generic(kernel_row, column, y, y_i, first, last, out);
}

}  // namespace imupose::detail
