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
//  - C by centre: row i holds C_i's D values, padded to a multiple of four, in panels of at most 36
//    outputs (nine four-lane vectors; D = 35 is one panel), each panel n4 rows (n rounded up to four)
//    one after the other. The outputs are then f += k_i · C_i: one kernel value broadcast against
//    nine accumulators that stay in registers while C streams past once, read in order;
// padded with zero centres and zero coefficients (the padded kernel values add nothing), 64-byte aligned.
// evaluate() works through the centres in chunks of kChunk, the kernel values of a chunk in a buffer on
// the stack (they never leave L1).
//
// On AVX2+FMA CPUs (portable x86-64 build) the first panel is fused with the kernel values: each
// iteration computes the exponents and exp of the next four centres and adds the current four rows,
// so that the out-of-order core has exp's long dependency chain and the rows' independent FMAs side by
// side. The exponent is expanded as o − |u_i|² − |q|² + u_i·2q (q = s ∘ z; one FMA per feature, the
// first 12 features unrolled, the sum started from o − |u_i|² − |q|²), clamped at min(o, 709), then the
// division-free kernel_exp_fma_lanes_bounded. Per frame at n = 500, d = 8, D = 35 that is about 8000
// four-lane FMA-port operations (half of them the rows) and 180 KB read from L2 (C is 144 KB of it,
// more than L1 holds), so the evaluation is bound by both together. Elsewhere the same chunks run in
// plain loops (which the compiler vectorises for its target: SSE2, NEON, AVX2 in native builds) with
// the difference form Σ_f (u_if − q_f)² and Eigen's exp, and a chunk whose kernel values are all 0
// (far from every centre) skips its rows. The two round differently (expansion, FMA, exp within 2
// ulps, summation order); both are tested against the straightforward Eigen expression, k_i to 1e-12
// relative and f_j to 1e-12 of Σ_i |C_ij| k_i, at unit-scale inputs
// (tests/imupose/learn/detail/test_kernel_expansion.cpp).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <new>
#include <type_traits>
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
  /// Four-lane accumulators per panel of outputs: nine, the kernel value and the loaded row fit
  /// AVX2's sixteen registers (with the exponents of the blocks ahead).
  static constexpr Eigen::Index kPanelVectors = 9;
  static constexpr Eigen::Index kPanelWidth = kPanelVectors * kLanes;
  /// Features of the AVX2 exponent unrolled (d <= 12 is 2-6 sensors' pitch and roll); more in a loop.
  static constexpr Eigen::Index kUnrolledFeatures = 12;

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
        offset_minus_norms_(static_cast<std::size_t>(n4_), offset) {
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
    for (Eigen::Index first = 0; first < outputs_; first += kPanelWidth) {
      Panel panel;
      panel.first_output = first;
      panel.outputs = std::min(kPanelWidth, outputs_ - first);
      panel.vectors = (panel.outputs + kLanes - 1) / kLanes;
      panel.offset = static_cast<Eigen::Index>(coefficients_.size());
      const Eigen::Index width = panel.vectors * kLanes;
      coefficients_.resize(coefficients_.size() + static_cast<std::size_t>(n4_ * width), 0.0);
      for (Eigen::Index i = 0; i < n_; ++i)
        for (Eigen::Index j = 0; j < panel.outputs; ++j)
          coefficients_[static_cast<std::size_t>(panel.offset + i * width + j)] = coefficients(i, first + j);
      panels_.push_back(panel);
    }
  }

  [[nodiscard]] Eigen::Index size() const noexcept { return n_; }
  [[nodiscard]] Eigen::Index dim() const noexcept { return d_; }
  [[nodiscard]] Eigen::Index outputs() const noexcept { return outputs_; }

  /// out (D) = f(z); `scaled` (d) is scratch for the scaled z; `kernel` (n), if not null, receives the
  /// k_i. noexcept and allocation-free. Takes the AVX2 path when the CPU has it (detail/cpu_dispatch.hpp).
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
  /// Outputs [first_output, first_output + outputs) as `vectors` four-lane columns, rows of
  /// 4·vectors values from coefficients_[offset].
  struct Panel {
    Eigen::Index first_output = 0;
    Eigen::Index outputs = 0;
    Eigen::Index vectors = 0;
    Eigen::Index offset = 0;
  };

  /// The accumulators of one panel between chunks: `out`'s values, padded with zeros to the panel's
  /// vectors (aligned for the four-lane loads).
  struct PanelSums {
    alignas(64) double values[kPanelWidth];
    PanelSums(const Panel& panel, const double* out) noexcept {
      std::fill(values, values + kPanelWidth, 0.0);
      std::copy(out + panel.first_output, out + panel.first_output + panel.outputs, values);
    }
    void store(const Panel& panel, double* out) const noexcept {
      std::copy(values, values + panel.outputs, out + panel.first_output);
    }
  };

  /// Calls visit(std::integral_constant<int, V>) for V = vectors (0..kPanelVectors): the loops over a
  /// panel's accumulators are then unrolled at compile time, so that they stay in registers.
  template <int V = 0, class Visitor>
  static void with_vectors(Eigen::Index vectors, Visitor&& visit) noexcept {
    if constexpr (V < kPanelVectors) {
      if (vectors != V) {
        with_vectors<V + 1>(vectors, visit);
        return;
      }
    }
    visit(std::integral_constant<int, V>{});
  }

  void evaluate_on(bool avx2, const double* z, double* scaled, double* kernel, double* out) const noexcept {
    double q_norm = 0.0;
    for (Eigen::Index f = 0; f < d_; ++f) {
      const double q = scale_[static_cast<std::size_t>(f)] * z[f];
      q_norm += q * q;
      // The AVX2 path's exponent takes u_i·2q (exact doubling), the portable one u_i − q.
      scaled[f] = avx2 ? 2.0 * q : q;
    }
    for (Eigen::Index j = 0; j < outputs_; ++j) out[j] = 0.0;
    alignas(64) double k[kChunk];
    for (Eigen::Index start = 0; start < n4_; start += kChunk) {
      const Eigen::Index len = std::min(kChunk, n4_ - start);
#ifdef IMUPOSE_AVX2_DISPATCH
      if (avx2)
        chunk_avx2(scaled, q_norm, start, len, k, out);
      else
#endif
        chunk_generic(scaled, start, len, k, out);
      if (kernel != nullptr) std::copy(k, k + std::min(len, n_ - start), kernel + start);
    }
#ifndef IMUPOSE_AVX2_DISPATCH
    (void)avx2;
    (void)q_norm;
#endif
  }

  [[nodiscard]] const double* block(Eigen::Index first) const noexcept {
    return centres_.data() + first * d_;  // first is a multiple of kLanes: block first/4 · 4d
  }

  [[nodiscard]] const double* rows(const Panel& panel, Eigen::Index first) const noexcept {
    return coefficients_.data() + panel.offset + first * panel.vectors * kLanes;
  }

  void chunk_generic(const double* q, Eigen::Index start, Eigen::Index len, double* k,
                     double* out) const noexcept {
    if (!chunk_kernel_generic(q, start, len, k)) return;
    for (const Panel& panel : panels_)
      with_vectors(panel.vectors, [&](auto vectors) {
        accumulate_rows_generic<decltype(vectors)::value>(panel, k, start, len, out);
      });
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

  /// The panel's outputs += Σ_i k_i C_i over the chunk, four centres at a time (the sums, which need not
  /// fit in registers, are then read and written once per four rows), with the panel width known at
  /// compile time so that the loop over it vectorises. The sums are a local array and the four kernel
  /// values locals: nothing the loop writes can alias what it reads, which lets GCC -O2 vectorise it
  /// without run-time alias checks (in a large translation unit it did not, with the sums in PanelSums).
  template <int V>
  void accumulate_rows_generic(const Panel& panel, const double* k, Eigen::Index start, Eigen::Index len,
                               double* out) const noexcept {
    if constexpr (V > 0) {  // a panel has at least one vector; V = 0 is only with_vectors' case
      constexpr int kWidth = V * static_cast<int>(kLanes);
      const PanelSums sums(panel, out);
      double acc[kWidth];
      std::copy(sums.values, sums.values + kWidth, acc);
      const double* c = rows(panel, start);
      for (Eigen::Index b = 0; b < len; b += kLanes, c += kLanes * kWidth) {
        const double k0 = k[b];
        const double k1 = k[b + 1];
        const double k2 = k[b + 2];
        const double k3 = k[b + 3];
        for (int w = 0; w < kWidth; ++w)
          acc[w] += (k0 * c[w] + k1 * c[kWidth + w]) + (k2 * c[2 * kWidth + w] + k3 * c[3 * kWidth + w]);
      }
      std::copy(acc, acc + panel.outputs, out + panel.first_output);
    }
  }

#ifdef IMUPOSE_AVX2_DISPATCH
  void chunk_avx2(const double* q2, double q_norm, Eigen::Index start, Eigen::Index len, double* k,
                  double* out) const noexcept {
    if (panels_.empty()) {
      fused_rows_avx2<0>(Panel{}, q2, q_norm, start, len, k, out);
      return;
    }
    with_vectors(panels_.front().vectors, [&](auto vectors) {
      fused_rows_avx2<decltype(vectors)::value>(panels_.front(), q2, q_norm, start, len, k, out);
    });
    for (std::size_t p = 1; p < panels_.size(); ++p)
      with_vectors(panels_[p].vectors, [&](auto vectors) {
        accumulate_rows_avx2<decltype(vectors)::value>(panels_[p], k, start, len, out);
      });
  }

  __attribute__((target("avx2,fma"), always_inline)) static inline void add_feature_avx2(
      const double* u, const double* q2, Eigen::Index f, __m256d& sum) noexcept {
    sum = _mm256_fmadd_pd(_mm256_load_pd(u + f * kLanes), _mm256_broadcast_sd(q2 + f), sum);
  }

  /// Four kernel values from `first` (a multiple of four), from 2q (`q2`): exponent
  /// o − |u_i|² − |q|² + u_i·2q, clamped at `upper` = min(o, 709). Its rounding error grows with the
  /// norms, about 4ε(|u_i|² + |q|²) absolute (1e-13 relative in k_i at norms of 100, where the
  /// difference form has 1e-15); rounding can only lift the exponent above o by as much, and the clamp
  /// takes it back.
  __attribute__((target("avx2,fma"), always_inline)) inline __m256d kernel_block_avx2(
      const double* q2, __m256d neg_q_norm, __m256d upper, Eigen::Index first) const noexcept {
    const double* u = block(first);
    // Two partial sums (even and odd features) halve the dependency chain over the features.
    __m256d even = _mm256_add_pd(_mm256_load_pd(offset_minus_norms_.data() + first), neg_q_norm);
    __m256d odd = _mm256_setzero_pd();
    for (Eigen::Index f = kUnrolledFeatures; f < d_; ++f) add_feature_avx2(u, q2, f, even);
    // The first features unrolled, entered at the model's d (Duff's device): a loop over d = 8
    // features would cost as many instructions as its FMAs, once per block of four centres.
    switch (std::min(d_, kUnrolledFeatures)) {
      case 12:
        add_feature_avx2(u, q2, 11, odd);
        [[fallthrough]];
      case 11:
        add_feature_avx2(u, q2, 10, even);
        [[fallthrough]];
      case 10:
        add_feature_avx2(u, q2, 9, odd);
        [[fallthrough]];
      case 9:
        add_feature_avx2(u, q2, 8, even);
        [[fallthrough]];
      case 8:
        add_feature_avx2(u, q2, 7, odd);
        [[fallthrough]];
      case 7:
        add_feature_avx2(u, q2, 6, even);
        [[fallthrough]];
      case 6:
        add_feature_avx2(u, q2, 5, odd);
        [[fallthrough]];
      case 5:
        add_feature_avx2(u, q2, 4, even);
        [[fallthrough]];
      case 4:
        add_feature_avx2(u, q2, 3, odd);
        [[fallthrough]];
      case 3:
        add_feature_avx2(u, q2, 2, even);
        [[fallthrough]];
      case 2:
        add_feature_avx2(u, q2, 1, odd);
        [[fallthrough]];
      case 1:
        add_feature_avx2(u, q2, 0, even);
        [[fallthrough]];
      default:
        break;
    }
    return kernel_exp_fma_lanes_bounded(_mm256_min_pd(upper, _mm256_add_pd(even, odd)));
  }

  template <int V>
  __attribute__((target("avx2,fma"), always_inline)) static inline void load_sums_avx2(
      const PanelSums& sums, __m256d* acc) noexcept {
#pragma GCC unroll 9
    for (int v = 0; v < V; ++v) acc[v] = _mm256_load_pd(sums.values + v * kLanes);
  }

  template <int V>
  __attribute__((target("avx2,fma"), always_inline)) static inline void store_sums_avx2(
      const __m256d* acc, PanelSums& sums) noexcept {
#pragma GCC unroll 9
    for (int v = 0; v < V; ++v) _mm256_store_pd(sums.values + v * kLanes, acc[v]);
  }

  /// acc[0..V) += the rows of the four centres from `c` times their kernel values k[0..4).
  template <int V>
  __attribute__((target("avx2,fma"), always_inline)) static inline void add_rows_avx2(const double* k,
                                                                                      const double* c,
                                                                                      __m256d* acc) noexcept {
#pragma GCC unroll 4
    for (int l = 0; l < static_cast<int>(kLanes); ++l) {
      const __m256d kl = _mm256_broadcast_sd(k + l);
#pragma GCC unroll 9
      for (int v = 0; v < V; ++v)
        acc[v] = _mm256_fmadd_pd(_mm256_load_pd(c + (l * V + v) * kLanes), kl, acc[v]);
    }
  }

  /// The chunk's kernel values into k, and the first panel's outputs += Σ_i k_i C_i, in one loop: each
  /// iteration computes the next block's kernel values and adds the current block's rows (see the top
  /// of the file). No test for all-zero kernel values here: it would cost every frame about 3 % to
  /// speed up only the frames far from all data.
  template <int V>
  __attribute__((target("avx2,fma"))) void fused_rows_avx2(const Panel& panel, const double* q2,
                                                           double q_norm, Eigen::Index start,
                                                           Eigen::Index len, double* k,
                                                           double* out) const noexcept {
    const __m256d upper = _mm256_set1_pd(std::min(offset_, 709.0));
    const __m256d neg_q_norm = _mm256_set1_pd(-q_norm);
    _mm256_store_pd(k, kernel_block_avx2(q2, neg_q_norm, upper, start));  // len >= 4
    PanelSums sums(panel, out);
    __m256d acc[V > 0 ? V : 1];
    load_sums_avx2<V>(sums, acc);
    const double* c = rows(panel, start);
    for (Eigen::Index b = 0; b < len; b += kLanes, c += V * kLanes * kLanes) {
      if (b + kLanes < len)
        _mm256_store_pd(k + b + kLanes, kernel_block_avx2(q2, neg_q_norm, upper, start + b + kLanes));
      if constexpr (V > 0) add_rows_avx2<V>(k + b, c, acc);
    }
    store_sums_avx2<V>(acc, sums);
    if constexpr (V > 0) sums.store(panel, out);
  }

  /// A further panel's outputs += Σ_i k_i C_i over the chunk's kernel values (D > 36); four centres
  /// whose kernel values are all 0 skip their rows.
  template <int V>
  __attribute__((target("avx2,fma"))) void accumulate_rows_avx2(const Panel& panel, const double* k,
                                                                Eigen::Index start, Eigen::Index len,
                                                                double* out) const noexcept {
    PanelSums sums(panel, out);
    __m256d acc[V > 0 ? V : 1];
    load_sums_avx2<V>(sums, acc);
    const double* c = rows(panel, start);
    for (Eigen::Index b = 0; b < len; b += kLanes, c += V * kLanes * kLanes) {
      const __m256i kv = _mm256_castpd_si256(_mm256_load_pd(k + b));
      if (_mm256_testz_si256(kv, kv) == 0) add_rows_avx2<V>(k + b, c, acc);  // k >= 0: all +0 skip
    }
    store_sums_avx2<V>(acc, sums);
    sums.store(panel, out);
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
  std::vector<double, CacheLineAllocator<double>> coefficients_;        // the panels, one after another
  std::vector<Panel> panels_;
};

}  // namespace imupose::detail
