// The two searches of SMO's working-set selection, over the solver's active variables: WSS 3 of
// Fan, Chen & Lin, "Working set selection using second order information for training SVM", JMLR 6
// (2005), written as libsvm's select_working_set:
//   i = argmax { −y_t G_t : t ∈ I_up },
//   j = argmin { −b_it² / a_it : t ∈ I_low, b_it > 0 },  b_it = −y_i G_i + y_t G_t,
//       a_it = Q_ii + Q_tt − 2 y_i y_t K_it (τ = 1e-12 when not positive),
// with I_up = {y = +1, α < C} ∪ {y = −1, α > 0} and I_low = {y = +1, α > 0} ∪ {y = −1, α < C}; the second
// search also returns max { y_t G_t : t ∈ I_low }, the other half of the stopping test m(α) − M(α).
// Ties go to the later index, as in libsvm (its comparisons are >= and <=).
//
// The selection is most of an SMO iteration's time: one pass over the active set for i and one for j,
// whose per-variable branches (the class and bound of each variable are mixed) the predictor cannot
// learn. On AVX2 CPUs (portable x86-64 builds, detail/cpu_dispatch.hpp) both passes run four variables
// at a time without branches: the bounds and classes become lane masks, each lane keeps its own best
// value and the last index that reached it, and the lanes are reduced at the end (the best value, then
// the largest index holding it). Every candidate's value is computed with the same operations as the
// scalar code (the class's sign applied by flipping the sign bit, which is exact), so both versions
// select the same pair, ties included (tests/imupose/learn/detail/test_smo_working_set.cpp, and the
// solver's results bit for bit in test_smo_solver.cpp). On AVX-512F CPUs the same passes run eight
// variables at a time, with the same results.
//
// The first search needs only G and the bounds, which the iteration before has just written: the pass
// that applies its gradient step G_t += Q_it Δα_i + Q_jt Δα_j (libsvm's loop, the same operations in
// the same order, compiled without FMA so that no multiply-add is contracted) also finds the next i,
// which saves a pass over the active set per iteration (update_gradient_find_max_violator).
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include "imupose/learn/detail/cpu_dispatch.hpp"

