// C += s · A · B for small-to-medium blocks of the GP fit's dense linear algebra (blocked Cholesky,
// triangular inverse, K⁻¹ and the triangular solves in blocked_cholesky.hpp). A and B are strided views,
// so a transpose is only a swap of strides: the operands are copied ("packed") into contiguous panels of
// 8 rows of A and 6 columns of B per 256-long slice of the inner dimension (Goto & van de Geijn 2008),
// which also keeps the inner loop free of TLB misses on large leading dimensions.
//
// Why not Eigen's product: in a build for baseline x86-64 (the portable default) Eigen's GEMM kernel is
// SSE2 without FMA, a quarter of what this machine's AVX2/FMA cores do. The 8×6 micro-kernel below is
// compiled for AVX2+FMA through the `target` attribute and chosen at run time (cpu_dispatch.hpp); the
// portable micro-kernel is the same loop on Eigen's fixed-size types (SSE2, NEON, or whatever the build
// targets). The two paths agree to rounding (FMA rounds once), not bitwise. On AVX-512F CPUs the same
// tile runs as six 8-lane columns, bitwise the AVX2 kernel's results. Within one path every element of C
// is summed in a fixed order that depends only on the shapes, never on threads.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <vector>

#include "imupose/learn/detail/cpu_dispatch.hpp"

