// HmmFilter: hand-computed forward steps, robustness to isolated errors, and a faster switch than the
// Eq. 7 window.
#include "support/alloc_counter.hpp"  // first: replaces operator new, enables Eigen's malloc check

#include "imupose/learn/hmm_filter.hpp"

#include <gtest/gtest.h>

#include "imupose/learn/activity_window.hpp"

namespace imupose {
namespace {

TEST(HmmFilter, ForwardStepsMatchHandComputation) {
  HmmFilter f(2, 0.9, 1e-6);
  EXPECT_EQ(f.argmax(), -1);
  f.update(Eigen::Vector2d(0.8, 0.2));  // uniform prior -> alpha = emission
  EXPECT_NEAR(f.weights()(0), 0.8, 1e-15);
  // prior = (0.9*0.8 + 0.1*0.2, 0.9*0.2 + 0.1*0.8) = (0.74, 0.26); times (0.3, 0.7) -> (0.222, 0.182)
  f.update(Eigen::Vector2d(0.3, 0.7));
  EXPECT_NEAR(f.weights()(0), 0.222 / 0.404, 1e-15);
  EXPECT_NEAR(f.weights()(1), 0.182 / 0.404, 1e-15);
  EXPECT_EQ(f.argmax(), 0);
  EXPECT_EQ(f.frames(), 2U);
  f.reset();
  EXPECT_EQ(f.argmax(), -1);
  EXPECT_EQ(f.weights()(1), 0.5);
}

TEST(HmmFilter, ExplicitStickyMatrixEqualsTheStructuredForm) {
  const int n = 4;
  const double stay = 0.95;
  Eigen::MatrixXd a = Eigen::MatrixXd::Constant(n, n, (1 - stay) / (n - 1));
  a.diagonal().setConstant(stay);
  HmmFilter sticky(n, stay);
  HmmFilter full(a);
  const Eigen::Vector4d p[] = {{0.7, 0.1, 0.1, 0.1}, {0.2, 0.5, 0.2, 0.1}, {0.05, 0.05, 0.1, 0.8}};
  for (int t = 0; t < 30; ++t) {
    sticky.update(p[t % 3]);
    full.update(p[t % 3]);
    ASSERT_LT((sticky.weights() - full.weights()).cwiseAbs().maxCoeff(), 1e-14);
  }
  Eigen::MatrixXd bad = a;
  bad(0, 0) = 0.5;
  EXPECT_THROW(HmmFilter{bad}, InvalidArgument);
  EXPECT_THROW(HmmFilter(3, 1.0), InvalidArgument);
  EXPECT_THROW(HmmFilter(3, 0.9, 0.0), InvalidArgument);
}

TEST(HmmFilter, IgnoresAnIsolatedMisclassification) {
  HmmFilter f(3, 0.98);
  const Eigen::Vector3d walk(0.7, 0.2, 0.1);
  const Eigen::Vector3d glitch(0.1, 0.8, 0.1);
  for (int t = 0; t < 50; ++t) f.update(walk);
  f.update(glitch);
  EXPECT_EQ(f.argmax(), 0);
  f.update(walk);
  EXPECT_GT(f.weights()(0), 0.9);
}

TEST(HmmFilter, FollowsASwitchFasterThanTheWindow) {
  const int n = 6;
  Eigen::VectorXd a = Eigen::VectorXd::Constant(n, 0.04);
  a(0) = 0.8;
  Eigen::VectorXd b = Eigen::VectorXd::Constant(n, 0.04);
  b(3) = 0.8;
  HmmFilter hmm(n, 0.98);
  ActivityWindow window(n, WindowSettings{});  // w = 15
  for (int t = 0; t < 200; ++t) {
    hmm.update(a);
    window.update(0);
  }
  int hmm_lag = -1;
  int window_lag = -1;
  for (int t = 0; t < 30; ++t) {
    hmm.update(b);
    window.update(3);
    if (hmm_lag < 0 && hmm.argmax() == 3) hmm_lag = t;
    if (window_lag < 0 && window.argmax() == 3) window_lag = t;
  }
  EXPECT_EQ(window_lag, 7);
  ASSERT_GE(hmm_lag, 0);
  // Steady state before the switch: alpha(3) ~ off-diagonal mass; each 0.8/0.04 frame multiplies the
  // odds by 20, the stickiness divides by ~ (0.98 / (0.02/5)) = 245: two frames suffice.
  EXPECT_LE(hmm_lag, 2);
  EXPECT_LT(hmm_lag, window_lag);
}

TEST(HmmFilter, HardEmissionWithoutProbabilities) {
  HmmFilter f(3, 0.9, 1e-3);
  f.update_class(2, 0.9);
  EXPECT_NEAR(f.weights()(2), 0.9, 1e-12);
  EXPECT_NEAR(f.weights()(0), 0.05, 1e-12);
  const Eigen::VectorXd before = f.weights();
  f.update_class(-1, 0.9);  // no evidence: only the transition acts
  EXPECT_NEAR(f.weights()(2), 0.9 * before(2) + 0.05 * (1 - before(2)), 1e-12);
}

TEST(HmmFilter, UpdatesAreAllocationFree) {
  HmmFilter f(6, 0.97);
  Eigen::MatrixXd a = Eigen::MatrixXd::Constant(6, 6, 0.2 / 5);
  a.diagonal().setConstant(0.8);
  HmmFilter g(a);
  const Eigen::VectorXd p = Eigen::VectorXd::LinSpaced(6, 0.1, 0.6) / 2.1;
  long allocations = 0;
  {
    test::AllocationScope scope;
    for (int t = 0; t < 100; ++t) {
      f.update(p);
      g.update(p);
      f.update_class(t % 6, 0.8);
    }
    allocations = scope.allocations();
  }
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace imupose
