// SMO solver: analytic cases, KKT conditions within epsilon, determinism, cache and shrinking
// invariance, bad inputs, iteration limit. The libsvm comparison lives in test_svm_training.cpp.
#include "imupose/learn/smo_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "support/svm_test_support.hpp"

namespace imupose {
namespace {

using test::check_kkt;
using test::make_clusters;
using test::one_vs_all;

TEST(SmoSolver, TwoPointsMatchTheClosedForm) {
  // x = -1 (y=-1), x = +1 (y=+1): by symmetry alpha1 = alpha2 = a, b = 0, and the dual
  // f(a) = a^2 (1 - K12) - 2a is minimal at a = 1 / (1 - K12), K12 = exp(-4 gamma).
  Eigen::MatrixXd x(2, 1);
  x << -1, 1;
  Eigen::VectorXi y(2);
  y << -1, 1;
  SmoOptions opt;
  opt.gamma = 0.5;
  opt.c = 100;
  const SmoResult r = train_csvc(x, y, opt);
  const double k12 = std::exp(-4 * opt.gamma);
  const double a = 1 / (1 - k12);
  EXPECT_NEAR(r.alpha(0), a, 1e-12);
  EXPECT_NEAR(r.alpha(1), a, 1e-12);
  EXPECT_NEAR(r.b, 0.0, 1e-12);
  EXPECT_NEAR(r.objective, -a, 1e-12);  // a^2(1-K12) - 2a at the optimum = -a
  EXPECT_EQ(r.support_vectors, 2);
  EXPECT_FALSE(r.hit_iteration_limit);
  // With C below the unconstrained optimum both variables sit at the bound C.
  opt.c = 0.5;
  const SmoResult rc = train_csvc(x, y, opt);
  EXPECT_DOUBLE_EQ(rc.alpha(0), 0.5);
  EXPECT_DOUBLE_EQ(rc.alpha(1), 0.5);
  EXPECT_EQ(rc.bounded_support_vectors, 2);
  EXPECT_NEAR(rc.objective, 0.25 * (1 - k12) - 1.0, 1e-12);
}

struct KktCase {
  double c;
  double gamma;
  double epsilon;
  bool shrinking;
};

class SmoKkt : public ::testing::TestWithParam<KktCase> {};

TEST_P(SmoKkt, SolutionSatisfiesKktWithinEpsilon) {
  const KktCase p = GetParam();
  const auto data = make_clusters(3, 80, 4, 1.2, 7);
  const Eigen::VectorXi y = one_vs_all(data.label, 1);
  SmoOptions opt;
  opt.c = p.c;
  opt.gamma = p.gamma;
  opt.epsilon = p.epsilon;
  opt.shrinking = p.shrinking;
  const SmoResult r = train_csvc(data.x, y, opt);
  ASSERT_FALSE(r.hit_iteration_limit);
  const auto kkt = check_kkt(data.x, y, r.alpha, p.gamma, p.c, p.c);
  // The solver's gradient is exact up to rounding of the incremental updates.
  EXPECT_LT(kkt.violation, p.epsilon + 1e-9) << "C=" << p.c << " gamma=" << p.gamma;
  EXPECT_NEAR(r.final_violation, kkt.violation, 1e-9);
  EXPECT_LT(kkt.equality, 1e-9 * (1 + r.alpha.sum()));
  EXPECT_LE(kkt.bound_excess, 0.0);
  EXPECT_NEAR(r.objective, kkt.objective, 1e-9 * (1 + std::abs(kkt.objective)));
  EXPECT_GT(r.support_vectors, 0);
}

INSTANTIATE_TEST_SUITE_P(Grid, SmoKkt,
                         ::testing::Values(KktCase{1, 0.5, 1e-3, true}, KktCase{1, 0.5, 1e-3, false},
                                           KktCase{100, 2, 1e-3, true}, KktCase{0.05, 0.1, 1e-3, true},
                                           KktCase{10, 0.25, 1e-5, true}, KktCase{1000, 5, 1e-2, false}));

void expect_bit_identical(const SmoResult& a, const SmoResult& b) {
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.b, b.b);
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_EQ(a.final_violation, b.final_violation);
  EXPECT_TRUE((a.alpha.array() == b.alpha.array()).all());
}

TEST(SmoSolver, DeterministicBitIdentical) {
  const auto data = make_clusters(4, 60, 5, 1.0, 3);
  const Eigen::VectorXi y = one_vs_all(data.label, 2);
  SmoOptions opt;
  opt.c = 5;
  opt.gamma = 0.3;
  const SmoResult a = train_csvc(data.x, y, opt);
  expect_bit_identical(a, train_csvc(data.x, y, opt));
}

TEST(SmoSolver, TinyCacheGivesTheSameSolutionAsALargeOne) {
  const auto data = make_clusters(3, 100, 6, 1.3, 11);
  const Eigen::VectorXi y = one_vs_all(data.label, 0);
  SmoOptions opt;
  opt.c = 10;
  opt.gamma = 0.2;
  opt.cache_bytes = 1;  // raised to two rows: nearly every kernel row is recomputed
  const SmoResult tiny = train_csvc(data.x, y, opt);
  opt.cache_bytes = 1U << 30U;
  const SmoResult large = train_csvc(data.x, y, opt);
  // Kernel entries are pure functions of the two samples, so caching cannot change any arithmetic.
  expect_bit_identical(tiny, large);
}

TEST(SmoSolver, SharedKernelTableGivesTheBitIdenticalSolution) {
  // The table covers a superset of the training samples, which are a shuffled subset of it (as a
  // cross-validation fold is): the solver must compute on exactly the doubles it would compute itself.
  const auto data = make_clusters(3, 90, 7, 1.2, 21);
  std::vector<Eigen::Index> rows;
  for (Eigen::Index i = data.x.rows() - 1; i >= 0; i -= 1 + (i % 3 == 0 ? 1 : 0)) rows.push_back(i);
  Eigen::MatrixXd x(static_cast<Eigen::Index>(rows.size()), data.x.cols());
  Eigen::VectorXi label(x.rows());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    x.row(static_cast<Eigen::Index>(r)) = data.x.row(rows[r]);
    label(static_cast<Eigen::Index>(r)) = data.label(rows[r]);
  }
  const Eigen::VectorXi y = one_vs_all(label, 1);
  SmoOptions opt;
  opt.c = 30;
  opt.gamma = 0.4;
  opt.cache_bytes = 1;  // rows are rebuilt (and swapped by shrinking) over and over
  const SmoResult computed = train_csvc(x, y, opt);
  const detail::RbfKernelTable table(data.x, opt.gamma, 2);
  opt.kernel_table = &table;
  opt.kernel_rows = &rows;
  const SmoResult shared = train_csvc(x, y, opt);
  EXPECT_GT(computed.iterations, 50);
  expect_bit_identical(computed, shared);
}