namespace imupose::detail {

/// Read-only strided matrix view: element (i, j) is data[i·row_stride + j·col_stride].
struct StridedView {
  const double* data;
  Eigen::Index row_stride;
  Eigen::Index col_stride;
  [[nodiscard]] double operator()(Eigen::Index i, Eigen::Index j) const noexcept {
    return data[i * row_stride + j * col_stride];
  }
  /// Column-major block (rows r0.., cols c0..) of a matrix with leading dimension ld.
  static StridedView col_major(const double* base, Eigen::Index ld, Eigen::Index r0,
                               Eigen::Index c0) noexcept {
    return {base + r0 + c0 * ld, 1, ld};
  }
  /// Transpose of the column-major block whose top-left element is (r0, c0): view(i, j) = M(r0 + j, c0 + i).
  static StridedView col_major_transposed(const double* base, Eigen::Index ld, Eigen::Index r0,
                                          Eigen::Index c0) noexcept {
    return {base + r0 + c0 * ld, ld, 1};
  }
};

inline constexpr Eigen::Index kGemmRows = 8;     // micro-tile rows (two AVX2 registers)
inline constexpr Eigen::Index kGemmCols = 6;     // micro-tile columns (12 accumulators)
inline constexpr Eigen::Index kGemmDepth = 256;  // inner-dimension slice packed at a time

/// C(8×6 tile, leading dimension ldc) += s · Σ_p a[8p..8p+7] · b[6p..6p+5]ᵀ over `depth` packed steps.
inline void gemm_micro_generic(const double* a, const double* b, Eigen::Index depth, double s, double* c,
                               Eigen::Index ldc) noexcept {
  Eigen::Matrix<double, kGemmRows, kGemmCols> sum = Eigen::Matrix<double, kGemmRows, kGemmCols>::Zero();
  for (Eigen::Index p = 0; p < depth; ++p)
    sum.noalias() += Eigen::Map<const Eigen::Matrix<double, kGemmRows, 1>>(a + kGemmRows * p) *
                     Eigen::Map<const Eigen::Matrix<double, 1, kGemmCols>>(b + kGemmCols * p);
  Eigen::Map<Eigen::Matrix<double, kGemmRows, kGemmCols>, 0, Eigen::OuterStride<>> tile(
      c, kGemmRows, kGemmCols, Eigen::OuterStride<>(ldc));
  tile += s * sum;
}

#ifdef IMUPOSE_AVX2_DISPATCH
__attribute__((target("avx2,fma"))) inline void gemm_micro_avx2(const double* a, const double* b,
                                                                Eigen::Index depth, double s, double* c,
                                                                Eigen::Index ldc) noexcept {
  // Twelve named accumulators: GCC keeps an array of them in memory at -O2.
  __m256d c00 = _mm256_setzero_pd(), c01 = c00, c10 = c00, c11 = c00, c20 = c00, c21 = c00;
  __m256d c30 = c00, c31 = c00, c40 = c00, c41 = c00, c50 = c00, c51 = c00;
  for (Eigen::Index p = 0; p < depth; ++p) {
    const __m256d a0 = _mm256_loadu_pd(a + kGemmRows * p);
    const __m256d a1 = _mm256_loadu_pd(a + kGemmRows * p + 4);
    const double* bp = b + kGemmCols * p;
    __m256d bj = _mm256_broadcast_sd(bp);
    c00 = _mm256_fmadd_pd(a0, bj, c00);
    c01 = _mm256_fmadd_pd(a1, bj, c01);
    bj = _mm256_broadcast_sd(bp + 1);
    c10 = _mm256_fmadd_pd(a0, bj, c10);
    c11 = _mm256_fmadd_pd(a1, bj, c11);
    bj = _mm256_broadcast_sd(bp + 2);
    c20 = _mm256_fmadd_pd(a0, bj, c20);
    c21 = _mm256_fmadd_pd(a1, bj, c21);
    bj = _mm256_broadcast_sd(bp + 3);
    c30 = _mm256_fmadd_pd(a0, bj, c30);
    c31 = _mm256_fmadd_pd(a1, bj, c31);
    bj = _mm256_broadcast_sd(bp + 4);
    c40 = _mm256_fmadd_pd(a0, bj, c40);
    c41 = _mm256_fmadd_pd(a1, bj, c41);
    bj = _mm256_broadcast_sd(bp + 5);
    c50 = _mm256_fmadd_pd(a0, bj, c50);
    c51 = _mm256_fmadd_pd(a1, bj, c51);
  }
  const __m256d sv = _mm256_set1_pd(s);
  _mm256_storeu_pd(c, _mm256_fmadd_pd(sv, c00, _mm256_loadu_pd(c)));
  _mm256_storeu_pd(c + 4, _mm256_fmadd_pd(sv, c01, _mm256_loadu_pd(c + 4)));
  _mm256_storeu_pd(c + ldc, _mm256_fmadd_pd(sv, c10, _mm256_loadu_pd(c + ldc)));
  _mm256_storeu_pd(c + ldc + 4, _mm256_fmadd_pd(sv, c11, _mm256_loadu_pd(c + ldc + 4)));
  _mm256_storeu_pd(c + 2 * ldc, _mm256_fmadd_pd(sv, c20, _mm256_loadu_pd(c + 2 * ldc)));
  _mm256_storeu_pd(c + 2 * ldc + 4, _mm256_fmadd_pd(sv, c21, _mm256_loadu_pd(c + 2 * ldc + 4)));
  _mm256_storeu_pd(c + 3 * ldc, _mm256_fmadd_pd(sv, c30, _mm256_loadu_pd(c + 3 * ldc)));
  _mm256_storeu_pd(c + 3 * ldc + 4, _mm256_fmadd_pd(sv, c31, _mm256_loadu_pd(c + 3 * ldc + 4)));
  _mm256_storeu_pd(c + 4 * ldc, _mm256_fmadd_pd(sv, c40, _mm256_loadu_pd(c + 4 * ldc)));
  _mm256_storeu_pd(c + 4 * ldc + 4, _mm256_fmadd_pd(sv, c41, _mm256_loadu_pd(c + 4 * ldc + 4)));
  _mm256_storeu_pd(c + 5 * ldc, _mm256_fmadd_pd(sv, c50, _mm256_loadu_pd(c + 5 * ldc)));
  _mm256_storeu_pd(c + 5 * ldc + 4, _mm256_fmadd_pd(sv, c51, _mm256_loadu_pd(c + 5 * ldc + 4)));
}

/// The same tile on AVX-512F: one 8-lane register per column of the tile. Every element of C gets the
/// same fused multiply-adds in the same order as in gemm_micro_avx2, so the two are bitwise equal.
__attribute__((target("avx512f,avx2,fma"))) inline void gemm_micro_avx512(const double* a, const double* b,
                                                                          Eigen::Index depth, double s,
                                                                          double* c,
                                                                          Eigen::Index ldc) noexcept {
  __m512d c0 = _mm512_setzero_pd(), c1 = c0, c2 = c0, c3 = c0, c4 = c0, c5 = c0;
  for (Eigen::Index p = 0; p < depth; ++p) {
    const __m512d ap = _mm512_loadu_pd(a + kGemmRows * p);
    const double* bp = b + kGemmCols * p;
    c0 = _mm512_fmadd_pd(ap, _mm512_set1_pd(bp[0]), c0);
    c1 = _mm512_fmadd_pd(ap, _mm512_set1_pd(bp[1]), c1);
    c2 = _mm512_fmadd_pd(ap, _mm512_set1_pd(bp[2]), c2);
    c3 = _mm512_fmadd_pd(ap, _mm512_set1_pd(bp[3]), c3);
    c4 = _mm512_fmadd_pd(ap, _mm512_set1_pd(bp[4]), c4);
    c5 = _mm512_fmadd_pd(ap, _mm512_set1_pd(bp[5]), c5);
  }
  const __m512d sv = _mm512_set1_pd(s);
  _mm512_storeu_pd(c, _mm512_fmadd_pd(sv, c0, _mm512_loadu_pd(c)));
  _mm512_storeu_pd(c + ldc, _mm512_fmadd_pd(sv, c1, _mm512_loadu_pd(c + ldc)));
  _mm512_storeu_pd(c + 2 * ldc, _mm512_fmadd_pd(sv, c2, _mm512_loadu_pd(c + 2 * ldc)));
  _mm512_storeu_pd(c + 3 * ldc, _mm512_fmadd_pd(sv, c3, _mm512_loadu_pd(c + 3 * ldc)));
  _mm512_storeu_pd(c + 4 * ldc, _mm512_fmadd_pd(sv, c4, _mm512_loadu_pd(c + 4 * ldc)));
  _mm512_storeu_pd(c + 5 * ldc, _mm512_fmadd_pd(sv, c5, _mm512_loadu_pd(c + 5 * ldc)));
}
#endif

inline void gemm_micro(const double* a, const double* b, Eigen::Index depth, double s, double* c,
                       Eigen::Index ldc) noexcept {
#ifdef IMUPOSE_AVX2_DISPATCH
  if (cpu_has_avx512()) {
    gemm_micro_avx512(a, b, depth, s, c, ldc);
    return;
  }
  if (cpu_has_avx2()) {
    gemm_micro_avx2(a, b, depth, s, c, ldc);
    return;
  }
#endif
  gemm_micro_generic(a, b, depth, s, c, ldc);
}

/// dst[W·p + q] = src[p·step_p + q·step_q] for p < depth, q < valid; zero for valid <= q < W.
template <int W>
inline void pack_panel(const double* src, Eigen::Index step_p, Eigen::Index step_q, Eigen::Index depth,
                       Eigen::Index valid, double* dst) noexcept {
  if (valid == W && step_q == 1) {
    for (Eigen::Index p = 0; p < depth; ++p)
      for (int q = 0; q < W; ++q) dst[W * p + q] = src[p * step_p + q];
    return;
  }
  for (Eigen::Index q = 0; q < W; ++q) {
    if (q < valid) {
      const double* sq = src + q * step_q;
      for (Eigen::Index p = 0; p < depth; ++p) dst[W * p + q] = sq[p * step_p];
    } else {
      for (Eigen::Index p = 0; p < depth; ++p) dst[W * p + q] = 0.0;
    }
  }
}

/// Packing buffers of one caller (one per thread; reused across calls so the fit does not allocate).
struct GemmScratch {
  std::vector<double> a_panel;
  std::vector<double> b_panels;
};

/// C(m×n, column-major, leading dimension ldc) += s · A(m×k) · B(k×n).
inline void gemm_add(Eigen::Index m, Eigen::Index n, Eigen::Index k, double s, const StridedView& a,
                     const StridedView& b, double* c, Eigen::Index ldc, GemmScratch& scratch) {
  if (m <= 0 || n <= 0 || k <= 0) return;
  const Eigen::Index col_panels = (n + kGemmCols - 1) / kGemmCols;
  scratch.a_panel.resize(static_cast<std::size_t>(kGemmRows * kGemmDepth));
  scratch.b_panels.resize(static_cast<std::size_t>(col_panels * kGemmCols * kGemmDepth));
  double edge[kGemmRows * kGemmCols];
  for (Eigen::Index p0 = 0; p0 < k; p0 += kGemmDepth) {
    const Eigen::Index depth = std::min(kGemmDepth, k - p0);
    double* bp = scratch.b_panels.data();
    for (Eigen::Index jp = 0; jp < col_panels; ++jp) {
      const Eigen::Index j0 = jp * kGemmCols;
      pack_panel<kGemmCols>(b.data + p0 * b.row_stride + j0 * b.col_stride, b.row_stride, b.col_stride, depth,
                            std::min(kGemmCols, n - j0), bp + jp * kGemmCols * depth);
    }
    double* ap = scratch.a_panel.data();
    for (Eigen::Index i0 = 0; i0 < m; i0 += kGemmRows) {
      const Eigen::Index ni = std::min(kGemmRows, m - i0);
      pack_panel<kGemmRows>(a.data + i0 * a.row_stride + p0 * a.col_stride, a.col_stride, a.row_stride, depth,
                            ni, ap);
      for (Eigen::Index jp = 0; jp < col_panels; ++jp) {
        const Eigen::Index j0 = jp * kGemmCols;
        const Eigen::Index nj = std::min(kGemmCols, n - j0);
        double* tile = c + i0 + j0 * ldc;
        if (ni == kGemmRows && nj == kGemmCols) {
          gemm_micro(ap, bp + jp * kGemmCols * depth, depth, s, tile, ldc);
          continue;
        }
        std::fill(edge, edge + kGemmRows * kGemmCols, 0.0);
        gemm_micro(ap, bp + jp * kGemmCols * depth, depth, s, edge, kGemmRows);
        for (Eigen::Index jj = 0; jj < nj; ++jj)
          for (Eigen::Index r = 0; r < ni; ++r) tile[r + jj * ldc] += edge[r + kGemmRows * jj];
      }
    }
  }
}

}  // namespace imupose::detail
