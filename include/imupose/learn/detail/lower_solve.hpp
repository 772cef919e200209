// b <- L⁻¹ b for one vector and a column-major lower-triangular L: the O(M²) step of the GP's
// per-frame predictive variance (Eq. 4, |L⁻¹k*|²). At M = 500 it reads the 1 MB lower triangle of L
// per frame and per evaluated GP, more than the mean's whole cost, so it gets an AVX2+FMA version in
// portable (SSE2) builds: column panels of 8, whose trailing update b[j+8:] -= L[j+8:, j:j+8]·b[j:j+8]
// streams eight columns of L at once with four-lane FMAs. It rounds differently from Eigen's solve
// (FMA, another summation order): the solutions agree to about 1e-15 relative, tested to ≤ 1e-12
// (tests/imupose/learn/detail/test_lower_solve.cpp). Single-frame prediction (the Estimator: poseserver
// and posepredict's streaming mode alike) comes through here; the batch predict_variance keeps Eigen's
// solve.
//
// PackedLowerFactor holds the same factor re-laid for that loop: per panel its 8×8 diagonal block, then
// the rows below in groups of four, each group's 4×8 block as 32 consecutive doubles. The solve then
// reads one sequential stream of whole cache lines instead of eight strided columns, which matters most
// when L is no longer in cache between frames (bench_cpu_kernels BM_LowerSolve500, cold:1). The operations
// are the same, so both layouts give bitwise the same solution.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <vector>

#include "imupose/learn/detail/cpu_dispatch.hpp"

namespace imupose::detail {

inline void lower_solve_in_place_generic(const Eigen::Ref<const Eigen::MatrixXd>& l,
                                         Eigen::Ref<Eigen::VectorXd> b) noexcept {
  l.triangularView<Eigen::Lower>().solveInPlace(b);
}

#ifdef IMUPOSE_AVX2_DISPATCH
// The steps of one panel of 8 columns, shared by both AVX2 solves. `stride` is the distance between
// the panel's columns in memory: L's leading dimension, or 8 / 4 in the packed layout. The scalar
// parts use explicit fused multiply-adds, so their rounding does not depend on the compiler's
// contraction choices and both solves round alike.

/// The 8×8 diagonal block `d` (column c at d + c·stride) by forward substitution on b[0..8). The
/// reciprocals do not depend on b, so they leave the dependency chain.
__attribute__((target("avx2,fma"))) inline void panel_diagonal_solve(const double* d, Eigen::Index stride,
                                                                     double* b) noexcept {
  double inv[8];
  for (Eigen::Index c = 0; c < 8; ++c) inv[c] = 1.0 / d[c * stride + c];
  for (Eigen::Index c = 0; c < 8; ++c) {
    const double bc = b[c] * inv[c];
    b[c] = bc;
    for (Eigen::Index r = c + 1; r < 8; ++r) b[r] = std::fma(-d[c * stride + r], bc, b[r]);
  }
}

/// b[0..4) -= Σ_c a[c·stride .. +4)·v_c: four rows of the trailing update, `v` the panel's 8 solved
/// values broadcast.
__attribute__((target("avx2,fma"))) inline void panel_update_four_rows(const double* a, Eigen::Index stride,
                                                                       const __m256d* v, double* b) noexcept {
  __m256d acc = _mm256_loadu_pd(b);
  __m256d acc2 = _mm256_mul_pd(_mm256_loadu_pd(a + 4 * stride), v[4]);
  acc = _mm256_fnmadd_pd(_mm256_loadu_pd(a), v[0], acc);
  acc2 = _mm256_fmadd_pd(_mm256_loadu_pd(a + 5 * stride), v[5], acc2);
  acc = _mm256_fnmadd_pd(_mm256_loadu_pd(a + stride), v[1], acc);
  acc2 = _mm256_fmadd_pd(_mm256_loadu_pd(a + 6 * stride), v[6], acc2);
  acc = _mm256_fnmadd_pd(_mm256_loadu_pd(a + 2 * stride), v[2], acc);
  acc2 = _mm256_fmadd_pd(_mm256_loadu_pd(a + 7 * stride), v[7], acc2);
  acc = _mm256_fnmadd_pd(_mm256_loadu_pd(a + 3 * stride), v[3], acc);
  _mm256_storeu_pd(b, _mm256_sub_pd(acc, acc2));
}

/// Σ_c a[c·stride]·v[c]: one row of the trailing update, for the rows left over by groups of four.
__attribute__((target("avx2,fma"))) inline double panel_row_dot(const double* a, Eigen::Index stride,
                                                                const double* v) noexcept {
  double s = 0.0;
  for (Eigen::Index c = 0; c < 8; ++c) s = std::fma(a[c * stride], v[c], s);
  return s;
}

/// One of the last n mod 8 columns: b[0] /= col[0], then b[r] -= col[r]·b[0] below it.
__attribute__((target("avx2,fma"))) inline void single_column_step(const double* col, Eigen::Index rows,
                                                                   double* b) noexcept {
  const double b0 = b[0] / col[0];
  b[0] = b0;
  for (Eigen::Index r = 1; r < rows; ++r) b[r] = std::fma(-col[r], b0, b[r]);
}

__attribute__((target("avx2,fma"))) inline void lower_solve_in_place_avx2(const double* l, Eigen::Index ld,
                                                                          Eigen::Index n,
                                                                          double* b) noexcept {
  Eigen::Index j = 0;
  for (; j + 8 <= n; j += 8) {
    panel_diagonal_solve(l + j * ld + j, ld, b + j);
    const double* c0 = l + j * ld;
    __m256d v[8];
    for (int c = 0; c < 8; ++c) v[c] = _mm256_set1_pd(b[j + c]);
    Eigen::Index i = j + 8;
    for (; i + 4 <= n; i += 4) panel_update_four_rows(c0 + i, ld, v, b + i);
    for (; i < n; ++i) b[i] -= panel_row_dot(c0 + i, ld, b + j);
  }
  for (; j < n; ++j) single_column_step(l + j * ld + j, n - j, b + j);  // the last n mod 8 columns
}
#endif

/// A lower-triangular factor in the layout of the panel loop above (see the top of this file). Built
/// once from L (n×n, lower triangle read); immutable.
class PackedLowerFactor {
 public:
  static constexpr Eigen::Index kPanel = 8;
  static constexpr Eigen::Index kGroup = 4;