TEST(SmoSolver, RejectsAnInconsistentKernelTable) {
  const auto data = make_clusters(2, 20, 3, 1.0, 8);
  const Eigen::VectorXi y = one_vs_all(data.label, 0);
  const detail::RbfKernelTable table(data.x, 0.5, 1);
  std::vector<Eigen::Index> rows(static_cast<std::size_t>(data.x.rows()));
  for (std::size_t r = 0; r < rows.size(); ++r) rows[r] = static_cast<Eigen::Index>(r);
  SmoOptions opt;
  opt.gamma = 0.5;
  opt.kernel_table = &table;
  EXPECT_THROW(train_csvc(data.x, y, opt), InvalidArgument) << "table without rows";
  opt.kernel_rows = &rows;
  EXPECT_NO_THROW(train_csvc(data.x, y, opt));
  opt.gamma = 0.25;
  EXPECT_THROW(train_csvc(data.x, y, opt), InvalidArgument) << "table of another gamma";
  opt.gamma = 0.5;
  rows.back() = data.x.rows();
  EXPECT_THROW(train_csvc(data.x, y, opt), InvalidArgument) << "row outside the table";
  rows.pop_back();
  EXPECT_THROW(train_csvc(data.x, y, opt), InvalidArgument) << "one row per sample";
}

TEST(SmoSolver, ShrinkingOnAndOffReachTheSameOptimum) {
  const auto data = make_clusters(3, 150, 4, 1.5, 5);
  const Eigen::VectorXi y = one_vs_all(data.label, 2);
  SmoOptions opt;
  opt.c = 20;
  opt.gamma = 0.5;
  opt.epsilon = 1e-5;
  opt.shrinking = true;
  const SmoResult on = train_csvc(data.x, y, opt);
  opt.shrinking = false;
  const SmoResult off = train_csvc(data.x, y, opt);
  // Both stop on the same full-set test; two epsilon-optimal points of a convex dual agree closely.
  EXPECT_NEAR(on.objective, off.objective, 1e-6 * std::abs(off.objective));
  EXPECT_NEAR(on.b, off.b, 1e-3);
  EXPECT_NEAR((on.alpha - off.alpha).cwiseAbs().maxCoeff(), 0.0, 1e-2 * opt.c);
  EXPECT_LT(check_kkt(data.x, y, on.alpha, opt.gamma, opt.c, opt.c).violation, opt.epsilon + 1e-9);
}

TEST(SmoSolver, ClassWeightsScaleTheBoxes) {
  const auto data = make_clusters(2, 60, 3, 2.0, 9);
  const Eigen::VectorXi y = one_vs_all(data.label, 0);
  SmoOptions opt;
  opt.c = 0.5;
  opt.gamma = 1.0;
  opt.positive_weight = 4.0;
  const SmoResult r = train_csvc(data.x, y, opt);
  const auto kkt = check_kkt(data.x, y, r.alpha, opt.gamma, 2.0, 0.5);
  EXPECT_LT(kkt.violation, opt.epsilon + 1e-9);
  EXPECT_LE(kkt.bound_excess, 0.0);
  bool some_positive_above_c = false;
  for (Eigen::Index i = 0; i < y.size(); ++i)
    if (y(i) > 0 && r.alpha(i) > 0.5 + 1e-9) some_positive_above_c = true;
  EXPECT_TRUE(some_positive_above_c) << "heavily overlapping classes must push some alpha past C";
}

