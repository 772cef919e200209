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

// The straightforward dense formulas (Eq. 5 and R&W Eq. 5.9 with K⁻¹ from Eigen's LU inverse, every
// derivative matrix formed in full): what the blocked implementation must reproduce.
double dense_reference(const Eigen::MatrixXd& x, const Eigen::MatrixXd& yc, const SeKernelParams& p,
                       Eigen::VectorXd& grad) {
  const Eigen::Index m = x.rows();
  const double dd = static_cast<double>(yc.cols());
  const Eigen::MatrixXd k = se_kernel_matrix(p, x);
  const Eigen::MatrixXd k_inv = k.inverse();
  const Eigen::MatrixXd a = k_inv * yc;
  const Eigen::MatrixXd w = dd * k_inv - a * a.transpose();
  const Eigen::MatrixXd kf = k - std::exp(2 * p.log_gamma) * Eigen::MatrixXd::Identity(m, m);
  grad.resize(p.num_params());
  grad(0) = 0.5 * (w.array() * (2 * kf).array()).sum();
  const Eigen::VectorXd iw = p.inverse_sq_length_scales(x.cols());
  for (Eigen::Index b = 0; b < p.log_beta.size(); ++b) {
    Eigen::MatrixXd dk(m, m);
    for (Eigen::Index j = 0; j < m; ++j)
      for (Eigen::Index i = 0; i < m; ++i) {
        const double r2 = p.kind == KernelKind::kArd ? iw(b) * std::pow(x(i, b) - x(j, b), 2)
                                                     : iw(0) * (x.row(i) - x.row(j)).squaredNorm();
        dk(i, j) = kf(i, j) * r2;
      }
    grad(1 + b) = 0.5 * (w.array() * dk.array()).sum();
  }
  grad(p.num_params() - 1) = std::exp(2 * p.log_gamma) * w.trace();
  return 0.5 * (yc.array() * a.array()).sum() +
         0.5 * dd * std::log(k.llt().matrixL().determinant() * k.llt().matrixL().determinant()) +
         0.5 * static_cast<double>(m) * dd * std::log(2 * kPi);
}

// Several blocks of the blocked kernels (block size 64) with a partial last one, both kernels, several θ.
TEST(GpLikelihood, MatchesTheDenseFormulasAcrossBlocks) {
  std::srand(21);
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(150, 3) * 1.5;
  const Eigen::MatrixXd y = centred((x * Eigen::MatrixXd::Random(3, 5)).array().sin().matrix() +
                                    0.05 * Eigen::MatrixXd::Random(150, 5));
  const SeKernelParams cases[] = {SeKernelParams::isotropic(1.0, 0.8, 0.1),
                                  SeKernelParams::isotropic(0.4, 2.5, 0.3),
                                  SeKernelParams::isotropic(2.0, 0.3, 0.05),
                                  SeKernelParams::ard(1.2, Eigen::Vector3d(0.5, 1.0, 2.0), 0.07),
                                  SeKernelParams::ard(0.3, Eigen::Vector3d(3.0, 0.7, 1.5), 0.2)};
  for (const auto& p : cases) {
    GpLikelihood lik(x, y, p.kind, 2);
    Eigen::VectorXd g, want_g;
    const double f = lik.evaluate(p, &g);
    const double want = dense_reference(x, y, p, want_g);
    EXPECT_LT(rel_err(f, want), 1e-10) << f << " vs " << want;
    ASSERT_EQ(g.size(), want_g.size());
    for (Eigen::Index i = 0; i < g.size(); ++i)
      EXPECT_LT(grad_err(g, want_g, i), 1e-8) << i << ": " << g(i) << " vs " << want_g(i);
    const Eigen::VectorXd fd = central_difference(lik, p);
    for (Eigen::Index i = 0; i < g.size(); ++i)
      EXPECT_LT(grad_err(g, fd, i), 1e-6) << i << ": " << g(i) << " vs " << fd(i);
  }
}