  PackedLowerFactor() = default;
  explicit PackedLowerFactor(const Eigen::Ref<const Eigen::MatrixXd>& l) : n_(l.rows()) {
    const Eigen::Index n = n_;
    Eigen::Index j = 0;
    for (; j + kPanel <= n; j += kPanel) {
      for (Eigen::Index c = 0; c < kPanel; ++c)
        for (Eigen::Index r = 0; r < kPanel; ++r) data_.push_back(r >= c ? l(j + r, j + c) : 0.0);
      for (Eigen::Index i = j + kPanel; i < n; i += kGroup)
        for (Eigen::Index c = 0; c < kPanel; ++c)
          for (Eigen::Index r = 0; r < kGroup; ++r) data_.push_back(i + r < n ? l(i + r, j + c) : 0.0);
    }
    for (Eigen::Index c = j; c < n; ++c)  // the last n mod 8 columns, lower parts column by column
      for (Eigen::Index r = c; r < n; ++r) data_.push_back(l(r, c));
  }
  [[nodiscard]] Eigen::Index size() const noexcept { return n_; }
  [[nodiscard]] const double* data() const noexcept { return data_.data(); }

 private:
  Eigen::Index n_ = 0;
  std::vector<double> data_;
};

#ifdef IMUPOSE_AVX2_DISPATCH
/// b <- L⁻¹ b from the packed factor; bitwise the same as lower_solve_in_place_avx2 on L.
__attribute__((target("avx2,fma"))) inline void packed_lower_solve_avx2(const PackedLowerFactor& f,
                                                                        double* b) noexcept {
  const Eigen::Index n = f.size();
  const double* q = f.data();
  Eigen::Index j = 0;
  for (; j + 8 <= n; j += 8) {
    panel_diagonal_solve(q, 8, b + j);
    q += 64;
    __m256d v[8];
    for (int c = 0; c < 8; ++c) v[c] = _mm256_set1_pd(b[j + c]);
    Eigen::Index i = j + 8;
    for (; i + 4 <= n; i += 4, q += 32) panel_update_four_rows(q, 4, v, b + i);
    if (i < n) {  // the last 1-3 rows of the panel (their group is zero-padded)
      for (Eigen::Index r = 0; i + r < n; ++r) b[i + r] -= panel_row_dot(q + r, 4, b + j);
      q += 32;
    }
  }
  for (; j < n; q += n - j, ++j) single_column_step(q, n - j, b + j);
}
#endif

/// b <- L⁻¹ b, L = the lower triangle of `l` (n×n, b.size() == n). Allocation-free.
inline void lower_solve_in_place(const Eigen::Ref<const Eigen::MatrixXd>& l,
                                 Eigen::Ref<Eigen::VectorXd> b) noexcept {
#ifdef IMUPOSE_AVX2_DISPATCH
  if (cpu_has_avx2()) {
    lower_solve_in_place_avx2(l.data(), l.outerStride(), l.rows(), b.data());
    return;
  }
#endif
  lower_solve_in_place_generic(l, b);
}

/// The same with the packed copy of L when there is one and the AVX2 path is taken; else from `l`.
inline void lower_solve_in_place(const Eigen::Ref<const Eigen::MatrixXd>& l, const PackedLowerFactor* packed,
                                 Eigen::Ref<Eigen::VectorXd> b) noexcept {
#ifdef IMUPOSE_AVX2_DISPATCH
  if (packed != nullptr && packed->size() == l.rows() && cpu_has_avx2()) {
    packed_lower_solve_avx2(*packed, b.data());
    return;
  }
#else
  (void)packed;
#endif
  lower_solve_in_place(l, b);
}

/// Whether PackedLowerFactor would be used here (portable x86-64 build on an AVX2 CPU): callers skip
/// building the copy otherwise.
inline bool packed_lower_solve_available() noexcept {
#ifdef IMUPOSE_AVX2_DISPATCH
  return cpu_has_avx2();
#else
  return false;
#endif
}

}  // namespace imupose::detail