namespace imupose::detail {

/// Where a dual variable sits in its box [0, C_i].
enum SmoBound : unsigned char { kAtLower = 0, kAtUpper = 1, kFree = 2 };

/// The solver's active variables: gradient G, labels y (±1) and bounds, `size` of each.
struct SmoVariables {
  const double* gradient = nullptr;
  const signed char* label = nullptr;
  const SmoBound* bound = nullptr;
  std::size_t size = 0;
};

/// The first index of the pair: gmax = −y_i G_i, index −1 when I_up is empty (gmax is then −∞).
struct MaxViolator {
  double gmax = -std::numeric_limits<double>::infinity();
  std::ptrdiff_t index = -1;
};

/// The second index (−1 when no t qualifies) and gmax2 = max { y_t G_t : t ∈ I_low } (−∞ when empty).
struct SecondChoice {
  double gmax2 = -std::numeric_limits<double>::infinity();
  std::ptrdiff_t index = -1;
};

/// The gradient step of an SMO iteration: G_t += Q_it Δα_i + Q_jt Δα_j (rows i and j of Q over the
/// active set).
struct GradientStep {
  const double* q_i = nullptr;
  const double* q_j = nullptr;
  double delta_i = 0;
  double delta_j = 0;
};

/// libsvm's TAU: stands in for a non-positive a_it.
inline constexpr double kSmoTau = 1e-12;

namespace smo_wss {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
// A candidate t whose b² < |best| a (1 − 2⁻⁴⁰) loses without the division: each product rounds by
// < 2⁻⁵², so b² / a < |best| (1 − 2⁻⁴¹) exactly, and the rounded −b² / a is strictly above best.
// The vector passes test against the best value of all their lanes so far, not the candidate's own
// lane's: a candidate strictly worse than a value already found cannot be the final choice, and the
// choice (the smallest value, ties to the largest index) keeps its lane's best, because no candidate
// equal to it is ever skipped. The test then fails for nearly every candidate, so the branch around
// the division is predictable.
inline constexpr double kSkipMargin = 1.0 - 0x1p-40;

inline bool in_up(signed char y, SmoBound bound) {
  return y > 0 ? bound != kAtUpper : bound != kAtLower;
}
inline bool in_low(signed char y, SmoBound bound) {
  return y > 0 ? bound != kAtLower : bound != kAtUpper;
}

// The scalar tails below are never inlined: inside a target("avx512f") caller GCC would contract
// their multiplies and adds into FMAs (AVX-512F includes FMA), and their values must be the scalar
// code's. Compiled once for the baseline target, they round like it.

/// G_t += (Q_it Δα_i + Q_jt Δα_j) for t in [first, size), libsvm's operations in its order.
__attribute__((noinline)) inline void update_gradient_tail(double* gradient, std::size_t size,
                                                           const GradientStep& s, std::size_t first) {
  for (std::size_t t = first; t < size; ++t) gradient[t] += s.q_i[t] * s.delta_i + s.q_j[t] * s.delta_j;
}

/// Folds variables [first, size) into `best` with the scalar rules.
__attribute__((noinline)) inline void max_violator_tail(const SmoVariables& v, std::size_t first,
                                                        MaxViolator& best) {
  for (std::size_t t = first; t < v.size; ++t) {
    if (!in_up(v.label[t], v.bound[t])) continue;
    const double value = v.label[t] > 0 ? -v.gradient[t] : v.gradient[t];
    if (value >= best.gmax) {
      best.gmax = value;
      best.index = static_cast<std::ptrdiff_t>(t);
    }
  }
}

/// The per-candidate step of the second search, scalar; `obj_min` is the best −b²/a so far.
inline void consider(std::size_t t, double grad_diff, double quad, double& obj_min, SecondChoice& best) {
  const double gd2 = grad_diff * grad_diff;
  if (quad > 0) {
    const double bound = -obj_min * quad * kSkipMargin;
    if (bound < kInf && gd2 < bound) return;
  }
  const double obj = -gd2 / (quad > 0 ? quad : kSmoTau);
  if (obj <= obj_min) {
    best.index = static_cast<std::ptrdiff_t>(t);
    obj_min = obj;
  }
}

__attribute__((noinline)) inline void second_choice_tail(const SmoVariables& v, std::size_t first,
                                                         const MaxViolator& up, const double* q_i,
                                                         const double* qd, double& obj_min,
                                                         SecondChoice& best) {
  const auto i = static_cast<std::size_t>(up.index);
  const double two_yi = 2.0 * v.label[i];
  for (std::size_t t = first; t < v.size; ++t) {
    if (!in_low(v.label[t], v.bound[t])) continue;
    const double yg = v.label[t] > 0 ? v.gradient[t] : -v.gradient[t];
    if (yg >= best.gmax2) best.gmax2 = yg;
    const double grad_diff = up.gmax + yg;
    if (grad_diff > 0) {
      const double a = qd[i] + qd[t];
      const double b = two_yi * q_i[t];
      consider(t, grad_diff, v.label[t] > 0 ? a - b : a + b, obj_min, best);
    }
  }
}

/// The best of `lanes` lanes' values (max, or min when `minimum`), ties to the largest index, written
/// to value / index; lanes with index < 0 hold no candidate; false when none does. Comparisons only
/// (no arithmetic), for the vector passes' final reduction.
inline bool best_lane(const double* values, const long long* indices, int lanes, bool minimum, double& value,
                      std::ptrdiff_t& index) {
  int lane = -1;
  for (int l = 0; l < lanes; ++l) {
    if (indices[l] < 0) continue;
    if (lane < 0 || (minimum ? values[l] < values[lane] : values[l] > values[lane]) ||
        (values[l] == values[lane] && indices[l] > indices[lane]))
      lane = l;
  }
  if (lane < 0) return false;
  value = values[lane];
  index = static_cast<std::ptrdiff_t>(indices[lane]);
  return true;
}

}  // namespace smo_wss

/// i of the pair, scalar (the portable path).
inline MaxViolator find_max_violator_generic(const SmoVariables& v) {
  MaxViolator best;
  smo_wss::max_violator_tail(v, 0, best);
  return best;
}

/// The gradient step, then the next first search, scalar. `v.gradient` is `gradient`.
inline MaxViolator update_gradient_find_max_violator_generic(double* gradient, const SmoVariables& v,
                                                             const GradientStep& step) {
  // Eigen packets (SSE2, NEON): the same operations per entry as update_gradient_tail, which the
  // compiler would leave scalar (it cannot rule out aliasing).
  const auto n = static_cast<Eigen::Index>(v.size);
  using Column = Eigen::Map<const Eigen::ArrayXd>;
  Eigen::Map<Eigen::ArrayXd>(gradient, n) +=
      Column(step.q_i, n) * step.delta_i + Column(step.q_j, n) * step.delta_j;
  return find_max_violator_generic(v);
}

/// j of the pair and gmax2, scalar. `up` from find_max_violator (index >= 0), `q_i` row i of Q over the
/// active set, `qd` Q's diagonal.
inline SecondChoice find_second_choice_generic(const SmoVariables& v, const MaxViolator& up,
                                               const double* q_i, const double* qd) {
  SecondChoice best;
  double obj_min = smo_wss::kInf;
  smo_wss::second_choice_tail(v, 0, up, q_i, qd, obj_min, best);
  return best;
}

#ifdef IMUPOSE_AVX2_DISPATCH
namespace smo_wss {

// Plain AVX2 (no FMA) so that the compiler cannot contract the gradient step's multiply and add into
// one rounding: every value must be the one the scalar code computes.
#define IMUPOSE_SMO_AVX2 __attribute__((target("avx2"), always_inline))

/// Lane masks (all ones / zero) of four variables from t: y > 0, at the upper bound, at the lower bound.
struct LaneClasses {
  __m256d positive;
  __m256d upper;
  __m256d lower;
};

IMUPOSE_SMO_AVX2 inline LaneClasses lane_classes(const SmoVariables& v, std::size_t t) {
  int labels = 0;
  int bounds = 0;
  std::memcpy(&labels, v.label + t, 4);
  std::memcpy(&bounds, v.bound + t, 4);
  const __m256i y = _mm256_cvtepi8_epi64(_mm_cvtsi32_si128(labels));
  const __m256i b = _mm256_cvtepu8_epi64(_mm_cvtsi32_si128(bounds));
  return {_mm256_castsi256_pd(_mm256_cmpgt_epi64(y, _mm256_setzero_si256())),
          _mm256_castsi256_pd(_mm256_cmpeq_epi64(b, _mm256_set1_epi64x(kAtUpper))),
          _mm256_castsi256_pd(_mm256_cmpeq_epi64(b, _mm256_set1_epi64x(kAtLower)))};
}

/// Each lane's best value so far and the index of the variable that last reached it (−1: none yet).
struct LaneBest {
  __m256d value;
  __m256i index;
};

IMUPOSE_SMO_AVX2 inline LaneBest lane_best_start(double value) {
  return {_mm256_set1_pd(value), _mm256_set1_epi64x(-1)};
}

/// Takes `value` and `index` into the lanes of `take`.
IMUPOSE_SMO_AVX2 inline void lane_take(LaneBest& best, __m256d value, __m256i index, __m256d take) {
  best.value = _mm256_blendv_pd(best.value, value, take);
  best.index = _mm256_castpd_si256(
      _mm256_blendv_pd(_mm256_castsi256_pd(best.index), _mm256_castsi256_pd(index), take));
}

/// The best lane (max, or min when `minimum`), ties to the largest index, written to value / index;
/// false when no lane holds a candidate.
IMUPOSE_SMO_AVX2 inline bool lane_reduce(const LaneBest& best, bool minimum, double& value,
                                         std::ptrdiff_t& index) {
  alignas(32) double values[4];
  alignas(32) long long indices[4];
  _mm256_store_pd(values, best.value);
  _mm256_store_si256(reinterpret_cast<__m256i*>(indices), best.index);
  return best_lane(values, indices, 4, minimum, value, index);
}

/// One step of the first search over variables t..t+3 with gradient `g`: I_up is y > 0 and not at C,
/// or y < 0 and not at 0; the value −y G (the sign of G flipped where y > 0).
IMUPOSE_SMO_AVX2 inline void max_violator_lanes(const SmoVariables& v, std::size_t t, __m256d g,
                                                __m256i index, LaneBest& best) {
  const LaneClasses c = lane_classes(v, t);
  const __m256d out = _mm256_blendv_pd(c.lower, c.upper, c.positive);
  const __m256d value = _mm256_xor_pd(g, _mm256_and_pd(c.positive, _mm256_set1_pd(-0.0)));
  lane_take(best, value, index, _mm256_andnot_pd(out, _mm256_cmp_pd(value, best.value, _CMP_GE_OQ)));
}

IMUPOSE_SMO_AVX2 inline MaxViolator max_violator_result(const SmoVariables& v, std::size_t n4,
                                                        const LaneBest& best) {
  MaxViolator result;
  lane_reduce(best, false, result.gmax, result.index);
  max_violator_tail(v, n4, result);
  return result;
}

}  // namespace smo_wss

/// i of the pair, four variables at a time (same result as find_max_violator_generic).
__attribute__((target("avx2"))) inline MaxViolator find_max_violator_avx2(const SmoVariables& v) {
  const std::size_t n4 = v.size / 4 * 4;
  smo_wss::LaneBest best = smo_wss::lane_best_start(-smo_wss::kInf);
  __m256i index = _mm256_setr_epi64x(0, 1, 2, 3);
  const __m256i four = _mm256_set1_epi64x(4);
  for (std::size_t t = 0; t < n4; t += 4, index = _mm256_add_epi64(index, four))
    smo_wss::max_violator_lanes(v, t, _mm256_loadu_pd(v.gradient + t), index, best);
  return smo_wss::max_violator_result(v, n4, best);
}

/// The gradient step of an SMO iteration and the next iteration's first search in one pass (same
/// results as update_gradient followed by find_max_violator_generic).
__attribute__((target("avx2"))) inline MaxViolator update_gradient_find_max_violator_avx2(
    double* gradient, const SmoVariables& v, const GradientStep& step) {
  const std::size_t n4 = v.size / 4 * 4;
  const __m256d delta_i = _mm256_set1_pd(step.delta_i);
  const __m256d delta_j = _mm256_set1_pd(step.delta_j);
  smo_wss::LaneBest best = smo_wss::lane_best_start(-smo_wss::kInf);
  __m256i index = _mm256_setr_epi64x(0, 1, 2, 3);
  const __m256i four = _mm256_set1_epi64x(4);
  for (std::size_t t = 0; t < n4; t += 4, index = _mm256_add_epi64(index, four)) {
    const __m256d change = _mm256_add_pd(_mm256_mul_pd(_mm256_loadu_pd(step.q_i + t), delta_i),
                                         _mm256_mul_pd(_mm256_loadu_pd(step.q_j + t), delta_j));
    const __m256d g = _mm256_add_pd(_mm256_loadu_pd(gradient + t), change);
    _mm256_storeu_pd(gradient + t, g);
    smo_wss::max_violator_lanes(v, t, g, index, best);
  }
  smo_wss::update_gradient_tail(gradient, v.size, step, n4);
  return smo_wss::max_violator_result(v, n4, best);
}

/// j of the pair and gmax2, four variables at a time (same result as find_second_choice_generic). A
/// candidate skips the division when it loses against the best value of all lanes so far (see
/// smo_wss::kSkipMargin); four that all lose skip it together.
__attribute__((target("avx2"))) inline SecondChoice find_second_choice_avx2(const SmoVariables& v,
                                                                            const MaxViolator& up,
                                                                            const double* q_i,
                                                                            const double* qd) {
  const std::size_t n4 = v.size / 4 * 4;
  const auto i = static_cast<std::size_t>(up.index);
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d zero = _mm256_setzero_pd();
  const __m256d inf = _mm256_set1_pd(smo_wss::kInf);
  const __m256d all_ones = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  const __m256d gmax = _mm256_set1_pd(up.gmax);
  const __m256d qd_i = _mm256_set1_pd(qd[i]);
  const __m256d two_yi = _mm256_set1_pd(2.0 * v.label[i]);
  const __m256d tau = _mm256_set1_pd(kSmoTau);
  const __m256d margin = _mm256_set1_pd(smo_wss::kSkipMargin);
  __m256d gmax2 = _mm256_set1_pd(-smo_wss::kInf);
  smo_wss::LaneBest best = smo_wss::lane_best_start(smo_wss::kInf);
  __m256d best_of_lanes = inf;
  __m256i index = _mm256_setr_epi64x(0, 1, 2, 3);
  const __m256i four = _mm256_set1_epi64x(4);
  for (std::size_t t = 0; t < n4; t += 4, index = _mm256_add_epi64(index, four)) {
    const smo_wss::LaneClasses c = smo_wss::lane_classes(v, t);
    // I_low: y > 0 and not at 0, or y < 0 and not at C; the value y G (sign of G flipped where y < 0).
    const __m256d in = _mm256_xor_pd(_mm256_blendv_pd(c.upper, c.lower, c.positive), all_ones);
    const __m256d flip = _mm256_andnot_pd(c.positive, sign);
    const __m256d yg = _mm256_xor_pd(_mm256_loadu_pd(v.gradient + t), flip);
    // max over I_low; lanes outside keep their value (−∞ start). Equal values need no order here.
    gmax2 = _mm256_blendv_pd(gmax2, _mm256_max_pd(gmax2, yg), in);
    const __m256d grad_diff = _mm256_add_pd(gmax, yg);
    const __m256d candidate = _mm256_and_pd(in, _mm256_cmp_pd(grad_diff, zero, _CMP_GT_OQ));
    if (_mm256_movemask_pd(candidate) == 0) continue;
    // a − y_t (2 y_i K_it): a − b for y_t > 0, a + b otherwise (a − (−b) is a + b exactly).
    const __m256d a = _mm256_add_pd(qd_i, _mm256_loadu_pd(qd + t));
    const __m256d b = _mm256_mul_pd(two_yi, _mm256_loadu_pd(q_i + t));
    const __m256d quad = _mm256_sub_pd(a, _mm256_xor_pd(b, flip));
    const __m256d gd2 = _mm256_mul_pd(grad_diff, grad_diff);
    const __m256d positive_quad = _mm256_cmp_pd(quad, zero, _CMP_GT_OQ);
    const __m256d bound = _mm256_mul_pd(_mm256_mul_pd(_mm256_xor_pd(best_of_lanes, sign), quad), margin);
    const __m256d loses = _mm256_and_pd(positive_quad, _mm256_and_pd(_mm256_cmp_pd(bound, inf, _CMP_LT_OQ),
                                                                     _mm256_cmp_pd(gd2, bound, _CMP_LT_OQ)));
    const __m256d need = _mm256_andnot_pd(loses, candidate);
    if (_mm256_movemask_pd(need) == 0) continue;
    const __m256d obj = _mm256_div_pd(_mm256_xor_pd(gd2, sign), _mm256_blendv_pd(tau, quad, positive_quad));
    const __m256d take = _mm256_and_pd(need, _mm256_cmp_pd(obj, best.value, _CMP_LE_OQ));
    smo_wss::lane_take(best, obj, index, take);
    if (_mm256_movemask_pd(take) != 0) {  // rare: the lanes' final reduction, on the best so far
      double lowest = smo_wss::kInf;
      std::ptrdiff_t at = -1;
      smo_wss::lane_reduce(best, true, lowest, at);
      best_of_lanes = _mm256_set1_pd(lowest);
    }
  }
  alignas(32) double maxima[4];
  _mm256_store_pd(maxima, gmax2);
  SecondChoice result;
  for (const double m : maxima)
    if (m >= result.gmax2) result.gmax2 = m;
  double obj_min = smo_wss::kInf;
  smo_wss::lane_reduce(best, true, obj_min, result.index);
  smo_wss::second_choice_tail(v, n4, up, q_i, qd, obj_min, result);
  return result;
}
#undef IMUPOSE_SMO_AVX2

// The same three passes eight variables at a time on AVX-512F CPUs (cpu_has_avx512()). AVX-512F
// includes FMA, so GCC may contract a multiply and an add written as plain vector operations into one
// rounding; every arithmetic operation here is therefore an explicitly rounded one (the maskz_*_round
// forms with all lanes set, which compile to the plain instructions), and the results are the scalar
// code's bit for bit, like the AVX2 passes'.
namespace smo_wss {

#define IMUPOSE_SMO_AVX512 __attribute__((target("avx512f,avx2"), always_inline))

inline constexpr __mmask8 kAllLanes = 0xFF;
inline constexpr int kRoundAsTheCpu = _MM_FROUND_CUR_DIRECTION;

IMUPOSE_SMO_AVX512 inline __m512d add8(__m512d a, __m512d b) {
  return _mm512_maskz_add_round_pd(kAllLanes, a, b, kRoundAsTheCpu);
}
IMUPOSE_SMO_AVX512 inline __m512d sub8(__m512d a, __m512d b) {
  return _mm512_maskz_sub_round_pd(kAllLanes, a, b, kRoundAsTheCpu);
}
IMUPOSE_SMO_AVX512 inline __m512d mul8(__m512d a, __m512d b) {
  return _mm512_maskz_mul_round_pd(kAllLanes, a, b, kRoundAsTheCpu);
}
IMUPOSE_SMO_AVX512 inline __m512d div8(__m512d a, __m512d b) {
  return _mm512_maskz_div_round_pd(kAllLanes, a, b, kRoundAsTheCpu);
}
/// a with the sign bit flipped in the lanes of `flip` (exact).
IMUPOSE_SMO_AVX512 inline __m512d flip_sign8(__m512d a, __mmask8 flip) {
  const __m512i bits = _mm512_castpd_si512(a);
  return _mm512_castsi512_pd(_mm512_mask_xor_epi64(bits, flip, bits, _mm512_set1_epi64(INT64_MIN)));
}

/// Lane masks of eight variables from t: y > 0, at the upper bound, at the lower bound.
struct LaneClasses8 {
  __mmask8 positive;
  __mmask8 upper;
  __mmask8 lower;
};

IMUPOSE_SMO_AVX512 inline LaneClasses8 lane_classes8(const SmoVariables& v, std::size_t t) {
  long long labels = 0;
  long long bounds = 0;
  std::memcpy(&labels, v.label + t, 8);
  std::memcpy(&bounds, v.bound + t, 8);
  // Zero-masked widenings: GCC 12's unmasked ones warn of their own undefined operand.
  const __m512i y = _mm512_maskz_cvtepi8_epi64(kAllLanes, _mm_cvtsi64_si128(labels));
  const __m512i b = _mm512_maskz_cvtepu8_epi64(kAllLanes, _mm_cvtsi64_si128(bounds));
  return {_mm512_cmpgt_epi64_mask(y, _mm512_setzero_si512()),
          _mm512_cmpeq_epi64_mask(b, _mm512_set1_epi64(kAtUpper)),
          _mm512_cmpeq_epi64_mask(b, _mm512_set1_epi64(kAtLower))};
}

/// LaneBest on eight lanes.
struct LaneBest8 {
  __m512d value;
  __m512i index;
};

IMUPOSE_SMO_AVX512 inline LaneBest8 lane_best_start8(double value) {
  return {_mm512_set1_pd(value), _mm512_set1_epi64(-1)};
}

IMUPOSE_SMO_AVX512 inline void lane_take8(LaneBest8& best, __m512d value, __m512i index, __mmask8 take) {
  best.value = _mm512_mask_mov_pd(best.value, take, value);
  best.index = _mm512_mask_mov_epi64(best.index, take, index);
}

/// lane_reduce on eight lanes.
IMUPOSE_SMO_AVX512 inline bool lane_reduce8(const LaneBest8& best, bool minimum, double& value,
                                            std::ptrdiff_t& index) {
  alignas(64) double values[8];
  alignas(64) long long indices[8];
  _mm512_store_pd(values, best.value);
  _mm512_store_si512(indices, best.index);
  return best_lane(values, indices, 8, minimum, value, index);
}

/// max_violator_lanes on eight variables from t.
IMUPOSE_SMO_AVX512 inline void max_violator_lanes8(const SmoVariables& v, std::size_t t, __m512d g,
                                                   __m512i index, LaneBest8& best) {
  const LaneClasses8 c = lane_classes8(v, t);
  const auto out = static_cast<__mmask8>((c.positive & c.upper) | (~c.positive & c.lower));
  const __m512d value = flip_sign8(g, c.positive);
  lane_take8(best, value, index,
             static_cast<__mmask8>(~out & _mm512_cmp_pd_mask(value, best.value, _CMP_GE_OQ)));
}

IMUPOSE_SMO_AVX512 inline MaxViolator max_violator_result8(const SmoVariables& v, std::size_t n8,
                                                           const LaneBest8& best) {
  MaxViolator result;
  lane_reduce8(best, false, result.gmax, result.index);
  max_violator_tail(v, n8, result);
  return result;
}

IMUPOSE_SMO_AVX512 inline __m512i first_lane_indices8() {
  return _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
}

}  // namespace smo_wss

/// i of the pair, eight variables at a time (same result as find_max_violator_generic).
__attribute__((target("avx512f,avx2"))) inline MaxViolator find_max_violator_avx512(const SmoVariables& v) {
  const std::size_t n8 = v.size / 8 * 8;
  smo_wss::LaneBest8 best = smo_wss::lane_best_start8(-smo_wss::kInf);
  __m512i index = smo_wss::first_lane_indices8();
  const __m512i eight = _mm512_set1_epi64(8);
  for (std::size_t t = 0; t < n8; t += 8, index = _mm512_add_epi64(index, eight))
    smo_wss::max_violator_lanes8(v, t, _mm512_loadu_pd(v.gradient + t), index, best);
  return smo_wss::max_violator_result8(v, n8, best);
}

/// update_gradient_find_max_violator_avx2 eight variables at a time (the same results).
__attribute__((target("avx512f,avx2"))) inline MaxViolator update_gradient_find_max_violator_avx512(
    double* gradient, const SmoVariables& v, const GradientStep& step) {
  using namespace smo_wss;  // NOLINT(google-build-using-namespace): the eight-lane helpers
  const std::size_t n8 = v.size / 8 * 8;
  const __m512d delta_i = _mm512_set1_pd(step.delta_i);
  const __m512d delta_j = _mm512_set1_pd(step.delta_j);
  LaneBest8 best = lane_best_start8(-kInf);
  __m512i index = first_lane_indices8();
  const __m512i eight = _mm512_set1_epi64(8);
  for (std::size_t t = 0; t < n8; t += 8, index = _mm512_add_epi64(index, eight)) {
    const __m512d change =
        add8(mul8(_mm512_loadu_pd(step.q_i + t), delta_i), mul8(_mm512_loadu_pd(step.q_j + t), delta_j));
    const __m512d g = add8(_mm512_loadu_pd(gradient + t), change);
    _mm512_storeu_pd(gradient + t, g);
    max_violator_lanes8(v, t, g, index, best);
  }
  update_gradient_tail(gradient, v.size, step, n8);
  return max_violator_result8(v, n8, best);
}

/// find_second_choice_avx2 eight variables at a time (the same result: a candidate skips the division
/// only when it loses against the best value of all lanes so far, whatever the lanes).
__attribute__((target("avx512f,avx2"))) inline SecondChoice find_second_choice_avx512(const SmoVariables& v,
                                                                                      const MaxViolator& up,
                                                                                      const double* q_i,
                                                                                      const double* qd) {
  using namespace smo_wss;  // NOLINT(google-build-using-namespace): the eight-lane helpers
  const std::size_t n8 = v.size / 8 * 8;
  const auto i = static_cast<std::size_t>(up.index);
  const __m512d zero = _mm512_setzero_pd();
  const __m512d inf = _mm512_set1_pd(kInf);
  const __m512d gmax = _mm512_set1_pd(up.gmax);
  const __m512d qd_i = _mm512_set1_pd(qd[i]);
  const __m512d two_yi = _mm512_set1_pd(2.0 * v.label[i]);
  const __m512d tau = _mm512_set1_pd(kSmoTau);
  const __m512d margin = _mm512_set1_pd(kSkipMargin);
  __m512d gmax2 = _mm512_set1_pd(-kInf);
  LaneBest8 best = lane_best_start8(kInf);
  __m512d best_of_lanes = inf;
  __m512i index = first_lane_indices8();
  const __m512i eight = _mm512_set1_epi64(8);
  for (std::size_t t = 0; t < n8; t += 8, index = _mm512_add_epi64(index, eight)) {
    const LaneClasses8 c = lane_classes8(v, t);
    // I_low: y > 0 and not at 0, or y < 0 and not at C; the value y G (sign flipped where y < 0).
    const auto in = static_cast<__mmask8>(~((c.positive & c.lower) | (~c.positive & c.upper)));
    const auto flip = static_cast<__mmask8>(~c.positive);
    const __m512d yg = flip_sign8(_mm512_loadu_pd(v.gradient + t), flip);
    gmax2 = _mm512_mask_max_pd(gmax2, in, gmax2, yg);
    const __m512d grad_diff = add8(gmax, yg);
    // No early exit for blocks without a candidate (the AVX2 pass has one): on eight lanes it is hard
    // to predict, and the loads below cost less than its mispredictions (3-4 % of posetrain on Zen 5).
    const auto candidate = static_cast<__mmask8>(in & _mm512_cmp_pd_mask(grad_diff, zero, _CMP_GT_OQ));
    const __m512d a = add8(qd_i, _mm512_loadu_pd(qd + t));
    const __m512d b = mul8(two_yi, _mm512_loadu_pd(q_i + t));
    const __m512d quad = sub8(a, flip_sign8(b, flip));
    const __m512d gd2 = mul8(grad_diff, grad_diff);
    const __mmask8 positive_quad = _mm512_cmp_pd_mask(quad, zero, _CMP_GT_OQ);
    const __m512d bound = mul8(mul8(flip_sign8(best_of_lanes, kAllLanes), quad), margin);
    const auto loses = static_cast<__mmask8>(positive_quad & _mm512_cmp_pd_mask(bound, inf, _CMP_LT_OQ) &
                                             _mm512_cmp_pd_mask(gd2, bound, _CMP_LT_OQ));
    const auto need = static_cast<__mmask8>(candidate & ~loses);
    if (need == 0) continue;
    const __m512d obj = div8(flip_sign8(gd2, kAllLanes), _mm512_mask_mov_pd(tau, positive_quad, quad));
    const auto take = static_cast<__mmask8>(need & _mm512_cmp_pd_mask(obj, best.value, _CMP_LE_OQ));
    lane_take8(best, obj, index, take);
    if (take != 0) {  // rare: the lanes' final reduction, on the best so far
      double lowest = kInf;
      std::ptrdiff_t at = -1;
      lane_reduce8(best, true, lowest, at);
      best_of_lanes = _mm512_set1_pd(lowest);
    }
  }
  alignas(64) double maxima[8];
  _mm512_store_pd(maxima, gmax2);
  SecondChoice result;
  for (const double m : maxima)
    if (m >= result.gmax2) result.gmax2 = m;
  double obj_min = kInf;
  lane_reduce8(best, true, obj_min, result.index);
  second_choice_tail(v, n8, up, q_i, qd, obj_min, result);
  return result;
}
#undef IMUPOSE_SMO_AVX512
#endif

/// i of the pair on the CPU's best path.
inline MaxViolator find_max_violator(const SmoVariables& v) {
#ifdef IMUPOSE_AVX2_DISPATCH
  if (cpu_has_avx512()) return find_max_violator_avx512(v);
  if (cpu_has_avx2()) return find_max_violator_avx2(v);
#endif
  return find_max_violator_generic(v);
}

/// The gradient step of an iteration and the next iteration's i, on the CPU's best path. `v` describes
/// the variables after the step's bound changes; `v.gradient` is `gradient`.
inline MaxViolator update_gradient_find_max_violator(double* gradient, const SmoVariables& v,
                                                     const GradientStep& step) {
#ifdef IMUPOSE_AVX2_DISPATCH
  if (cpu_has_avx512()) return update_gradient_find_max_violator_avx512(gradient, v, step);
  if (cpu_has_avx2()) return update_gradient_find_max_violator_avx2(gradient, v, step);
#endif
  return update_gradient_find_max_violator_generic(gradient, v, step);
}

/// j of the pair and gmax2 on the CPU's best path.
inline SecondChoice find_second_choice(const SmoVariables& v, const MaxViolator& up, const double* q_i,
                                       const double* qd) {
#ifdef IMUPOSE_AVX2_DISPATCH
  if (cpu_has_avx512()) return find_second_choice_avx512(v, up, q_i, qd);
  if (cpu_has_avx2()) return find_second_choice_avx2(v, up, q_i, qd);
#endif
  return find_second_choice_generic(v, up, q_i, qd);
}

}  // namespace imupose::detail
