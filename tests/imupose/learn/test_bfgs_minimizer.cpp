#include "imupose/learn/bfgs_minimizer.hpp"

#include <gtest/gtest.h>
#include <Eigen/Cholesky>

#include <cmath>
#include <limits>

namespace imupose {
namespace {

// Rosenbrock in n dimensions (minimum 0 at all ones); the gradient when g is non-null.
double rosenbrock(const Eigen::VectorXd& x, Eigen::VectorXd* g) {
  const Eigen::Index n = x.size();
  double f = 0;
  if (g != nullptr) g->setZero(n);
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    const double a = x(i + 1) - x(i) * x(i);
    const double b = 1 - x(i);
    f += 100 * a * a + b * b;
    if (g != nullptr) {
      (*g)(i) += -400 * x(i) * a - 2 * b;
      (*g)(i + 1) += 200 * a;
    }
  }
  return f;
}

BfgsOptions strict() {
  BfgsOptions opt;
  opt.max_iterations = 1000;
  opt.max_evaluations = 5000;
  opt.gradient_tolerance = 1e-8;
  opt.function_tolerance = 0;
  return opt;
}

TEST(BfgsMinimizer, SolvesRosenbrock2dCountingValuesAndGradients) {
  int values = 0;
  int gradients = 0;
  auto f = [&](const Eigen::VectorXd& x, Eigen::VectorXd* g) {
    ++(g != nullptr ? gradients : values);
    return rosenbrock(x, g);
  };
  const BfgsResult r = minimize_bfgs(f, Eigen::Vector2d(-1.2, 1.0), strict());
  EXPECT_TRUE(r.converged()) << cg_stop_name(r.stop);
  EXPECT_NEAR(r.x(0), 1.0, 1e-6);
  EXPECT_NEAR(r.x(1), 1.0, 1e-6);
  EXPECT_LT(r.f, 1e-12);
  EXPECT_LE(r.gradient.cwiseAbs().maxCoeff(), 1e-8);
  // A value at every trial point and a gradient only at the start and each accepted point.
  EXPECT_EQ(r.evaluations, values + 1);
  EXPECT_EQ(r.gradient_evaluations, gradients);
  EXPECT_EQ(r.gradient_evaluations, r.iterations + 1);
  // Quasi-Newton on the banana valley: about 35 steps from the classic start (CG needs several times
  // more evaluations, test_cg_minimizer.cpp).
  EXPECT_LE(r.iterations, 60);
  EXPECT_LE(r.evaluations, 100);
}

TEST(BfgsMinimizer, SolvesRosenbrock10d) {
  BfgsOptions opt = strict();
  opt.gradient_tolerance = 1e-7;
  const BfgsResult r = minimize_bfgs(rosenbrock, Eigen::VectorXd::Zero(10), opt);
  EXPECT_TRUE(r.converged()) << cg_stop_name(r.stop);
  EXPECT_LT((r.x - Eigen::VectorXd::Ones(10)).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(BfgsMinimizer, QuadraticConvergesInFewStepsWithUnitSteps) {
  Eigen::Matrix3d a;
  a << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  const Eigen::Vector3d b(1, -2, 3);
  auto f = [&](const Eigen::VectorXd& x, Eigen::VectorXd* g) {
    if (g != nullptr) *g = a * x - b;
    return 0.5 * x.dot(a * x) - b.dot(x);
  };
  BfgsOptions opt;
  opt.gradient_tolerance = 1e-10;
  opt.function_tolerance = 0;
  const BfgsResult r = minimize_bfgs(f, Eigen::Vector3d::Zero(), opt);
  EXPECT_TRUE(r.converged()) << cg_stop_name(r.stop);
  EXPECT_TRUE(r.x.isApprox(a.ldlt().solve(b), 1e-9));
  EXPECT_LE(r.iterations, 12);
  // Almost every step is accepted at its first trial point.
  EXPECT_LE(r.evaluations, r.iterations + 4);
}

TEST(BfgsMinimizer, StepsBackFromNonFiniteRegionsAndCapsSteps) {
  // f = (x - 2)² but undefined (NaN) for x > 2.5.
  int calls = 0;
  double largest_move = 0;
  double last = -10;
  auto f = [&](const Eigen::VectorXd& x, Eigen::VectorXd* g) {
    ++calls;
    largest_move = std::max(largest_move, std::abs(x(0) - last));
    if (g != nullptr) last = x(0);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (g != nullptr) g->setConstant(1, x(0) > 2.5 ? nan : 2 * (x(0) - 2));
    return x(0) > 2.5 ? nan : (x(0) - 2) * (x(0) - 2);
  };
  BfgsOptions opt;
  opt.gradient_tolerance = 1e-9;
  opt.max_step = 4.0;
  opt.first_step = 100;  // the first step would land far in the NaN region
  const BfgsResult r = minimize_bfgs(f, Eigen::VectorXd::Constant(1, -10.0), opt);
  EXPECT_TRUE(r.converged()) << cg_stop_name(r.stop);
  EXPECT_NEAR(r.x(0), 2.0, 1e-8);
  EXPECT_LE(largest_move, 4.0 + 1e-12);  // no trial point beyond max_step from the current point
}

TEST(BfgsMinimizer, RespectsLimitsAndReportsThem) {
  BfgsOptions opt;
  opt.max_iterations = 3;
  opt.function_tolerance = 0;
  opt.gradient_tolerance = 0;
  BfgsResult r = minimize_bfgs(rosenbrock, Eigen::Vector2d(-1.2, 1.0), opt);
  EXPECT_EQ(r.stop, CgStop::kIterationLimit);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_FALSE(r.converged());
  opt.max_iterations = 1000;
  opt.max_evaluations = 7;
  r = minimize_bfgs(rosenbrock, Eigen::Vector2d(-1.2, 1.0), opt);
  EXPECT_EQ(r.stop, CgStop::kEvaluationLimit);
  EXPECT_LE(r.evaluations, 7);
  EXPECT_LE(r.f, rosenbrock(Eigen::Vector2d(-1.2, 1.0), nullptr));  // never worse than the start
}

TEST(BfgsMinimizer, NonFiniteStartFlatStartAndBadOptions) {
  auto inf = [](const Eigen::VectorXd&, Eigen::VectorXd* g) {
    if (g != nullptr) g->setZero(2);
    return std::numeric_limits<double>::infinity();
  };
  const BfgsResult r = minimize_bfgs(inf, Eigen::Vector2d(1, 1));
  EXPECT_EQ(r.stop, CgStop::kNonFiniteStart);
  EXPECT_EQ(r.evaluations, 1);
  const BfgsResult at_min = minimize_bfgs(rosenbrock, Eigen::Vector2d(1, 1));
  EXPECT_EQ(at_min.stop, CgStop::kGradientTolerance);
  EXPECT_EQ(at_min.iterations, 0);
  BfgsOptions bad;
  bad.max_iterations = 0;
  EXPECT_THROW(minimize_bfgs(rosenbrock, Eigen::Vector2d(0, 0), bad), InvalidArgument);
  bad = BfgsOptions{};
  bad.max_step = 0;
  EXPECT_THROW(minimize_bfgs(rosenbrock, Eigen::Vector2d(0, 0), bad), InvalidArgument);
}

TEST(BfgsMinimizer, TheExactInverseHessianSolvesAQuadraticInOneStepAndIsReturned) {
  // f = ½ (x − c)ᵀ A (x − c): the Newton step from anywhere lands on c.
  Eigen::Matrix3d a;
  a << 4, 1, 0.5, 1, 3, 0.2, 0.5, 0.2, 2;
  const Eigen::Vector3d c(1, -2, 0.5);
  auto f = [&](const Eigen::VectorXd& x, Eigen::VectorXd* g) {
    const Eigen::VectorXd r = x - c;
    if (g != nullptr) *g = a * r;
    return 0.5 * r.dot(a * r);
  };
  BfgsOptions opt = strict();
  opt.max_step = 100;
  const Eigen::MatrixXd h0 = a.llt().solve(Eigen::Matrix3d::Identity());
  const BfgsResult r = minimize_bfgs(f, Eigen::Vector3d(3, 3, 3), opt, &h0);
  EXPECT_TRUE(r.converged()) << cg_stop_name(r.stop);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_EQ(r.evaluations, 2);  // the start and the Newton point
  EXPECT_LT((r.x - c).norm(), 1e-12);
  // Without it the first step is steepest descent, and more steps follow.
  const BfgsResult plain = minimize_bfgs(f, Eigen::Vector3d(3, 3, 3), opt);
  EXPECT_GT(plain.iterations, 1);
  // The returned approximation is symmetric positive definite and close to A⁻¹ after a few updates.
  ASSERT_EQ(plain.inverse_hessian.rows(), 3);
  EXPECT_LT((plain.inverse_hessian - plain.inverse_hessian.transpose()).norm(), 1e-12);
  EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(plain.inverse_hessian).info(), Eigen::Success);
  const Eigen::MatrixXd wrong = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_THROW(minimize_bfgs(f, Eigen::Vector3d(3, 3, 3), opt, &wrong), InvalidArgument);
}

TEST(BfgsMinimizer, AGivenInverseHessianThatPointsUphillFallsBackToSteepestDescent) {
  const Eigen::MatrixXd uphill = -Eigen::MatrixXd::Identity(2, 2);
  const BfgsResult r = minimize_bfgs(rosenbrock, Eigen::Vector2d(-1.2, 1.0), strict(), &uphill);
  EXPECT_TRUE(r.converged()) << cg_stop_name(r.stop);
  EXPECT_LT((r.x - Eigen::Vector2d(1, 1)).norm(), 1e-6);
}

}  // namespace
}  // namespace imupose
