// exp() of kernel exponents, in place: the inner loop of every squared-exponential evaluation (the GP
// kernel, Eq. 1, and the SVM's RBF kernel). Two things on top of Eigen's array exp:
//
//  1. Results below 1e-300 are flushed to 0 (inputs are first clamped at -700, so no subnormal number
//     is ever produced). A kernel value that small carries nothing next to the others (the largest is
//     alpha², and a frame's pose is a sum of hundreds of them), but each x86 instruction that produces
//     or consumes a subnormal double takes a microcode assist. Measured on the 6×500 test model: one
//     GP mean 13.9 µs with the subnormals, 4.7 µs flushed; a GP frame with variance far from the data
//     36.4 → 14.5 µs (bench_cpu_kernels BM_PredictFrame/far).
//  2. In builds for baseline x86-64 (SSE2; the portable default) a runtime-dispatched AVX2 loop
//     computes four lanes at a time with exactly the operations of Eigen's SSE2 pexp (Cephes' Padé
//     form, no FMA) and the same split of head, packets and scalar tail, so both paths give bitwise the
//     same numbers: a model's output does not depend on the CPU it runs on
//     (tests/imupose/learn/detail/test_kernel_exp.cpp). Builds that already target AVX2
//     (-DIMUPOSE_NATIVE=ON) use Eigen's own exp.
//
// kernel_exp_fma_lanes is a second AVX2 exp for the per-frame kernel expansions
// (kernel_expansion.hpp), where exp is most of the work: no division (Eigen's Padé form divides, and a
// four-lane division issues only every ~8 cycles), so about twice the throughput, within 2 ulps of
// std::exp like the one above but not bitwise Eigen's. The same flush, decided on the exponent (below
// ln(1e-300)) rather than on the value, so that it also replaces the clamp at -700.
#pragma once

#include <Eigen/Core>

#include <cstdint>

#include "imupose/learn/detail/cpu_dispatch.hpp"

