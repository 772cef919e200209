#include "imupose/learn/cg_minimizer.hpp"

#include <gtest/gtest.h>
#include <Eigen/Cholesky>

#include <cmath>
#include <limits>

namespace imupose {
namespace {

// Rosenbrock in n dimensions (minimum 0 at all ones).
double rosenbrock(const Eigen::VectorXd& x, Eigen::VectorXd& g) {
  const Eigen::Index n = x.size();
  double f = 0;
  g.setZero(n);
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    const double a = x(i + 1) - x(i) * x(i);
    const double b = 1 - x(i);
    f += 100 * a * a + b * b;
    g(i) += -400 * x(i) * a - 2 * b;
    g(i + 1) += 200 * a;
  }
  return f;
}

TEST(CgMinimizer, SolvesRosenbrock2d) {
  int calls = 0;
  auto f = [&](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    ++calls;
    return rosenbrock(x, g);
  };
  CgOptions opt;
  opt.max_iterations = 1000;
  opt.max_evaluations = 5000;
  opt.gradient_tolerance = 1e-8;
  opt.function_tolerance = 0;
  const CgResult r = minimize_cg(f, Eigen::Vector2d(-1.2, 1.0), opt);
  EXPECT_TRUE(r.converged()) << cg_stop_name(r.stop);
  EXPECT_NEAR(r.x(0), 1.0, 1e-6);
  EXPECT_NEAR(r.x(1), 1.0, 1e-6);
  EXPECT_LT(r.f, 1e-12);
  EXPECT_EQ(r.evaluations, calls);
  EXPECT_LE(r.gradient_norm(), 1e-8 * 2);
}

TEST(CgMinimizer, SolvesRosenbrock10d) {
  CgOptions opt;
  opt.max_iterations = 5000;
  opt.max_evaluations = 20000;
  opt.gradient_tolerance = 1e-7;
  opt.function_tolerance = 0;
  const CgResult r = minimize_cg(rosenbrock, Eigen::VectorXd::Zero(10), opt);
  EXPECT_TRUE(r.converged()) << cg_stop_name(r.stop);
  EXPECT_LT((r.x - Eigen::VectorXd::Ones(10)).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(CgMinimizer, QuadraticConvergesInFewIterations) {
  Eigen::Matrix3d a;
  a << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  const Eigen::Vector3d b(1, -2, 3);
  auto f = [&](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    g = a * x - b;
    return 0.5 * x.dot(a * x) - b.dot(x);
  };
  CgOptions opt;
  opt.gradient_tolerance = 1e-10;
  const CgResult r = minimize_cg(f, Eigen::Vector3d::Zero(), opt);
  EXPECT_TRUE(r.converged());
  EXPECT_TRUE(r.x.isApprox(a.ldlt().solve(b), 1e-9));
  EXPECT_LE(r.iterations, 12);
}

TEST(CgMinimizer, BacksOffFromNonFiniteRegions) {
  // f = (x - 2)² but undefined (NaN) for x > 2.5: the extrapolation must bisect back.
  auto f = [](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    g.resize(1);
    if (x(0) > 2.5) {
      g(0) = std::numeric_limits<double>::quiet_NaN();
      return std::numeric_limits<double>::quiet_NaN();
    }
    g(0) = 2 * (x(0) - 2);
    return (x(0) - 2) * (x(0) - 2);
  };
  CgOptions opt;
  opt.gradient_tolerance = 1e-9;
  opt.initial_step = 1e3;  // first step lands far in the NaN region
  const CgResult r = minimize_cg(f, Eigen::VectorXd::Constant(1, -10.0), opt);
  EXPECT_TRUE(r.converged()) << cg_stop_name(r.stop);
  EXPECT_NEAR(r.x(0), 2.0, 1e-8);
}

TEST(CgMinimizer, RespectsLimitsAndReportsThem) {
  CgOptions opt;
  opt.max_iterations = 3;
  opt.max_evaluations = 1000;
  opt.function_tolerance = 0;
  opt.gradient_tolerance = 0;
  CgResult r = minimize_cg(rosenbrock, Eigen::Vector2d(-1.2, 1.0), opt);
  EXPECT_EQ(r.stop, CgStop::kIterationLimit);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_FALSE(r.converged());
  opt.max_iterations = 1000;
  opt.max_evaluations = 7;
  r = minimize_cg(rosenbrock, Eigen::Vector2d(-1.2, 1.0), opt);
  EXPECT_EQ(r.stop, CgStop::kEvaluationLimit);
  EXPECT_LE(r.evaluations, 7);
  Eigen::VectorXd g;
  EXPECT_LE(r.f, rosenbrock(Eigen::Vector2d(-1.2, 1.0), g));  // never worse than the start
}

TEST(CgMinimizer, NonFiniteStartAndBadOptions) {
  auto f = [](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    g = x;
    return std::numeric_limits<double>::infinity();
  };
  const CgResult r = minimize_cg(f, Eigen::Vector2d(1, 1));
  EXPECT_EQ(r.stop, CgStop::kNonFiniteStart);
  EXPECT_EQ(r.evaluations, 1);
  CgOptions bad;
  bad.max_iterations = 0;
  EXPECT_THROW(minimize_cg(rosenbrock, Eigen::Vector2d(0, 0), bad), InvalidArgument);
}

}  // namespace
}  // namespace imupose
