// SvmModel: allocation-free prediction, the standardisation before the kernel, far-field decisions,
// normalised Platt probabilities and validation (models are built with train_one_vs_all as fixtures;
// the training itself is tested in test_svm_training.cpp).
#include "support/alloc_counter.hpp"  // first: replaces operator new, enables Eigen's malloc check

#include "imupose/learn/svm_model.hpp"

#include <gtest/gtest.h>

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