namespace imupose::detail {

/// Exponents are clamped here first: exp(-700) ≈ 1e-304 is still a normal double.
inline constexpr double kKernelExpClampBelow = -700.0;
/// Kernel values below this are set to exactly 0.
inline constexpr double kKernelExpFlushBelow = 1e-300;

/// The portable path: Eigen's vectorised exp (packets of its compile-time ISA, scalar std::exp for a
/// misaligned head and the tail), then the flush.
inline void kernel_exp_generic(double* data, Eigen::Index n) noexcept {
  Eigen::Map<Eigen::ArrayXd> a(data, n);
  a = a.max(kKernelExpClampBelow).exp();
  for (Eigen::Index i = 0; i < n; ++i) data[i] = data[i] < kKernelExpFlushBelow ? 0.0 : data[i];
}

#ifdef IMUPOSE_AVX2_DISPATCH
/// Four lanes of Eigen's pexp_double as its SSE2 build evaluates it (pmadd = mul then add, pldexp
/// splitting 2^n into four factors), then the flush. Only called when the CPU has AVX2.
__attribute__((target("avx2"))) inline __m256d kernel_exp_avx2_lanes(__m256d x) noexcept {
  const __m256d in = _mm256_max_pd(x, _mm256_set1_pd(kKernelExpClampBelow));
  x = _mm256_max_pd(_mm256_min_pd(in, _mm256_set1_pd(709.784)), _mm256_set1_pd(-709.784));
  __m256d fx = _mm256_add_pd(_mm256_mul_pd(_mm256_set1_pd(1.4426950408889634073599), x), _mm256_set1_pd(0.5));
  fx = _mm256_floor_pd(fx);
  const __m256d tmp = _mm256_mul_pd(fx, _mm256_set1_pd(0.693145751953125));
  const __m256d z = _mm256_mul_pd(fx, _mm256_set1_pd(1.42860682030941723212e-6));
  x = _mm256_sub_pd(_mm256_sub_pd(x, tmp), z);
  const __m256d x2 = _mm256_mul_pd(x, x);
  __m256d px = _mm256_set1_pd(1.26177193074810590878e-4);
  px = _mm256_add_pd(_mm256_mul_pd(px, x2), _mm256_set1_pd(3.02994407707441961300e-2));
  px = _mm256_add_pd(_mm256_mul_pd(px, x2), _mm256_set1_pd(9.99999999999999999910e-1));
  px = _mm256_mul_pd(px, x);
  __m256d qx = _mm256_set1_pd(3.00198505138664455042e-6);
  qx = _mm256_add_pd(_mm256_mul_pd(qx, x2), _mm256_set1_pd(2.52448340349684104192e-3));
  qx = _mm256_add_pd(_mm256_mul_pd(qx, x2), _mm256_set1_pd(2.27265548208155028766e-1));
  qx = _mm256_add_pd(_mm256_mul_pd(qx, x2), _mm256_set1_pd(2.00000000000000000009e0));
  x = _mm256_div_pd(px, _mm256_sub_pd(qx, px));
  x = _mm256_add_pd(_mm256_mul_pd(_mm256_set1_pd(2.0), x), _mm256_set1_pd(1.0));
  // pldexp(x, fx): exponent clamped to ±2099, 2^e = 2^b · 2^b · 2^b · 2^(e-3b) with b = floor(e/4).
  const __m256d e = _mm256_max_pd(_mm256_min_pd(fx, _mm256_set1_pd(2099.0)), _mm256_set1_pd(-2099.0));
  const __m128i ei = _mm256_cvtpd_epi32(e);
  const __m128i b = _mm_srai_epi32(ei, 2);
  const __m128i rest = _mm_sub_epi32(_mm_sub_epi32(_mm_sub_epi32(ei, b), b), b);
  const __m256i bias = _mm256_set1_epi64x(1023);
  const __m256d c =
      _mm256_castsi256_pd(_mm256_slli_epi64(_mm256_add_epi64(_mm256_cvtepi32_epi64(b), bias), 52));
  const __m256d c_rest =
      _mm256_castsi256_pd(_mm256_slli_epi64(_mm256_add_epi64(_mm256_cvtepi32_epi64(rest), bias), 52));
  __m256d out = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(x, c), c), c), c_rest);
  out = _mm256_max_pd(in, out);  // Eigen's final pmax(ldexp, input) (operands as its _mm_max_pd(b, a))
  return _mm256_andnot_pd(_mm256_cmp_pd(out, _mm256_set1_pd(kKernelExpFlushBelow), _CMP_LT_OQ), out);
}

__attribute__((target("avx2"))) inline void kernel_exp_avx2(double* data, Eigen::Index n) noexcept {
  // Eigen peels one scalar element when the data is not 16-byte aligned; do the same so that every
  // element takes the same route (packet or scalar) as on the generic path.
  Eigen::Index i = (reinterpret_cast<std::uintptr_t>(data) % 16 != 0 && n > 0) ? 1 : 0;
  if (i == 1) kernel_exp_generic(data, 1);
  for (; i + 4 <= n; i += 4) _mm256_storeu_pd(data + i, kernel_exp_avx2_lanes(_mm256_loadu_pd(data + i)));
  kernel_exp_generic(data + i, n - i);  // pairs as SSE2 packets, an odd last element as std::exp
}

/// a + b·r, one pair of Estrin's scheme.
__attribute__((target("avx2,fma"))) inline __m256d polynomial_pair(__m256d r, double a, double b) noexcept {
  return _mm256_fmadd_pd(_mm256_set1_pd(b), r, _mm256_set1_pd(a));
}

/// Exponents below this give exactly 0 in kernel_exp_fma_lanes: ln(1e-300) lifted by 1e-10, so that
/// every value it returns is at least kKernelExpFlushBelow despite exp's rounding (the flush of
/// kernel_exp on the value itself, moved to the input where it is one comparison and lets the
/// polynomial skip the clamp below).
inline constexpr double kKernelExpFlushExponent = -690.7755278981;