TEST(SmoSolver, IterationLimitIsReported) {
  const auto data = make_clusters(3, 100, 4, 1.5, 5);
  const Eigen::VectorXi y = one_vs_all(data.label, 2);
  SmoOptions opt;
  opt.c = 100;
  opt.gamma = 1;
  opt.max_iterations = 5;
  const SmoResult r = train_csvc(data.x, y, opt);
  EXPECT_TRUE(r.hit_iteration_limit);
  EXPECT_EQ(r.iterations, 5);
  EXPECT_GT(r.final_violation, opt.epsilon);
  // Still feasible.
  const auto kkt = check_kkt(data.x, y, r.alpha, opt.gamma, opt.c, opt.c);
  EXPECT_LT(kkt.equality, 1e-9);
  EXPECT_LE(kkt.bound_excess, 0.0);
}

TEST(SmoSolver, RejectsBadInput) {
  Eigen::MatrixXd x(3, 2);
  x << 0, 1, 1, 0, 2, 2;
  Eigen::VectorXi y(3);
  y << 1, -1, 1;
  EXPECT_NO_THROW(train_csvc(x, y));
  Eigen::VectorXi short_y(2);
  short_y << 1, -1;
  EXPECT_THROW(train_csvc(x, short_y), InvalidArgument);
  Eigen::VectorXi one_class = Eigen::VectorXi::Ones(3);
  EXPECT_THROW(train_csvc(x, one_class), InvalidArgument);
  Eigen::VectorXi bad_label = y;
  bad_label(1) = 0;
  EXPECT_THROW(train_csvc(x, bad_label), InvalidArgument);
  Eigen::MatrixXd nan_x = x;
  nan_x(2, 1) = std::nan("");
  EXPECT_THROW(train_csvc(nan_x, y), InvalidArgument);
  Eigen::MatrixXd inf_x = x;
  inf_x(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(train_csvc(inf_x, y), InvalidArgument);
  SmoOptions opt;
  opt.c = 0;
  EXPECT_THROW(train_csvc(x, y, opt), InvalidArgument);
  opt.c = 1;
  opt.gamma = -1;
  EXPECT_THROW(train_csvc(x, y, opt), InvalidArgument);
  EXPECT_THROW(train_csvc(Eigen::MatrixXd(0, 2), Eigen::VectorXi(0)), InvalidArgument);
  try {
    train_csvc(x, one_class);
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("both classes"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace imupose

namespace imupose {
namespace {

class SmoVsLibsvm : public ::testing::TestWithParam<const char*> {};

TEST_P(SmoVsLibsvm, ObjectiveBiasAndDecisionsAgree) {
  test::LibsvmReference ref;
  const std::string missing = test::load_libsvm_case(GetParam(), ref);
  ASSERT_TRUE(missing.empty()) << "cannot read " << missing;
  SmoOptions opt;
  opt.c = ref.c;
  opt.gamma = ref.gamma;
  opt.epsilon = ref.epsilon;
  for (int k = 0; k < ref.classes; ++k) {
    SCOPED_TRACE("one-vs-all class " + std::to_string(k));
    const Eigen::VectorXi y = one_vs_all(ref.train_label, k);
    const SmoResult r = train_csvc(ref.train_x, y, opt);
    ASSERT_FALSE(r.hit_iteration_limit);
    EXPECT_NEAR(r.objective, ref.objective[static_cast<std::size_t>(k)],
                1e-3 * std::abs(ref.objective[static_cast<std::size_t>(k)]));
    EXPECT_NEAR(r.b, ref.b[static_cast<std::size_t>(k)], 1e-2);
    // Support-vector counts of two epsilon-optimal solutions may differ by a few marginal points.
    EXPECT_NEAR(static_cast<double>(r.support_vectors), ref.n_sv[static_cast<std::size_t>(k)],
                0.05 * ref.n_sv[static_cast<std::size_t>(k)] + 2);
    const Eigen::VectorXd& dec_ref = ref.decision[static_cast<std::size_t>(k)];
    int agree = 0;
    for (Eigen::Index t = 0; t < ref.test_x.rows(); ++t) {
      const double f = test::binary_decision(ref.train_x, y, r.alpha, r.b, opt.gamma, ref.test_x.row(t));
      if ((f >= 0) == (dec_ref(t) >= 0)) ++agree;
    }
    EXPECT_GE(agree, 0.995 * static_cast<double>(ref.test_x.rows()));
  }
}

INSTANTIATE_TEST_SUITE_P(Reference, SmoVsLibsvm,
                         ::testing::Values("clusters3_c1_g05", "clusters4_c10_g02", "clusters6_c100_g1"));

}  // namespace
}  // namespace imupose
