// A squared-exponential kernel expansion with D outputs, evaluated at one point z:
//     f_j(z) = Σ_i C_ij k_i,   k_i = exp(o − Σ_f s_f² (z_f − X_if)²),   i < n, j < D.
// Both per-frame models are one: the GP mean (Eq. 6 with Eq. 1's noise-free kernel: s_f² = 1/(2β_f²),
// o = log α², C = K⁻¹(Y − ȳ)) and the SVM's decision values (s_f² = γ, o = 0, C = α y per machine).
//
// PackedKernelExpansion is a copy of X and C re-laid for one streaming pass, derived once from the
// model (never stored in a file; the model keeps its own matrices):
//  - the centres pre-scaled, u_i = s ∘ X_i, in blocks of four: block b holds u_{4b+l, f} at
//    [b·4d + 4f + l], so the four lanes of one feature are one load and a block one sequential read;
//    with them o − |u_i|², for the expanded exponent of the AVX2 path;
//  - C transposed, D rows of n4 (n rounded up to four) consecutive values, so each output's dot product
//    streams one row;
// padded with zero centres and zero coefficients (the padded kernel values add nothing), 64-byte aligned.
// evaluate() works through the centres in chunks of kChunk: exponents and exp into a chunk buffer on
// the stack, then the D dot products over the chunk, so the kernel values never leave L1; a chunk whose
// kernel values are all 0 (far from every centre) skips its dot products.
//
// On AVX2+FMA CPUs (portable x86-64 build) a chunk runs in four-lane FMAs: the exponent expanded as
// o − |u_i|² − |q|² + 2 u_i·q (q = s ∘ z; one FMA per feature) and the division-free
// kernel_exp_fma_lanes. Elsewhere the same chunks run in plain loops (which the compiler vectorises for
// its target: SSE2, NEON, AVX2 in native builds) with the difference form Σ_f (u_if − q_f)² and Eigen's
// exp. The two round differently (expansion, FMA, exp within 2 ulps, summation order); both are tested
// against the straightforward Eigen expression, k_i to 1e-12 relative and f_j to 1e-12 of
// Σ_i |C_ij| k_i, at unit-scale inputs (tests/imupose/learn/detail/test_kernel_expansion.cpp).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <new>
#include <vector>

#include "imupose/learn/detail/cpu_dispatch.hpp"
#include "imupose/learn/detail/kernel_exp.hpp"

namespace imupose::detail {

/// std::vector storage on 64-byte (cache-line) boundaries.
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlign{64};
  CacheLineAllocator() = default;
  template <class U>
  explicit CacheLineAllocator(const CacheLineAllocator<U>& /*other*/) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlign)); }
  void deallocate(T* p, std::size_t /*n*/) noexcept { ::operator delete(p, kAlign); }
  friend bool operator==(const CacheLineAllocator& /*a*/, const CacheLineAllocator& /*b*/) { return true; }
  friend bool operator!=(const CacheLineAllocator& /*a*/, const CacheLineAllocator& /*b*/) { return false; }
};

class PackedKernelExpansion {
 public:
  static constexpr Eigen::Index kLanes = 4;
  /// Centres per chunk: 2 KB of kernel values on the stack.
  static constexpr Eigen::Index kChunk = 256;

  PackedKernelExpansion() = default;
  /// `centres` X (n×d), `scale` s (d), `offset` o, `coefficients` C (n×D). Sizes must agree (asserted).
  PackedKernelExpansion(const Eigen::Ref<const Eigen::MatrixXd>& centres,
                        const Eigen::Ref<const Eigen::VectorXd>& scale, double offset,
                        const Eigen::Ref<const Eigen::MatrixXd>& coefficients)
      : n_(centres.rows()),
        n4_((centres.rows() + kLanes - 1) / kLanes * kLanes),
        d_(centres.cols()),
        outputs_(coefficients.cols()),
        offset_(offset),
        scale_(scale.data(), scale.data() + scale.size()),
        centres_(static_cast<std::size_t>(n4_ * d_), 0.0),
        offset_minus_norms_(static_cast<std::size_t>(n4_), offset),
        coefficients_(static_cast<std::size_t>(n4_ * outputs_), 0.0) {
    eigen_assert(scale.size() == d_ && coefficients.rows() == n_);
    for (Eigen::Index i = 0; i < n_; ++i) {
      double norm = 0.0;
      for (Eigen::Index f = 0; f < d_; ++f) {
        const double u = scale(f) * centres(i, f);
        centres_[static_cast<std::size_t>((i / kLanes) * kLanes * d_ + f * kLanes + i % kLanes)] = u;
        norm += u * u;
      }
      offset_minus_norms_[static_cast<std::size_t>(i)] = offset - norm;
    }
    for (Eigen::Index j = 0; j < outputs_; ++j)
      for (Eigen::Index i = 0; i < n_; ++i)
        coefficients_[static_cast<std::size_t>(j * n4_ + i)] = coefficients(i, j);
  }