/// kernel_exp_fma_lanes for x <= 709, which the caller guarantees (the kernel expansion clamps its
/// exponents at min(o, 709) anyway, so that one min does both). x = n·ln2 + r with n = round(x/ln2)
/// (the 1.5·2^52 shift rounds to nearest and leaves n in the low mantissa bits) and r reduced in two
/// steps (Cephes' split of ln2: n·C1 is exact, so x − n·C1 is too); e^r = 1 + r + r²·Q(r) on
/// |r| <= ln2/2 with Q the Taylor polynomial up to r^13/13! (truncation error r^14/14! < 5e-18),
/// evaluated in Estrin's scheme as q0 + r⁴(q1 + r⁴ q2): a dependency chain of 6 FMAs instead of
/// Horner's 13, which keeps more lanes in flight; the 1 is added last, so the result carries about
/// one rounding. Then 2^n goes into the exponent bits (n in [-997, 1023] above the flush keeps the
/// result normal). Lanes below kKernelExpFlushExponent, or NaN, are 0 whatever the arithmetic made of
/// them (no clamp below: their garbage is masked, never used).
__attribute__((target("avx2,fma"))) inline __m256d kernel_exp_fma_lanes_bounded(__m256d x) noexcept {
  const __m256d flushed = _mm256_cmp_pd(x, _mm256_set1_pd(kKernelExpFlushExponent), _CMP_NGE_UQ);
  const __m256d shift = _mm256_set1_pd(6755399441055744.0);  // 1.5·2^52
  const __m256d shifted = _mm256_fmadd_pd(x, _mm256_set1_pd(1.4426950408889634073599), shift);
  const __m256d n = _mm256_sub_pd(shifted, shift);
  __m256d r = _mm256_fnmadd_pd(n, _mm256_set1_pd(0.693145751953125), x);
  r = _mm256_fnmadd_pd(n, _mm256_set1_pd(1.42860682030941723212e-6), r);
  const __m256d r2 = _mm256_mul_pd(r, r);
  const __m256d r4 = _mm256_mul_pd(r2, r2);
  // Q(r) = Σ_{k=2..13} r^(k-2)/k! = q0 + r⁴(q1 + r⁴ q2), each q a cubic of two pairs.
  const __m256d q0 =
      _mm256_fmadd_pd(polynomial_pair(r, 1.0 / 24, 1.0 / 120), r2, polynomial_pair(r, 1.0 / 2, 1.0 / 6));
  const __m256d q1 = _mm256_fmadd_pd(polynomial_pair(r, 1.0 / 40320, 1.0 / 362880), r2,
                                     polynomial_pair(r, 1.0 / 720, 1.0 / 5040));
  const __m256d q2 = _mm256_fmadd_pd(polynomial_pair(r, 1.0 / 479001600, 1.0 / 6227020800), r2,
                                     polynomial_pair(r, 1.0 / 3628800, 1.0 / 39916800));
  const __m256d q = _mm256_fmadd_pd(_mm256_fmadd_pd(q2, r4, q1), r4, q0);
  const __m256d p = _mm256_add_pd(_mm256_set1_pd(1.0), _mm256_fmadd_pd(r2, q, r));
  // The low 12 bits of `shifted` are n (two's complement): shifted to the exponent field and added to
  // e^r's bits they multiply it by 2^n.
  const __m256i scale = _mm256_slli_epi64(_mm256_castpd_si256(shifted), 52);
  const __m256d out = _mm256_castsi256_pd(_mm256_add_epi64(_mm256_castpd_si256(p), scale));
  return _mm256_andnot_pd(flushed, out);
}

/// a + b·r on eight lanes (polynomial_pair's AVX-512 form).
__attribute__((target("avx512f,avx2,fma"))) inline __m512d polynomial_pair_avx512(__m512d r, double a,
                                                                                  double b) noexcept {
  return _mm512_fmadd_pd(_mm512_set1_pd(b), r, _mm512_set1_pd(a));
}

