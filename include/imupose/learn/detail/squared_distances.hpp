// Weighted squared distances from one point z to every row of a column-major n×d matrix X,
//     out_s = Σ_f w_f (X_sf − z_f)²,
// the first step of each kernel row (GP Eq. 1 with w_f = 1/β_f², the SVM's RBF with w_f = 1). The
// portable path accumulates one feature column at a time over all rows (Eigen, SSE2): d passes over
// `out`. In portable builds on AVX2 CPUs a dispatched loop keeps four rows' sums in a register across
// all d features instead, so `out` is written once; it adds in the same order with the same operations
// (no FMA), so both paths give bitwise the same distances
// (tests/imupose/learn/detail/test_squared_distances.cpp).
#pragma once

#include <Eigen/Core>

#include "imupose/learn/detail/cpu_dispatch.hpp"

namespace imupose::detail {

/// `w` may be null (all weights 1).
inline void weighted_squared_distances_generic(const Eigen::Ref<const Eigen::MatrixXd>& x, const double* z,
                                               const double* w, Eigen::Ref<Eigen::VectorXd> out) noexcept {
  out.setZero();
  for (Eigen::Index f = 0; f < x.cols(); ++f) {
    if (w == nullptr)
      out.array() += (x.col(f).array() - z[f]).square();
    else
      out.array() += w[f] * (x.col(f).array() - z[f]).square();
  }
}

#ifdef IMUPOSE_AVX2_DISPATCH
__attribute__((target("avx2"))) inline void weighted_squared_distances_avx2(const double* x, Eigen::Index ld,
                                                                            Eigen::Index n, Eigen::Index d,
                                                                            const double* z, const double* w,
                                                                            double* out) noexcept {
  Eigen::Index s = 0;
  for (; s + 4 <= n; s += 4) {
    __m256d acc = _mm256_setzero_pd();
    for (Eigen::Index f = 0; f < d; ++f) {
      const __m256d t = _mm256_sub_pd(_mm256_loadu_pd(x + f * ld + s), _mm256_set1_pd(z[f]));
      const __m256d sq = _mm256_mul_pd(t, t);
      acc = _mm256_add_pd(acc, w == nullptr ? sq : _mm256_mul_pd(_mm256_set1_pd(w[f]), sq));
    }
    _mm256_storeu_pd(out + s, acc);
  }
  for (; s < n; ++s) {
    double acc = 0.0;
    for (Eigen::Index f = 0; f < d; ++f) {
      const double t = x[f * ld + s] - z[f];
      acc += w == nullptr ? t * t : w[f] * (t * t);
    }
    out[s] = acc;
  }
}
#endif

/// out (n) = weighted squared distances of z (d) to the rows of x (n×d, column-major). Allocation-free.
inline void weighted_squared_distances(const Eigen::Ref<const Eigen::MatrixXd>& x, const double* z,
                                       const double* w, Eigen::Ref<Eigen::VectorXd> out) noexcept {
#ifdef IMUPOSE_AVX2_DISPATCH
  if (cpu_has_avx2()) {
    weighted_squared_distances_avx2(x.data(), x.outerStride(), x.rows(), x.cols(), z, w, out.data());
    return;
  }
#endif
  weighted_squared_distances_generic(x, z, w, out);
}

}  // namespace imupose::detail
