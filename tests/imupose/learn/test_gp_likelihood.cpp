#include "imupose/core/angles.hpp"
#include "imupose/learn/gp_likelihood.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "imupose/core/standardizer.hpp"
#include "support/gp_reference_data.hpp"

namespace imupose {
namespace {

using testing::GpReference;
using testing::load_gp_reference;

Eigen::MatrixXd centred(const Eigen::MatrixXd& y) {
  return y.rowwise() - y.colwise().mean();
}

double rel_err(double a, double b) {
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

// Relative error of a gradient component; components near zero are compared to the gradient's scale.
double grad_err(const Eigen::VectorXd& a, const Eigen::VectorXd& b, Eigen::Index i) {
  return std::abs(a(i) - b(i)) / std::max(std::abs(b(i)), 1e-3 * b.cwiseAbs().maxCoeff());
}

Eigen::VectorXd central_difference(GpLikelihood& lik, const SeKernelParams& p, double jitter = 0.0) {
  const Eigen::VectorXd v = p.to_vector();
  Eigen::VectorXd g(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double h = 1e-5;
    Eigen::VectorXd a = v, b = v;
    a(i) += h;
    b(i) -= h;
    g(i) = (lik.evaluate(SeKernelParams::from_vector(p.kind, a), nullptr, jitter) -
            lik.evaluate(SeKernelParams::from_vector(p.kind, b), nullptr, jitter)) /
           (2 * h);
  }
  return g;
}

TEST(GpLikelihood, GradientMatchesCentralDifferencesIsotropic) {
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(30, 3);
  const Eigen::MatrixXd y =
      (x * Eigen::MatrixXd::Random(3, 4)).array().sin().matrix() + 0.05 * Eigen::MatrixXd::Random(30, 4);
  GpLikelihood lik(x, centred(y), KernelKind::kIsotropic);
  for (const auto& p : {SeKernelParams::isotropic(1.0, 0.8, 0.1), SeKernelParams::isotropic(0.4, 2.5, 0.3),
                        SeKernelParams::isotropic(2.0, 0.3, 0.05)}) {
    Eigen::VectorXd g;
    lik.evaluate(p, &g);
    const Eigen::VectorXd fd = central_difference(lik, p);
    for (Eigen::Index i = 0; i < g.size(); ++i)
      EXPECT_LT(grad_err(g, fd, i), 1e-6) << i << ": " << g(i) << " vs " << fd(i);
  }
}

TEST(GpLikelihood, GradientMatchesCentralDifferencesArdWithJitter) {
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(25, 4);
  const Eigen::MatrixXd y = (x * Eigen::MatrixXd::Random(4, 3)).array().cos().matrix();
  GpLikelihood lik(x, centred(y), KernelKind::kArd);
  const SeKernelParams p = SeKernelParams::ard(1.2, Eigen::Vector4d(0.5, 1.0, 2.0, 4.0), 0.07);
  Eigen::VectorXd g;
  const double f = lik.evaluate(p, &g, 1e-6);
  EXPECT_TRUE(std::isfinite(f));
  const Eigen::VectorXd fd = central_difference(lik, p, 1e-6);
  ASSERT_EQ(g.size(), 6);
  for (Eigen::Index i = 0; i < g.size(); ++i)
    EXPECT_LT(grad_err(g, fd, i), 1e-6) << i << ": " << g(i) << " vs " << fd(i);
}

TEST(GpLikelihood, MatchesTheClosedFormForOneOutput) {
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(12, 2);
  const Eigen::MatrixXd y = Eigen::MatrixXd::Random(12, 1);
  const SeKernelParams p = SeKernelParams::isotropic(0.9, 0.6, 0.2);
  const Eigen::MatrixXd k = se_kernel_matrix(p, x);
  const double want = 0.5 * (y.transpose() * k.inverse() * y)(0, 0) + 0.5 * std::log(k.determinant()) +
                      6.0 * std::log(2 * imupose::kPi);
  GpLikelihood lik(x, y, KernelKind::kIsotropic);
  EXPECT_NEAR(lik.evaluate(p, nullptr), want, 1e-10 * std::abs(want));
  // Two identical outputs: every term doubles, including (D/2)·log|K| (the paper prints ½·log|K|).
  Eigen::MatrixXd y2(12, 2);
  y2 << y, y;
  GpLikelihood lik2(x, y2, KernelKind::kIsotropic);
  EXPECT_NEAR(lik2.evaluate(p, nullptr), 2 * want, 1e-10 * std::abs(want));
}

TEST(GpLikelihood, NotPositiveDefiniteGivesInfinity) {
  const Eigen::MatrixXd x = Eigen::MatrixXd::Zero(10, 2);  // ten identical inputs: K = α²·11ᵀ + γ²I
  const Eigen::MatrixXd y = Eigen::MatrixXd::Random(10, 2);
  GpLikelihood lik(x, y, KernelKind::kIsotropic);
  Eigen::VectorXd g;
  EXPECT_EQ(lik.evaluate(SeKernelParams::isotropic(1.0, 1.0, 1e-30), &g),
            std::numeric_limits<double>::infinity());
  EXPECT_FALSE(g.allFinite());
  EXPECT_TRUE(std::isfinite(lik.evaluate(SeKernelParams::isotropic(1.0, 1.0, 1e-30), nullptr, 1e-6)));
}

TEST(GpLikelihood, RejectsMismatchedInputs) {
  EXPECT_THROW(GpLikelihood(Eigen::MatrixXd::Zero(3, 2), Eigen::MatrixXd::Zero(4, 1), KernelKind::kIsotropic),
               InvalidArgument);
  GpLikelihood lik(Eigen::MatrixXd::Random(3, 2), Eigen::MatrixXd::Zero(3, 1), KernelKind::kIsotropic);
  EXPECT_THROW(lik.evaluate(SeKernelParams::ard(1, Eigen::Vector2d(1, 1), 1), nullptr), InvalidArgument);
}

class GpLikelihoodVsSklearn : public ::testing::TestWithParam<std::string> {};

TEST_P(GpLikelihoodVsSklearn, NllAndGradientAtFixedTheta) {
  const GpReference ref = load_gp_reference(GetParam());
  const Standardizer s = Standardizer::fit(ref.x());
  for (int k = 0; k < ref.d; ++k) {
    EXPECT_LT(rel_err(s.mean(k), ref.vector("x_mean")(k)), 1e-12);
    EXPECT_LT(rel_err(s.scale(k), ref.vector("x_scale")(k)), 1e-12);
  }
  const KernelKind kind = ref.kind == "ard" ? KernelKind::kArd : KernelKind::kIsotropic;
  GpLikelihood lik(s.apply(ref.x()), centred(ref.y()), kind);
  const SeKernelParams p = SeKernelParams::from_vector(kind, ref.vector("theta"));
  Eigen::VectorXd g;
  const double nll = lik.evaluate(p, &g);
  EXPECT_LT(rel_err(nll, ref.scalar("nll")), 1e-8) << nll << " vs " << ref.scalar("nll");
  const Eigen::VectorXd want = ref.vector("grad");
  ASSERT_EQ(g.size(), want.size());
  for (Eigen::Index i = 0; i < g.size(); ++i)
    EXPECT_LT(grad_err(g, want, i), 1e-8) << "component " << i << ": " << g(i) << " vs " << want(i);
}

INSTANTIATE_TEST_SUITE_P(Problems, GpLikelihoodVsSklearn, ::testing::ValuesIn(testing::gp_reference_names()));

}  // namespace
}  // namespace imupose
