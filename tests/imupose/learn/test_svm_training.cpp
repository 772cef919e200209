// Training the one-vs-all SvmModel: the shared support-vector union reproduces every binary machine,
// decision values agree with libsvm, Platt scaling, and classes without frames.
#include "imupose/learn/svm_training.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "support/svm_test_support.hpp"

namespace imupose {
namespace {

using test::make_clusters;
using test::one_vs_all;

std::vector<std::string> names(int n) {
  return test::numbered_names("class", n);
}

TEST(SvmModel, UnionStorageReproducesEveryBinaryMachine) {
  const auto data = make_clusters(4, 50, 3, 1.2, 21);
  OneVsAllOptions o;
  o.c = 10;
  o.gamma = 0.5;
  OneVsAllReport rep;
  const SvmModel m = train_one_vs_all(data.x, data.label, names(4), o, &rep);
  ASSERT_EQ(rep.machines.size(), 4U);
  Eigen::Index max_sv = 0;
  Eigen::Index sum_sv = 0;
  for (const auto& r : rep.machines) {
    max_sv = std::max(max_sv, r.support_vectors);
    sum_sv += r.support_vectors;
  }
  EXPECT_EQ(m.num_support_vectors(), rep.union_support_vectors);
  EXPECT_GE(m.num_support_vectors(), max_sv);
  EXPECT_LT(m.num_support_vectors(), sum_sv);  // overlapping machines share vectors
  for (Eigen::Index k = 0; k < 4; ++k) {
    SCOPED_TRACE(k);
    // Column k is alpha*y of machine k: its nonzeros are machine k's support vectors, y'alpha = 0.
    EXPECT_EQ((m.coefficients.col(k).array() != 0).count(),
              rep.machines[static_cast<std::size_t>(k)].support_vectors);
    EXPECT_NEAR(m.coefficients.col(k).sum(), 0.0, 1e-9);
    // Same machine trained alone gives the same decision values.
    const Eigen::VectorXi y = one_vs_all(data.label, static_cast<int>(k));
    SmoOptions so;
    so.c = o.c;
    so.gamma = o.gamma;
    const SmoResult r = train_csvc(data.x, y, so);
    EXPECT_EQ(r.b, m.bias(k));
    SvmWorkspace ws = m.workspace();
    for (Eigen::Index t = 0; t < data.x.rows(); t += 7) {
      const double f = test::binary_decision(data.x, y, r.alpha, r.b, o.gamma, data.x.row(t));
      m.decision_values(data.x.row(t).transpose(), ws, ws.decision);
      EXPECT_NEAR(ws.decision(k), f, 1e-10);
    }
  }
}

class OneVsAllVsLibsvm : public ::testing::TestWithParam<const char*> {};

TEST_P(OneVsAllVsLibsvm, DecisionValuesAgreeWithLibsvm) {
  test::LibsvmReference ref;
  const std::string missing = test::load_libsvm_case(GetParam(), ref);
  ASSERT_TRUE(missing.empty()) << "cannot read " << missing;
  OneVsAllOptions o;
  o.c = ref.c;
  o.gamma = ref.gamma;
  o.epsilon = ref.epsilon;
  o.threads = 2;
  const SvmModel m = train_one_vs_all(ref.train_x, ref.train_label, names(ref.classes), o);
  SvmWorkspace ws = m.workspace();
  std::vector<int> agree(static_cast<std::size_t>(ref.classes), 0);
  int same_class = 0;
  double max_diff = 0;
  for (Eigen::Index t = 0; t < ref.test_x.rows(); ++t) {
    m.decision_values(ref.test_x.row(t).transpose(), ws, ws.decision);
    Eigen::VectorXd libsvm_dec(ref.classes);
    for (int k = 0; k < ref.classes; ++k) {
      const double d = ref.decision[static_cast<std::size_t>(k)](t);
      libsvm_dec(k) = d;
      if ((ws.decision(k) >= 0) == (d >= 0)) ++agree[static_cast<std::size_t>(k)];
      max_diff = std::max(max_diff, std::abs(ws.decision(k) - d));
    }
    if (SvmModel::argmax(ws.decision) == SvmModel::argmax(libsvm_dec)) ++same_class;
  }
  for (int k = 0; k < ref.classes; ++k)
    EXPECT_GE(agree[static_cast<std::size_t>(k)], 0.995 * static_cast<double>(ref.test_x.rows()))
        << "class " << k;
  EXPECT_GE(same_class, 0.995 * static_cast<double>(ref.test_x.rows()));
  // Both solutions are epsilon-optimal; decision values stay within a few epsilon * C.
  EXPECT_LT(max_diff, 0.05) << "largest |f - f_libsvm| on the test set";
}

INSTANTIATE_TEST_SUITE_P(Reference, OneVsAllVsLibsvm,
                         ::testing::Values("clusters3_c1_g05", "clusters4_c10_g02", "clusters6_c100_g1"));

TEST(PlattScaling, RecoversAKnownSigmoid) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uf(-3, 3);
  std::uniform_real_distribution<double> u01(0, 1);
  const double a = -2.0;
  const double b = 0.5;
  const int n = 20000;
  Eigen::VectorXd f(n);
  Eigen::VectorXi y(n);
  for (int i = 0; i < n; ++i) {
    f(i) = uf(rng);
    y(i) = u01(rng) < SvmModel::sigmoid(a * f(i) + b) ? 1 : -1;
  }
  const PlattSigmoid s = fit_platt(f, y);
  EXPECT_TRUE(s.converged);
  EXPECT_NEAR(s.a, a, 0.1);
  EXPECT_NEAR(s.b, b, 0.1);
  EXPECT_THROW(fit_platt(f.head(3), y.head(2)), InvalidArgument);
}

TEST(PlattScaling, SeparableDataStaysFinite) {
  Eigen::VectorXd f(6);
  f << -3, -2, -1, 1, 2, 3;
  Eigen::VectorXi y(6);
  y << -1, -1, -1, 1, 1, 1;
  const PlattSigmoid s = fit_platt(f, y);
  EXPECT_TRUE(std::isfinite(s.a) && std::isfinite(s.b));
  EXPECT_LT(s.a, 0);  // larger decision value -> higher probability of the positive class
  // Regularised targets (N+ + 1)/(N+ + 2) keep the probabilities away from exactly 0 and 1.
  EXPECT_LT(SvmModel::sigmoid(s.a * 3 + s.b), 1.0);
}

TEST(OneVsAll, AbsentClassGetsAConstantMachine) {
  const auto data = make_clusters(3, 30, 2, 1.0, 4);
  OneVsAllOptions o;
  const SvmModel m = train_one_vs_all(data.x, data.label, names(4), o);  // class3 has no frames
  EXPECT_EQ(m.bias(3), -1.0);
  EXPECT_TRUE((m.coefficients.col(3).array() == 0).all());
  Eigen::VectorXi bad = data.label;
  bad(0) = 9;
  EXPECT_THROW(train_one_vs_all(data.x, bad, names(4), o), InvalidArgument);
}

}  // namespace
}  // namespace imupose