/// kernel_exp_fma_lanes_bounded on eight lanes: the same operations lane by lane, so each lane's value
/// is bitwise the four-lane version's (tests/imupose/learn/detail/test_kernel_exp.cpp). Only called
/// when the CPU has AVX-512F (cpu_has_avx512()).
__attribute__((target("avx512f,avx2,fma"))) inline __m512d kernel_exp_fma_lanes_bounded_avx512(
    __m512d x) noexcept {
  // Lanes at or above the flush exponent are kept: the complement of the four-lane NGE_UQ test (NaN too).
  const __mmask8 keep = _mm512_cmp_pd_mask(x, _mm512_set1_pd(kKernelExpFlushExponent), _CMP_GE_OQ);
  const __m512d shift = _mm512_set1_pd(6755399441055744.0);  // 1.5·2^52
  const __m512d shifted = _mm512_fmadd_pd(x, _mm512_set1_pd(1.4426950408889634073599), shift);
  const __m512d n = _mm512_sub_pd(shifted, shift);
  __m512d r = _mm512_fnmadd_pd(n, _mm512_set1_pd(0.693145751953125), x);
  r = _mm512_fnmadd_pd(n, _mm512_set1_pd(1.42860682030941723212e-6), r);
  const __m512d r2 = _mm512_mul_pd(r, r);
  const __m512d r4 = _mm512_mul_pd(r2, r2);
  const __m512d q0 = _mm512_fmadd_pd(polynomial_pair_avx512(r, 1.0 / 24, 1.0 / 120), r2,
                                     polynomial_pair_avx512(r, 1.0 / 2, 1.0 / 6));
  const __m512d q1 = _mm512_fmadd_pd(polynomial_pair_avx512(r, 1.0 / 40320, 1.0 / 362880), r2,
                                     polynomial_pair_avx512(r, 1.0 / 720, 1.0 / 5040));
  const __m512d q2 = _mm512_fmadd_pd(polynomial_pair_avx512(r, 1.0 / 479001600, 1.0 / 6227020800), r2,
                                     polynomial_pair_avx512(r, 1.0 / 3628800, 1.0 / 39916800));
  const __m512d q = _mm512_fmadd_pd(_mm512_fmadd_pd(q2, r4, q1), r4, q0);
  const __m512d p = _mm512_add_pd(_mm512_set1_pd(1.0), _mm512_fmadd_pd(r2, q, r));
  // The zero-masked shift: GCC 12's unmasked _mm512_slli_epi64 warns of its own undefined operand.
  const __m512i scale = _mm512_maskz_slli_epi64(0xFF, _mm512_castpd_si512(shifted), 52);
  const __m512d out = _mm512_castsi512_pd(_mm512_add_epi64(_mm512_castpd_si512(p), scale));
  return _mm512_maskz_mov_pd(keep, out);
}

/// Four lanes of exp(x), flushed to 0 like kernel_exp (values below 1e-300 never appear: exponents
/// below kKernelExpFlushExponent give 0) and clamped at 709 above (exp(709) ≈ 8e307, still finite):
/// kernel_exp_fma_lanes_bounded after the clamp. Within 2 ulps of std::exp. Only called when the CPU
/// has AVX2 and FMA.
__attribute__((target("avx2,fma"))) inline __m256d kernel_exp_fma_lanes(__m256d x) noexcept {
  return kernel_exp_fma_lanes_bounded(_mm256_min_pd(_mm256_set1_pd(709.0), x));
}
#endif

/// data[i] = exp(data[i]) for n values, flushed to 0 below 1e-300 (see the top of this file).
inline void kernel_exp(double* data, Eigen::Index n) noexcept {
#ifdef IMUPOSE_AVX2_DISPATCH
  if (cpu_has_avx2()) {
    kernel_exp_avx2(data, n);
    return;
  }
#endif
  kernel_exp_generic(data, n);
}

}  // namespace imupose::detail