  [[nodiscard]] Eigen::Index size() const noexcept { return n_; }
  [[nodiscard]] Eigen::Index dim() const noexcept { return d_; }
  [[nodiscard]] Eigen::Index outputs() const noexcept { return outputs_; }

  /// out (D) = f(z); `scaled` (d) is scratch for s ∘ z; `kernel` (n), if not null, receives the k_i.
  /// noexcept and allocation-free. Takes the AVX2 path when the CPU has it (detail/cpu_dispatch.hpp).
  void evaluate(const double* z, double* scaled, double* kernel, double* out) const noexcept {
#ifdef IMUPOSE_AVX2_DISPATCH
    evaluate_on(cpu_has_avx2(), z, scaled, kernel, out);
#else
    evaluate_on(false, z, scaled, kernel, out);
#endif
  }

  /// The portable path, whatever the CPU (for the tests and benchmarks that compare both).
  void evaluate_generic(const double* z, double* scaled, double* kernel, double* out) const noexcept {
    evaluate_on(false, z, scaled, kernel, out);
  }

#ifdef IMUPOSE_AVX2_DISPATCH
  /// The AVX2+FMA path; only on a CPU with both (cpu_has_avx2()).
  void evaluate_avx2(const double* z, double* scaled, double* kernel, double* out) const noexcept {
    evaluate_on(true, z, scaled, kernel, out);
  }
#endif

 private:
  void evaluate_on(bool avx2, const double* z, double* scaled, double* kernel, double* out) const noexcept {
    double q_norm = 0.0;
    for (Eigen::Index f = 0; f < d_; ++f) {
      scaled[f] = scale_[static_cast<std::size_t>(f)] * z[f];
      q_norm += scaled[f] * scaled[f];
    }
    for (Eigen::Index j = 0; j < outputs_; ++j) out[j] = 0.0;
    alignas(64) double k[kChunk];
    for (Eigen::Index start = 0; start < n4_; start += kChunk) {
      const Eigen::Index len = std::min(kChunk, n4_ - start);
      bool any = false;
#ifdef IMUPOSE_AVX2_DISPATCH
      if (avx2)
        any = chunk_kernel_avx2(scaled, q_norm, start, len, k);
      else
#endif
        any = chunk_kernel_generic(scaled, start, len, k);
      if (kernel != nullptr) std::copy(k, k + std::min(len, n_ - start), kernel + start);
      if (!any) continue;
#ifdef IMUPOSE_AVX2_DISPATCH
      if (avx2) {
        chunk_dot_avx2(k, start, len, out);
        continue;
      }
#endif
      chunk_dot_generic(k, start, len, out);
    }
#ifndef IMUPOSE_AVX2_DISPATCH
    (void)avx2;
    (void)q_norm;
#endif
  }

  [[nodiscard]] const double* block(Eigen::Index first) const noexcept {
    return centres_.data() + first * d_;  // first is a multiple of kLanes: block first/4 · 4d
  }

  /// k[0..len) for the centres from `start` (multiples of four); true if any value is not 0.
  bool chunk_kernel_generic(const double* q, Eigen::Index start, Eigen::Index len, double* k) const noexcept {
    for (Eigen::Index b = 0; b < len; b += kLanes) {
      const double* u = block(start + b);
      double r[kLanes] = {0.0, 0.0, 0.0, 0.0};
      for (Eigen::Index f = 0; f < d_; ++f)
        for (Eigen::Index l = 0; l < kLanes; ++l) {
          const double t = u[f * kLanes + l] - q[f];
          r[l] += t * t;
        }
      for (Eigen::Index l = 0; l < kLanes; ++l) k[b + l] = offset_ - r[l];
    }
    kernel_exp_generic(k, len);
    bool any = false;
    for (Eigen::Index i = 0; i < len; ++i) any = any || k[i] != 0.0;
    return any;
  }

