// detail::find_max_violator / find_second_choice: the scalar search picks libsvm's pair (checked
// against a plain reference that evaluates every candidate's −b²/a, so the division skip never changes
// the choice), and the dispatched AVX2 and AVX-512 searches pick the same pair with the same values,
// ties included, on states full of ties (gradients and kernel values drawn from a few values), every
// bound mix and every length mod 8. The fused gradient step (G += Q_i Δα_i + Q_j Δα_j, then the next
// first search) gives the gradient and the index of the two separate passes, on every path.
#include "imupose/learn/detail/smo_working_set.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <random>
#include <vector>

#include "support/cpu_kernel_checks.hpp"

namespace imupose::detail {
namespace {

using testing::bitwise_equal;

struct State {
  std::vector<double> gradient;
  std::vector<signed char> label;
  std::vector<SmoBound> bound;
  std::vector<double> q;   // row i of Q
  std::vector<double> qd;  // Q's diagonal
  [[nodiscard]] SmoVariables view() const {
    return {gradient.data(), label.data(), bound.data(), gradient.size()};
  }
};

/// `ties`: gradients and kernel values from a handful of values (so that many candidates tie).
State random_state(std::size_t n, bool ties, std::mt19937_64& rng) {
  std::uniform_int_distribution<int> pick(0, 5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  const double few[] = {-1.0, -0.5, -0.0, 0.0, 0.25, 1.0};
  State s;
  for (std::size_t t = 0; t < n; ++t) {
    s.gradient.push_back(ties ? few[pick(rng)] : u(rng));
    s.label.push_back(pick(rng) % 2 == 0 ? 1 : -1);
    s.bound.push_back(static_cast<SmoBound>(pick(rng) % 3));
    s.q.push_back(ties ? few[pick(rng)] * 0.8 : u(rng) * 0.5);
    // Mostly RBF's unit diagonal; some entries make a_it <= 0, which takes tau.
    s.qd.push_back(pick(rng) == 0 ? 0.0 : 1.0);
  }
  return s;
}

/// libsvm's selection written out plainly: every candidate's objective, the last index of the best.
SecondChoice reference_second(const State& s, const MaxViolator& up) {
  SecondChoice best;
  double obj_min = std::numeric_limits<double>::infinity();
  const auto i = static_cast<std::size_t>(up.index);
  for (std::size_t t = 0; t < s.gradient.size(); ++t) {
    const bool low = s.label[t] > 0 ? s.bound[t] != kAtLower : s.bound[t] != kAtUpper;
    if (!low) continue;
    const double yg = s.label[t] > 0 ? s.gradient[t] : -s.gradient[t];
    if (yg >= best.gmax2) best.gmax2 = yg;
    const double b = up.gmax + yg;
    if (!(b > 0)) continue;
    const double quad = s.label[t] > 0 ? s.qd[i] + s.qd[t] - 2.0 * s.label[i] * s.q[t]
                                       : s.qd[i] + s.qd[t] + 2.0 * s.label[i] * s.q[t];
    const double obj = -(b * b) / (quad > 0 ? quad : kSmoTau);
    if (obj <= obj_min) {
      obj_min = obj;
      best.index = static_cast<std::ptrdiff_t>(t);
    }
  }
  return best;
}

TEST(SmoWorkingSet, MaxViolatorIsTheLastLargestOverIUp) {
  State s;
  s.gradient = {-1.0, 2.0, -1.0, 0.5, -3.0};
  s.label = {1, -1, 1, 1, 1};
  s.bound = {kFree, kAtLower, kAtLower, kFree, kAtUpper};
  // I_up: t = 0 (value 1), t = 2 (value 1), t = 3 (−0.5); t = 1 is y = −1 at 0, t = 4 is y = +1 at C.
  const MaxViolator up = find_max_violator_generic(s.view());
  EXPECT_EQ(up.index, 2);
  EXPECT_EQ(up.gmax, 1.0);
}

TEST(SmoWorkingSet, EmptyIUpGivesNoIndex) {
  State s;
  s.gradient = {1.0, 2.0};
  s.label = {1, -1};
  s.bound = {kAtUpper, kAtLower};
  const MaxViolator up = find_max_violator_generic(s.view());
  EXPECT_EQ(up.index, -1);
  EXPECT_EQ(up.gmax, -std::numeric_limits<double>::infinity());
}

TEST(SmoWorkingSet, ScalarSecondChoiceIsTheReferenceSelection) {
  std::mt19937_64 rng(3);
  int compared = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const State s = random_state(1 + static_cast<std::size_t>(trial % 67), trial % 2 == 0, rng);
    const MaxViolator up = find_max_violator_generic(s.view());
    if (up.index < 0) continue;
    const SecondChoice got = find_second_choice_generic(s.view(), up, s.q.data(), s.qd.data());
    const SecondChoice want = reference_second(s, up);
    ASSERT_EQ(got.index, want.index) << "trial " << trial;
    ASSERT_EQ(got.gmax2, want.gmax2) << "trial " << trial;
    ++compared;
  }
  EXPECT_GT(compared, 3000);
}

/// The vector paths (four or eight lanes).
enum class Lanes { kScalar, kAvx2, kAvx512 };

#ifdef IMUPOSE_AVX2_DISPATCH
MaxViolator max_violator_on(Lanes lanes, const SmoVariables& v) {
  return lanes == Lanes::kAvx512 ? find_max_violator_avx512(v)
         : lanes == Lanes::kAvx2 ? find_max_violator_avx2(v)
                                 : find_max_violator_generic(v);
}

SecondChoice second_choice_on(Lanes lanes, const SmoVariables& v, const MaxViolator& up, const double* q,
                              const double* qd) {
  return lanes == Lanes::kAvx512 ? find_second_choice_avx512(v, up, q, qd)
         : lanes == Lanes::kAvx2 ? find_second_choice_avx2(v, up, q, qd)
                                 : find_second_choice_generic(v, up, q, qd);
}
#endif

// Lengths 0..130 cover every length mod 4 and mod 8 and the scalar tails.
void expect_same_pair_as_the_scalar_search(Lanes lanes) {
#ifdef IMUPOSE_AVX2_DISPATCH
  std::mt19937_64 rng(5);
  int pairs = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const State s = random_state(static_cast<std::size_t>(trial % 131), trial % 3 != 0, rng);
    const MaxViolator scalar_up = find_max_violator_generic(s.view());
    const MaxViolator vector_up = max_violator_on(lanes, s.view());
    ASSERT_EQ(vector_up.index, scalar_up.index) << "trial " << trial;
    ASSERT_TRUE(bitwise_equal(vector_up.gmax, scalar_up.gmax)) << "trial " << trial;
    if (scalar_up.index < 0) continue;
    const SecondChoice scalar = find_second_choice_generic(s.view(), scalar_up, s.q.data(), s.qd.data());
    const SecondChoice vector = second_choice_on(lanes, s.view(), vector_up, s.q.data(), s.qd.data());
    ASSERT_EQ(vector.index, scalar.index) << "trial " << trial;
    ASSERT_EQ(vector.gmax2, scalar.gmax2) << "trial " << trial;  // as values: ±0 may differ, sums do not
    if (scalar.index >= 0) ++pairs;
  }
  EXPECT_GT(pairs, 10000);
#else
  ASSERT_EQ(lanes, Lanes::kScalar);
#endif
}

TEST(SmoWorkingSet, Avx2SelectsTheSamePairAsTheScalarSearch) {
  SKIP_WITHOUT_AVX2();
  expect_same_pair_as_the_scalar_search(Lanes::kAvx2);
}

TEST(SmoWorkingSet, Avx512SelectsTheSamePairAsTheScalarSearch) {
  SKIP_WITHOUT_AVX512();
  expect_same_pair_as_the_scalar_search(Lanes::kAvx512);
}

/// G_t + (Q_it Δα_i + Q_jt Δα_j) written out, entry by entry.
std::vector<double> reference_step(const State& s, const std::vector<double>& q_j, double di, double dj) {
  std::vector<double> g = s.gradient;
  for (std::size_t t = 0; t < g.size(); ++t) g[t] = g[t] + (s.q[t] * di + q_j[t] * dj);
  return g;
}

void expect_fused_step_matches(Lanes lanes) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  int found = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    State s = random_state(static_cast<std::size_t>(trial % 67), trial % 4 == 0, rng);  // every length mod 8
    std::vector<double> q_j;
    for (std::size_t t = 0; t < s.gradient.size(); ++t) q_j.push_back(u(rng));
    // Steps of the kind SMO takes (opposite signs for a same-class pair) and awkward ones.
    const double di = trial % 5 == 0 ? 0.0 : u(rng);
    const double dj = trial % 7 == 0 ? -di : u(rng) * 1e-3;
    const std::vector<double> want_g = reference_step(s, q_j, di, dj);
    State want = s;
    want.gradient = want_g;
    const MaxViolator want_up = find_max_violator_generic(want.view());
    const GradientStep step{s.q.data(), q_j.data(), di, dj};
#ifdef IMUPOSE_AVX2_DISPATCH
    const MaxViolator got =
        lanes == Lanes::kAvx512 ? update_gradient_find_max_violator_avx512(s.gradient.data(), s.view(), step)
        : lanes == Lanes::kAvx2
            ? update_gradient_find_max_violator_avx2(s.gradient.data(), s.view(), step)
            : update_gradient_find_max_violator_generic(s.gradient.data(), s.view(), step);
#else
    ASSERT_EQ(lanes, Lanes::kScalar);
    const MaxViolator got = update_gradient_find_max_violator_generic(s.gradient.data(), s.view(), step);
#endif
    for (std::size_t t = 0; t < want_g.size(); ++t)
      ASSERT_TRUE(bitwise_equal(s.gradient[t], want_g[t])) << "trial " << trial << " t " << t;
    ASSERT_EQ(got.index, want_up.index) << "trial " << trial;
    ASSERT_TRUE(bitwise_equal(got.gmax, want_up.gmax)) << "trial " << trial;
    if (got.index >= 0) ++found;
  }
  EXPECT_GT(found, 3000);
}

TEST(SmoWorkingSet, ScalarFusedStepIsTheUpdateThenTheSearch) {
  expect_fused_step_matches(Lanes::kScalar);
}

TEST(SmoWorkingSet, Avx2FusedStepIsTheUpdateThenTheSearch) {
  SKIP_WITHOUT_AVX2();
  expect_fused_step_matches(Lanes::kAvx2);
}

TEST(SmoWorkingSet, Avx512FusedStepIsTheUpdateThenTheSearch) {
  SKIP_WITHOUT_AVX512();
  expect_fused_step_matches(Lanes::kAvx512);
}

}  // namespace
}  // namespace imupose::detail