TEST(GpLikelihood, BitwiseTheSameForAnyThreadCountAndAfterAValueAtTheSameTheta) {
  std::srand(23);
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(333, 4);
  const Eigen::MatrixXd y = centred(Eigen::MatrixXd::Random(333, 7));
  for (const auto& p : {SeKernelParams::isotropic(0.7, 1.3, 0.2),
                        SeKernelParams::ard(0.7, Eigen::Vector4d(1.0, 2.0, 0.5, 1.5), 0.2)}) {
    GpLikelihood one(x, y, p.kind, 1), two(x, y, p.kind, 2), three(x, y, p.kind, 3);
    EXPECT_EQ(two.threads(), 2U);
    Eigen::VectorXd g1, g2, g3, g_after_value;
    const double f1 = one.evaluate(p, &g1);
    const double f2 = two.evaluate(p, &g2);
    const double f3 = three.evaluate(p, &g3);
    EXPECT_EQ(f1, f2);
    EXPECT_EQ(f1, f3);
    EXPECT_EQ(g1, g2);
    EXPECT_EQ(g1, g3);
    // Value first, then the gradient from the kept factor; then another θ and back.
    EXPECT_EQ(one.evaluate(SeKernelParams::from_vector(p.kind, p.to_vector().array() + 0.1), nullptr),
              one.evaluate(SeKernelParams::from_vector(p.kind, p.to_vector().array() + 0.1), nullptr));
    EXPECT_EQ(one.evaluate(p, nullptr), f1);
    EXPECT_EQ(one.evaluate(p, &g_after_value), f1);
    EXPECT_EQ(g_after_value, g1);
    // A different jitter is a different K.
    EXPECT_NE(one.evaluate(p, nullptr, 1e-3), f1);
  }
}

TEST(GpLikelihood, ASecondGradientAtTheSameThetaIsTheFirstAndTheModelComesFromTheFactor) {
  std::srand(29);
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(140, 3);
  const Eigen::MatrixXd y = centred(Eigen::MatrixXd::Random(140, 4));
  const SeKernelParams p = SeKernelParams::isotropic(0.8, 1.1, 0.15);
  const SeKernelParams q = SeKernelParams::isotropic(0.8, 1.1, 0.16);
  GpLikelihood lik(x, y, p.kind, 2);
  Eigen::VectorXd g1, g2, gq;
  const double f = lik.evaluate(p, &g1);
  EXPECT_EQ(lik.evaluate(p, &g2), f);
  EXPECT_EQ(g1, g2);
  lik.evaluate(q, &gq);  // another θ: its own gradient, not the kept one
  EXPECT_NE(gq, g1);
  // The model's factor and weights at p: L with K = LLᵀ (strict upper part zero), K⁻¹Yc.
  Eigen::MatrixXd l, w;
  ASSERT_TRUE(lik.factor_and_weights(p, 0.0, l, w));
  Eigen::MatrixXd k = se_kernel_matrix(p, x);
  EXPECT_LT((l * l.transpose() - k).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(Eigen::MatrixXd(l.triangularView<Eigen::StrictlyUpper>()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT((k * w - y).cwiseAbs().maxCoeff(), 1e-9);
  // The same after a gradient at p (then K⁻¹Yc is the gradient's A).
  lik.evaluate(p, &g2);
  Eigen::MatrixXd l2, w2;
  ASSERT_TRUE(lik.factor_and_weights(p, 0.0, l2, w2));
  EXPECT_EQ(l2, l);
  EXPECT_LT((w2 - w).cwiseAbs().maxCoeff(), 1e-12);
  // Not positive definite: no model.
  GpLikelihood flat(Eigen::MatrixXd::Zero(10, 2), Eigen::MatrixXd::Random(10, 2), KernelKind::kIsotropic);
  EXPECT_FALSE(flat.factor_and_weights(SeKernelParams::isotropic(1.0, 1.0, 1e-30), 0.0, l, w));
}

TEST(GpLikelihood, NotPositiveDefiniteGivesInfinity) {
  const Eigen::MatrixXd x = Eigen::MatrixXd::Zero(10, 2);  // ten identical inputs: K = α²·11ᵀ + γ²I
  const Eigen::MatrixXd y = Eigen::MatrixXd::Random(10, 2);
  GpLikelihood lik(x, y, KernelKind::kIsotropic);
  Eigen::VectorXd g;
  EXPECT_EQ(lik.evaluate(SeKernelParams::isotropic(1.0, 1.0, 1e-30), &g),
            std::numeric_limits<double>::infinity());
  EXPECT_FALSE(g.allFinite());
  EXPECT_EQ(lik.evaluate(SeKernelParams::isotropic(1.0, 1.0, 1e-30), nullptr),
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(lik.evaluate(SeKernelParams::isotropic(1.0, 1.0, 1e-30), &g),
            std::numeric_limits<double>::infinity());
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