  void chunk_dot_generic(const double* k, Eigen::Index start, Eigen::Index len, double* out) const noexcept {
    const Eigen::Map<const Eigen::VectorXd> kv(k, len);
    for (Eigen::Index j = 0; j < outputs_; ++j)
      out[j] += Eigen::Map<const Eigen::VectorXd>(coefficients_.data() + j * n4_ + start, len).dot(kv);
  }

#ifdef IMUPOSE_AVX2_DISPATCH
  /// As chunk_kernel_generic, with the exponent expanded as o − |u_i|² − |q|² + 2 u_i·q: one FMA per
  /// feature instead of a subtraction and an FMA. Its rounding error grows with the norms, about
  /// 4ε(|u_i|² + |q|²) absolute in the exponent (1e-13 relative in k_i at norms of 100, where the
  /// difference form has 1e-15); rounding can only lift the exponent above o by as much, and it is
  /// clamped there.
  __attribute__((target("avx2,fma"))) bool chunk_kernel_avx2(const double* q, double q_norm,
                                                             Eigen::Index start, Eigen::Index len,
                                                             double* k) const noexcept {
    const __m256d offset = _mm256_set1_pd(offset_);
    const __m256d neg_q_norm = _mm256_set1_pd(-q_norm);
    __m256d nonzero = _mm256_setzero_pd();
    for (Eigen::Index b = 0; b < len; b += kLanes) {
      const double* u = block(start + b);
      // Two partial sums halve the dependency chain over the features.
      __m256d dot0 = _mm256_setzero_pd();
      __m256d dot1 = _mm256_setzero_pd();
      Eigen::Index f = 0;
      for (; f + 2 <= d_; f += 2) {
        dot0 = _mm256_fmadd_pd(_mm256_load_pd(u + f * kLanes), _mm256_broadcast_sd(q + f), dot0);
        dot1 = _mm256_fmadd_pd(_mm256_load_pd(u + (f + 1) * kLanes), _mm256_broadcast_sd(q + f + 1), dot1);
      }
      if (f < d_) dot0 = _mm256_fmadd_pd(_mm256_load_pd(u + f * kLanes), _mm256_broadcast_sd(q + f), dot0);
      const __m256d base = _mm256_add_pd(_mm256_load_pd(offset_minus_norms_.data() + start + b), neg_q_norm);
      const __m256d exponent =
          _mm256_min_pd(_mm256_fmadd_pd(_mm256_add_pd(dot0, dot1), _mm256_set1_pd(2.0), base), offset);
      const __m256d kv = kernel_exp_fma_lanes(exponent);
      nonzero = _mm256_or_pd(nonzero, kv);
      _mm256_store_pd(k + b, kv);
    }
    return _mm256_movemask_pd(_mm256_cmp_pd(nonzero, _mm256_setzero_pd(), _CMP_NEQ_UQ)) != 0;
  }

  __attribute__((target("avx2,fma"))) static double horizontal_sum(__m256d v) noexcept {
    const __m128d s = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
    return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
  }

  /// out[j..j+G) += the chunk's dot products of G consecutive outputs, in G four-lane accumulators.
  template <int G>
  __attribute__((target("avx2,fma"))) void dot_group_avx2(const double* k, Eigen::Index start,
                                                          Eigen::Index len, Eigen::Index j,
                                                          double* out) const noexcept {
    const double* c = coefficients_.data() + j * n4_ + start;
    // Unrolled, so that the G accumulators live in registers (GCC keeps a rolled array in memory).
    __m256d acc[G];
#pragma GCC unroll 12
    for (int g = 0; g < G; ++g) acc[g] = _mm256_setzero_pd();
    for (Eigen::Index i = 0; i < len; i += kLanes) {
      const __m256d kv = _mm256_load_pd(k + i);
#pragma GCC unroll 12
      for (int g = 0; g < G; ++g) acc[g] = _mm256_fmadd_pd(_mm256_load_pd(c + g * n4_ + i), kv, acc[g]);
    }
#pragma GCC unroll 12
    for (int g = 0; g < G; ++g) out[j + g] += horizontal_sum(acc[g]);
  }

  __attribute__((target("avx2,fma"))) void chunk_dot_avx2(const double* k, Eigen::Index start,
                                                          Eigen::Index len, double* out) const noexcept {
    // Groups of 8 outputs, then the last 1-12 in one group, so that no group is so small that its
    // accumulators' dependency chains, not the FMA throughput, set the pace.
    Eigen::Index j = 0;
    for (; outputs_ - j > 12; j += 8) dot_group_avx2<8>(k, start, len, j, out);
    switch (outputs_ - j) {
      case 12:
        dot_group_avx2<12>(k, start, len, j, out);
        break;
      case 11:
        dot_group_avx2<11>(k, start, len, j, out);
        break;
      case 10:
        dot_group_avx2<10>(k, start, len, j, out);
        break;
      case 9:
        dot_group_avx2<9>(k, start, len, j, out);
        break;
      case 8:
        dot_group_avx2<8>(k, start, len, j, out);
        break;
      case 7:
        dot_group_avx2<7>(k, start, len, j, out);
        break;
      case 6:
        dot_group_avx2<6>(k, start, len, j, out);
        break;
      case 5:
        dot_group_avx2<5>(k, start, len, j, out);
        break;
      case 4:
        dot_group_avx2<4>(k, start, len, j, out);
        break;
      case 3:
        dot_group_avx2<3>(k, start, len, j, out);
        break;
      case 2:
        dot_group_avx2<2>(k, start, len, j, out);
        break;
      case 1:
        dot_group_avx2<1>(k, start, len, j, out);
        break;
      default:
        break;
    }
  }
#endif

  Eigen::Index n_ = 0;
  Eigen::Index n4_ = 0;
  Eigen::Index d_ = 0;
  Eigen::Index outputs_ = 0;
  double offset_ = 0.0;
  std::vector<double> scale_;
  std::vector<double, CacheLineAllocator<double>> centres_;
  std::vector<double, CacheLineAllocator<double>> offset_minus_norms_;  // o − |u_i|² (n4)
  std::vector<double, CacheLineAllocator<double>> coefficients_;
};

}  // namespace imupose::detail
