// A squared-exponential kernel expansion with D outputs, evaluated at one point z:
//     f_j(z) = Σ_i C_ij k_i,   k_i = exp(o − Σ_f s_f² (z_f − X_if)²),   i < n, j < D.
// Both per-frame models are one: the GP mean (Eq. 6 with Eq. 1's noise-free kernel: s_f² = 1/(2β_f²),
// o = log α², C = K⁻¹(Y − ȳ)) and the SVM's decision values (s_f² = γ, o = 0, C = α y per machine).
//
// PackedKernelExpansion is a copy of X and C re-laid for one streaming pass, derived once from the
// model (never stored in a file; the model keeps its own matrices):
//  - the centres pre-scaled, u_i = s ∘ X_i, in blocks of eight: block b holds u_{8b+l, f} at
//    [b·8d + 8f + l], so the eight (AVX-512) or four (AVX2: half a block) lanes of one feature are one
//    load and a block one sequential read; with them o − |u_i|², for the expanded exponent of the
//    vector paths;
//  - C by centre: row i holds C_i's D values, padded to a multiple of four, in panels of at most 36
//    outputs (nine four-lane vectors; D = 35 is one panel), each panel n8 rows (n rounded up to eight)
//    one after the other. The outputs are then f += k_i · C_i: one kernel value broadcast against
//    nine accumulators that stay in registers while C streams past once, read in order;
// padded with zero centres and zero coefficients (the padded kernel values add nothing), 64-byte aligned.
// evaluate() works through the centres in chunks of kChunk, the kernel values of a chunk in a buffer on
// the stack (they never leave L1).
//
// On AVX2+FMA CPUs (portable x86-64 build) the first panel is fused with the kernel values (on AVX-512
// CPUs the same with eight lanes, see chunk_avx512): each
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
  /// Centres per block of the centre layout: AVX-512's eight lanes (the four-lane paths read half a
  /// block; n is padded to a multiple of eight).
  static constexpr Eigen::Index kBlockLanes = 8;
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
        n8_((centres.rows() + kBlockLanes - 1) / kBlockLanes * kBlockLanes),
        d_(centres.cols()),
        outputs_(coefficients.cols()),
        offset_(offset),
        scale_(scale.data(), scale.data() + scale.size()),
        centres_(static_cast<std::size_t>(n8_ * d_), 0.0),
        offset_minus_norms_(static_cast<std::size_t>(n8_), offset) {
    eigen_assert(scale.size() == d_ && coefficients.rows() == n_);
    for (Eigen::Index i = 0; i < n_; ++i) {
      double norm = 0.0;
      for (Eigen::Index f = 0; f < d_; ++f) {
        const double u = scale(f) * centres(i, f);
        centres_[static_cast<std::size_t>((i / kBlockLanes) * kBlockLanes * d_ + f * kBlockLanes +
                                          i % kBlockLanes)] = u;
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
      coefficients_.resize(coefficients_.size() + static_cast<std::size_t>(n8_ * width), 0.0);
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
  /// k_i. noexcept and allocation-free. Takes the AVX-512 path, else the AVX2 one, when the CPU has it
  /// (detail/cpu_dispatch.hpp).
  void evaluate(const double* z, double* scaled, double* kernel, double* out) const noexcept {
#ifdef IMUPOSE_AVX2_DISPATCH
    evaluate_on(cpu_has_avx512() ? Isa::kAvx512
                : cpu_has_avx2() ? Isa::kAvx2
                                 : Isa::kPortable,
                z, scaled, kernel, out);
#else
    evaluate_on(Isa::kPortable, z, scaled, kernel, out);
#endif
  }

  /// The portable path, whatever the CPU (for the tests and benchmarks that compare the paths).
  void evaluate_generic(const double* z, double* scaled, double* kernel, double* out) const noexcept {
    evaluate_on(Isa::kPortable, z, scaled, kernel, out);
  }

#ifdef IMUPOSE_AVX2_DISPATCH
  /// The AVX2+FMA path; only on a CPU with both (cpu_has_avx2()).
  void evaluate_avx2(const double* z, double* scaled, double* kernel, double* out) const noexcept {
    evaluate_on(Isa::kAvx2, z, scaled, kernel, out);
  }

  /// The AVX-512 path; only on a CPU with AVX-512F, AVX2 and FMA (cpu_has_avx512()).
  void evaluate_avx512(const double* z, double* scaled, double* kernel, double* out) const noexcept {
    evaluate_on(Isa::kAvx512, z, scaled, kernel, out);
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

  enum class Isa { kPortable, kAvx2, kAvx512 };

  void evaluate_on(Isa isa, const double* z, double* scaled, double* kernel, double* out) const noexcept {
    double q_norm = 0.0;
    for (Eigen::Index f = 0; f < d_; ++f) {
      const double q = scale_[static_cast<std::size_t>(f)] * z[f];
      q_norm += q * q;
      // The vector paths' exponent takes u_i·2q (exact doubling), the portable one u_i − q.
      scaled[f] = isa != Isa::kPortable ? 2.0 * q : q;
    }
    for (Eigen::Index j = 0; j < outputs_; ++j) out[j] = 0.0;
    alignas(64) double k[kChunk];
    // The eight-lane path runs over the centres padded to eight, the others to four.
    const Eigen::Index padded = isa == Isa::kAvx512 ? n8_ : n4_;
    for (Eigen::Index start = 0; start < padded; start += kChunk) {
      const Eigen::Index len = std::min(kChunk, padded - start);
#ifdef IMUPOSE_AVX2_DISPATCH
      if (isa == Isa::kAvx512)
        chunk_avx512(scaled, q_norm, start, len, k, out);
      else if (isa == Isa::kAvx2)
        chunk_avx2(scaled, q_norm, start, len, k, out);
      else
#endif
        chunk_generic(scaled, start, len, k, out);
      if (kernel != nullptr) std::copy(k, k + std::min(len, n_ - start), kernel + start);
    }
#ifndef IMUPOSE_AVX2_DISPATCH
    (void)q_norm;
#endif
  }

  /// The centres from `first` (a multiple of four): feature f of centre first + l at [f·kBlockLanes + l].
  [[nodiscard]] const double* block(Eigen::Index first) const noexcept {
    return centres_.data() + (first / kBlockLanes) * kBlockLanes * d_ + first % kBlockLanes;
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
          const double t = u[f * kBlockLanes + l] - q[f];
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
    sum = _mm256_fmadd_pd(_mm256_load_pd(u + f * kBlockLanes), _mm256_broadcast_sd(q2 + f), sum);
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

  // The AVX-512 path: eight centres per kernel block, and the rows of the first panel two centres at
  // a time. A pair of rows is 2·4V doubles, V whole 512-bit vectors (V = 9 for D = 35: nine loads and
  // FMAs for two rows, 64-byte aligned, where 36-wide rows alone would straddle cache lines), with
  // the two kernel values broadcast to their lanes; the halves of the sums are added at the end of the
  // chunk. The kernel values are bitwise the AVX2 path's; the outputs round differently (two partial
  // sums per output).
  void chunk_avx512(const double* q2, double q_norm, Eigen::Index start, Eigen::Index len, double* k,
                    double* out) const noexcept {
    if (panels_.empty()) {
      fused_rows_avx512<0>(Panel{}, q2, q_norm, start, len, k, out);
      return;
    }
    with_vectors(panels_.front().vectors, [&](auto vectors) {
      fused_rows_avx512<decltype(vectors)::value>(panels_.front(), q2, q_norm, start, len, k, out);
    });
    for (std::size_t p = 1; p < panels_.size(); ++p)
      with_vectors(panels_[p].vectors, [&](auto vectors) {
        accumulate_rows_avx2<decltype(vectors)::value>(panels_[p], k, start, len, out);
      });
  }

  __attribute__((target("avx512f,avx2,fma"), always_inline)) static inline void add_feature_avx512(
      const double* u, const double* q2, Eigen::Index f, __m512d& sum) noexcept {
    sum = _mm512_fmadd_pd(_mm512_load_pd(u + f * kBlockLanes), _mm512_set1_pd(q2[f]), sum);
  }

  /// kernel_block_avx2 for the eight centres from `first` (a multiple of eight): the same operations
  /// in the same order per lane, so the same doubles.
  __attribute__((target("avx512f,avx2,fma"), always_inline)) inline __m512d kernel_block_avx512(
      const double* q2, __m512d neg_q_norm, __m512d upper, Eigen::Index first) const noexcept {
    const double* u = block(first);
    __m512d even = _mm512_add_pd(_mm512_load_pd(offset_minus_norms_.data() + first), neg_q_norm);
    __m512d odd = _mm512_setzero_pd();
    for (Eigen::Index f = kUnrolledFeatures; f < d_; ++f) add_feature_avx512(u, q2, f, even);
    // The first features in kernel_block_avx2's order (from the highest down, odd ones into `odd`),
    // as a loop: on the eight-lane path the AVX2 path's unrolled entry (a jump table per block) and
    // the unrolled row pairs below made the GP mean 25 % slower.
    Eigen::Index f = std::min(d_, kUnrolledFeatures);
    if (f % 2 == 1) add_feature_avx512(u, q2, --f, even);
    for (; f > 0; f -= 2) {
      add_feature_avx512(u, q2, f - 1, odd);
      add_feature_avx512(u, q2, f - 2, even);
    }
    // Zero-masked min: GCC 12's unmasked _mm512_min_pd warns of its own undefined operand.
    return kernel_exp_fma_lanes_bounded_avx512(_mm512_maskz_min_pd(0xFF, upper, _mm512_add_pd(even, odd)));
  }

  /// acc[0..V) += the rows of the eight centres from `c` times their kernel values k[0..8), as four
  /// pairs of rows (see above): vector v of a pair holds the pair's doubles [8v, 8v + 8), from the first
  /// row below 4V and from the second above (the middle vector of an odd V has both).
  template <int V>
  __attribute__((target("avx512f,avx2,fma"), always_inline)) static inline void add_row_pairs_avx512(
      const double* k, const double* c, __m512d* acc) noexcept {
    constexpr int kRowWidth = V * static_cast<int>(kLanes);
#pragma GCC unroll 1
    for (int pair = 0; pair < 4; ++pair) {  // not unrolled: see kernel_block_avx512
      const __m512d k0 = _mm512_set1_pd(k[2 * pair]);
      const __m512d k1 = _mm512_set1_pd(k[2 * pair + 1]);
      const __m512d split = _mm512_mask_blend_pd(0xF0, k0, k1);  // lanes 4..7 from the second row
      const double* rows = c + pair * 2 * kRowWidth;
#pragma GCC unroll 9
      for (int v = 0; v < V; ++v) {
        const __m512d kv = 8 * v + 8 <= kRowWidth ? k0 : 8 * v >= kRowWidth ? k1 : split;
        acc[v] = _mm512_fmadd_pd(_mm512_load_pd(rows + 8 * v), kv, acc[v]);
      }
    }
  }

  /// fused_rows_avx2 on eight lanes: the chunk's kernel values into k and the first panel's outputs.
  template <int V>
  __attribute__((target("avx512f,avx2,fma"))) void fused_rows_avx512(const Panel& panel, const double* q2,
                                                                     double q_norm, Eigen::Index start,
                                                                     Eigen::Index len, double* k,
                                                                     double* out) const noexcept {
    const __m512d upper = _mm512_set1_pd(std::min(offset_, 709.0));
    const __m512d neg_q_norm = _mm512_set1_pd(-q_norm);
    _mm512_store_pd(k, kernel_block_avx512(q2, neg_q_norm, upper, start));  // len >= 8
    __m512d acc[V > 0 ? V : 1];
#pragma GCC unroll 9
    for (int v = 0; v < V; ++v) acc[v] = _mm512_setzero_pd();
    const double* c = rows(panel, start);
    for (Eigen::Index b = 0; b < len; b += kBlockLanes, c += kBlockLanes * V * kLanes) {
      if (b + kBlockLanes < len)
        _mm512_store_pd(k + b + kBlockLanes,
                        kernel_block_avx512(q2, neg_q_norm, upper, start + b + kBlockLanes));
      if constexpr (V > 0) add_row_pairs_avx512<V>(k + b, c, acc);
    }
    if constexpr (V > 0) {
      constexpr int kRowWidth = V * static_cast<int>(kLanes);
      alignas(64) double halves[2 * kRowWidth];
#pragma GCC unroll 9
      for (int v = 0; v < V; ++v) _mm512_store_pd(halves + 8 * v, acc[v]);
      for (Eigen::Index j = 0; j < panel.outputs; ++j)
        out[panel.first_output + j] += halves[j] + halves[kRowWidth + j];
    }
  }
#endif

  Eigen::Index n_ = 0;
  Eigen::Index n4_ = 0;
  Eigen::Index n8_ = 0;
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
