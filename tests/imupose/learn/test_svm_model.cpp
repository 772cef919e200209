// SvmModel: allocation-free prediction, the standardisation before the kernel, far-field decisions,
// normalised Platt probabilities, the packed decision values against the direct ones, and validation (models
// are built with train_one_vs_all as fixtures; the training itself is tested in test_svm_training.cpp).
#include "support/alloc_counter.hpp"  // first: replaces operator new, enables Eigen's malloc check

#include "imupose/learn/svm_model.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "imupose/learn/svm_training.hpp"
#include "support/svm_test_support.hpp"

namespace imupose {
namespace {

SvmModel small_model() {
  return test::small_one_vs_all_model();
}

TEST(SvmModel, PredictionIsAllocationFreeAndMatchesArgmax) {
  const SvmModel m = small_model();
  SvmWorkspace ws = m.workspace();
  Eigen::VectorXd x(3);
  x << 0.3, -0.2, 1.0;
  Eigen::VectorXd out(m.num_classes());
  Eigen::Index cls = -1;
  long allocations = 0;
  {
    test::AllocationScope scope;
    m.decision_values(x, ws, out);
    cls = m.predict(x, ws);
    allocations = scope.allocations();
  }
  EXPECT_EQ(allocations, 0);
  Eigen::Index best = 0;
  for (Eigen::Index k = 1; k < out.size(); ++k)
    if (out(k) > out(best)) best = k;
  EXPECT_EQ(cls, best);
}

// Far from every support vector the RBF values underflow and are flushed to exactly 0
// (detail/kernel_exp.hpp): the decision values are then the biases, bit for bit.
TEST(SvmModel, FarFromTheSupportVectorsTheDecisionIsTheBias) {
  const SvmModel m = small_model();
  SvmWorkspace ws = m.workspace();
  Eigen::VectorXd out(m.num_classes());
  m.decision_values(Eigen::Vector3d::Constant(1e4), ws, out);
  EXPECT_EQ(out, m.bias);
  EXPECT_EQ(ws.kernel, Eigen::VectorXd::Zero(ws.kernel.size()));
}

// The workspace's packed expansion (detail/kernel_expansion.hpp) against the direct path (a workspace
// without it), the kernel row included, for union sizes around the expansion's lanes and chunks.
TEST(SvmModel, PackedDecisionValuesEqualTheDirectComputation) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> n01;
  for (const Eigen::Index s : {1, 3, 17, 500, 1001, 2000})
    for (const Eigen::Index d : {1, 8, 12}) {
      SvmModel m;
      m.class_names = {"a", "b", "c", "d", "e", "f"};
      m.gamma = 1.0 / static_cast<double>(d);
      m.c = 1;
      m.support_vectors = Eigen::MatrixXd::NullaryExpr(s, d, [&] { return n01(rng); });
      m.coefficients = Eigen::MatrixXd::NullaryExpr(s, 6, [&] { return n01(rng); });
      m.bias = Eigen::VectorXd::NullaryExpr(6, [&] { return n01(rng); });
      m.standardizer = Standardizer::fit(m.support_vectors);
      m.validate();
      SvmWorkspace packed = m.workspace();
      ASSERT_NE(packed.expansion, nullptr);
      SvmWorkspace direct = m.workspace();
      direct.expansion.reset();
      for (int t = 0; t < 4; ++t) {
        const Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(d, [&] { return 1.5 * n01(rng); });
        Eigen::VectorXd a(6);
        Eigen::VectorXd b(6);
        m.decision_values(x, packed, a);
        m.decision_values(x, direct, b);
        for (Eigen::Index i = 0; i < s; ++i)
          ASSERT_NEAR(packed.kernel(i), direct.kernel(i), 1e-12 * direct.kernel(i))
              << "S " << s << " d " << d;
        const Eigen::VectorXd scale = m.coefficients.cwiseAbs().transpose() * direct.kernel;
        for (Eigen::Index k = 0; k < 6; ++k)
          ASSERT_NEAR(a(k), b(k), 1e-12 * scale(k) + 1e-15 * std::abs(m.bias(k))) << "S " << s << " d " << d;
      }
    }
}

TEST(SvmModel, StandardizerIsAppliedBeforeTheKernel) {
  SvmModel m = small_model();
  SvmWorkspace ws = m.workspace();
  Eigen::VectorXd z(3);
  z << 0.1, 0.5, -0.4;
  Eigen::VectorXd ref(m.num_classes());
  m.decision_values(z, ws, ref);
  m.standardizer.enabled = true;
  m.standardizer.mean = Eigen::Vector3d(1, 2, 3);
  m.standardizer.scale = Eigen::Vector3d(2, 0.5, 4);
  const Eigen::VectorXd x = z.cwiseProduct(m.standardizer.scale) + m.standardizer.mean;
  Eigen::VectorXd out(m.num_classes());
  m.decision_values(x, ws, out);
  EXPECT_LT((out - ref).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SvmModel, ProbabilitiesAreNormalised) {
  SvmModel m = small_model();
  m.platt_a = Eigen::VectorXd::Constant(4, -1.5);
  m.platt_b = Eigen::VectorXd::LinSpaced(4, -0.2, 0.2);
  Eigen::VectorXd dec(4);
  dec << 1.2, -0.5, -1.1, 0.1;
  Eigen::VectorXd p(4);
  m.probabilities(dec, p);
  EXPECT_NEAR(p.sum(), 1.0, 1e-15);
  EXPECT_EQ(SvmModel::argmax(p), 0);
  EXPECT_TRUE((p.array() > 0).all());
}

TEST(SvmModel, ValidateNamesTheProblem) {
  SvmModel m = small_model();
  EXPECT_NO_THROW(m.validate());
  SvmModel bad = m;
  bad.bias.resize(3);
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad = m;
  bad.coefficients(0, 0) = std::nan("");
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad = m;
  bad.class_names.resize(1);
  EXPECT_THROW(bad.validate(), InvalidArgument);
}

}  // namespace
}  // namespace imupose
