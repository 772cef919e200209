// GpModel prediction (Eq. 4 and 6): mean and variance against scikit-learn at fixed θ, the variance
// against a direct solve, exact priors far from the data, no subnormal kernel values, the allocation-free
// single frame and its checks, the packed mean against the direct one. Models come from
// make_gp_model/train_gp (gp_training.hpp) as fixtures; the fit itself is tested in test_gp_training.cpp.
// Eigen's runtime allocation check: with EIGEN_RUNTIME_NO_MALLOC every Eigen heap allocation calls
// eigen_assert, which we route to a flag so the test can assert that single-frame prediction allocates
// nothing (NDEBUG would otherwise compile eigen_assert away).
#define EIGEN_RUNTIME_NO_MALLOC
namespace {
bool g_eigen_assert_failed = false;
}
#define eigen_assert(x)                                      \
  do {                                                       \
    if (!static_cast<bool>(x)) g_eigen_assert_failed = true; \
  } while (false)

#include "imupose/learn/gp_training.hpp"

#include "imupose/learn/gp_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <string>

#include "imupose/learn/gp_training.hpp"
#include "support/gp_reference_data.hpp"
#include "support/gp_test_support.hpp"

namespace imupose {
namespace {

using testing::GpData;
using testing::GpReference;
using testing::invalid_argument_message;
using testing::load_gp_reference;
using testing::smooth_data;

double rel_err(double a, double b) {
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

class GpModelVsSklearn : public ::testing::TestWithParam<std::string> {};

TEST_P(GpModelVsSklearn, MeanAndVarianceAtFixedTheta) {
  const GpReference ref = load_gp_reference(GetParam());
  const KernelKind kind = ref.kind == "ard" ? KernelKind::kArd : KernelKind::kIsotropic;
  const SeKernelParams p = SeKernelParams::from_vector(kind, ref.vector("theta"));
  const GpModel m = make_gp_model("ref", ref.x(), ref.y(), p, Standardizer::fit(ref.x()));
  EXPECT_EQ(m.jitter, 0.0);
  const Eigen::MatrixXd want_mean = ref.matrix("mean", ref.n, ref.dd);
  const Eigen::VectorXd want_var = ref.vector("var");
  const Eigen::MatrixXd mean = predict_mean(m, ref.x_test());
  const Eigen::VectorXd var = predict_variance(m, ref.x_test());
  GpScratch scratch(m);
  Eigen::VectorXd frame(ref.dd);
  for (int i = 0; i < ref.n; ++i) {
    double v = -1;
    ASSERT_TRUE(predict_frame(m, ref.x_test().row(i).transpose(), frame, scratch, &v));
    EXPECT_LT(rel_err(var(i), want_var(i)), 1e-8) << i << ": " << var(i) << " vs " << want_var(i);
    EXPECT_LT(rel_err(v, want_var(i)), 1e-8);
    for (int j = 0; j < ref.dd; ++j) {
      EXPECT_LT(rel_err(mean(i, j), want_mean(i, j)), 1e-8) << i << "," << j;
      EXPECT_LT(rel_err(frame(j), want_mean(i, j)), 1e-8) << i << "," << j;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Problems, GpModelVsSklearn, ::testing::ValuesIn(testing::gp_reference_names()));

TEST(GpModel, NoiseFreeInterpolation) {
  const GpData dat = smooth_data(40, 2, 3, 0.0, 3);
  const SeKernelParams p = SeKernelParams::isotropic(1.0, 0.8, 1e-5);
  const GpModel m = make_gp_model("a", dat.x, dat.y, p, Standardizer::fit(dat.x));
  const Eigen::MatrixXd mean = predict_mean(m, dat.x);
  EXPECT_LT((mean - dat.y).cwiseAbs().maxCoeff(), 1e-6);
  // The latent variance vanishes at the training inputs.
  EXPECT_LT(predict_variance(m, dat.x, VarianceKind::kLatent).maxCoeff(), 1e-8);
}

// Eq. 4 against an independent computation: k* entry by entry from Eq. 1, K = K_f + (γ² + jitter) I
// built the same way, and k*ᵀK⁻¹k* through a pivoted LU solve (not the stored Cholesky factor L).
// At the training inputs the latent variance is below γ² (one noisy observation alone already bounds
// it by α²γ²/(α²+γ²)), far from them it is the prior α² (latent) or α² + γ² (observation).
TEST(GpModel, VarianceEqualsTheDirectSolveAtAndFarFromTheTrainingInputs) {
  const GpData dat = smooth_data(50, 3, 2, 0.05, 11);
  const GpModel m = train_gp("a", dat.x, dat.y).model;
  const double a2 = std::exp(2 * m.params.log_alpha);
  const double g2 = std::exp(2 * m.params.log_gamma);
  const Eigen::VectorXd w = m.params.inverse_sq_length_scales(3);
  auto covariance = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    double r2 = 0;
    for (Eigen::Index f = 0; f < a.size(); ++f) r2 += w(f) * (a(f) - b(f)) * (a(f) - b(f));
    return a2 * std::exp(-0.5 * r2);
  };
  const Eigen::Index n = m.num_train();
  Eigen::MatrixXd k(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      k(i, j) = covariance(m.x_train.row(i).transpose(), m.x_train.row(j).transpose());
  k.diagonal().array() += g2 + m.jitter;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(k);
  auto direct_latent = [&](const Eigen::VectorXd& raw) {
    const Eigen::VectorXd z = m.input_standardizer.apply(raw.transpose()).transpose();
    Eigen::VectorXd ks(n);
    for (Eigen::Index i = 0; i < n; ++i) ks(i) = covariance(z, m.x_train.row(i).transpose());
    return a2 - ks.dot(lu.solve(ks));
  };

  Eigen::MatrixXd probe(dat.x.rows() + 40, 3);
  probe << dat.x, Eigen::MatrixXd::Random(40, 3) * 3.0;  // the training inputs, then random frames
  const Eigen::VectorXd v = predict_variance(m, probe);
  const Eigen::VectorXd vl = predict_variance(m, probe, VarianceKind::kLatent);
  GpScratch scratch(m);
  Eigen::VectorXd mean(2);
  const double tol = 1e-9 * (a2 + g2);
  for (Eigen::Index i = 0; i < probe.rows(); ++i) {
    SCOPED_TRACE(i);
    const double want = direct_latent(probe.row(i).transpose());
    EXPECT_NEAR(vl(i), want, tol);
    EXPECT_NEAR(v(i), want + g2, tol);
    double frame_var = -1;
    ASSERT_TRUE(predict_frame(m, probe.row(i).transpose(), mean, scratch, &frame_var));
    EXPECT_NEAR(frame_var, want + g2, tol);
    if (i < dat.x.rows()) {
      EXPECT_LT(vl(i), g2);
    }
  }
  // Far from the data k* → 0: the prior variances, and the mean tends to ȳ.
  const Eigen::MatrixXd far = Eigen::MatrixXd::Constant(1, 3, 1e3);
  EXPECT_NEAR(direct_latent(far.row(0).transpose()), a2, 1e-12 * a2);
  EXPECT_NEAR(predict_variance(m, far)(0), a2 + g2, 1e-12 * a2);
  EXPECT_NEAR(predict_variance(m, far, VarianceKind::kLatent)(0), a2, 1e-12 * a2);
  EXPECT_TRUE(predict_mean(m, far).row(0).transpose().isApprox(m.y_mean, 1e-12));
}

// Far from the data every kernel value underflows and is flushed to exactly 0 (kernel_exp.hpp): the
// prediction is then exactly the prior, single frame and batch alike, with no subnormal on the way.
TEST(GpModel, FarFromTheDataThePredictionIsExactlyThePrior) {
  const GpData dat = smooth_data(50, 3, 2, 0.05, 11);
  const GpModel m = train_gp("a", dat.x, dat.y).model;
  const double a2 = std::exp(2 * m.params.log_alpha);
  const double g2 = std::exp(2 * m.params.log_gamma);
  GpScratch scratch(m);
  Eigen::VectorXd out(2);
  double v = 0;
  const Eigen::Vector3d far = Eigen::Vector3d::Constant(1e3);
  ASSERT_TRUE(predict_frame(m, far, out, scratch, &v));
  EXPECT_EQ(out, m.y_mean);
  EXPECT_EQ(v, a2 + g2);
  for (Eigen::Index i = 0; i < scratch.k.size(); ++i) ASSERT_EQ(scratch.k(i), 0.0);
  EXPECT_EQ(predict_mean(m, far.transpose()).row(0).transpose(), m.y_mean);
  EXPECT_EQ(predict_variance(m, far.transpose())(0), a2 + g2);
}

// Along a ray away from the data the kernel values pass through the range where exp() is subnormal:
// each is either its exact value (≥ 1e-300) or 0, never subnormal, and the sweep does cross that range.
TEST(GpModel, KernelValuesNeverGoSubnormal) {
  const GpData dat = smooth_data(50, 3, 2, 0.05, 11);
  const GpModel m = train_gp("a", dat.x, dat.y).model;
  const Eigen::VectorXd w = m.params.inverse_sq_length_scales(3);
  GpScratch scratch(m);
  Eigen::VectorXd out(2);
  int subnormal_in_plain_exp = 0;
  for (double t = 1.0; t < 400.0; t *= 1.02) {
    const Eigen::Vector3d x = Eigen::Vector3d(1.0, -0.5, 0.25) * t;
    ASSERT_TRUE(predict_frame(m, x, out, scratch));
    const Eigen::VectorXd z = m.input_standardizer.apply(x.transpose()).transpose();
    for (Eigen::Index i = 0; i < m.num_train(); ++i) {
      const double r2 = (w.array() * (m.x_train.row(i).transpose() - z).array().square()).sum();
      const double plain = std::exp(2 * m.params.log_alpha - 0.5 * r2);
      if (std::fpclassify(plain) == FP_SUBNORMAL) ++subnormal_in_plain_exp;
      ASSERT_NE(std::fpclassify(scratch.k(i)), FP_SUBNORMAL) << "t " << t << " i " << i;
      if (plain < 1e-300) {
        ASSERT_EQ(scratch.k(i), 0.0) << "t " << t << " i " << i;
      } else {
        ASSERT_NEAR(scratch.k(i), plain, 1e-9 * plain) << "t " << t << " i " << i;
      }
    }
  }
  EXPECT_GT(subnormal_in_plain_exp, 0);
}

TEST(GpModel, SingleFrameMatchesBatchAndIsAllocationFree) {
  const GpData dat = smooth_data(80, 4, 6, 0.05, 5);
  GpTrainOptions opt;
  opt.kernel = KernelKind::kArd;
  const GpModel m = train_gp("a", dat.x, dat.y, opt).model;
  const Eigen::MatrixXd probe = Eigen::MatrixXd::Random(5, 4);
  const Eigen::MatrixXd mean = predict_mean(m, probe);
  const Eigen::VectorXd var = predict_variance(m, probe);
  GpScratch scratch(m);
  Eigen::VectorXd x(4), out(6);
  for (int i = 0; i < 5; ++i) {
    x = probe.row(i).transpose();
    double v = 0;
    g_eigen_assert_failed = false;
    Eigen::internal::set_is_malloc_allowed(false);
    const bool ok = predict_frame(m, x, out, scratch, &v);
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_FALSE(g_eigen_assert_failed) << "predict_frame allocated";
    ASSERT_TRUE(ok);
    EXPECT_TRUE(out.isApprox(mean.row(i).transpose(), 1e-12));
    EXPECT_NEAR(v, var(i), 1e-12 * var(i));
    EXPECT_TRUE(predict_frame_mean(m, x).isApprox(out, 1e-15));
  }
  // The check itself works: an Eigen allocation while forbidden is caught.
  g_eigen_assert_failed = false;
  Eigen::internal::set_is_malloc_allowed(false);
  Eigen::VectorXd fresh(1000);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(g_eigen_assert_failed);
  fresh.setZero();
}

// The scratch's packed expansion of the mean (detail/kernel_expansion.hpp) against the direct path
// (a scratch without it: distances, exp and Eigen's product on the model's own matrices), for training
// sets that are and are not multiples of the expansion's lanes and chunks, isotropic and ARD kernels.
TEST(GpModel, PackedMeanEqualsTheDirectComputation) {
  for (const int m_train : {2, 3, 17, 500, 1001})  // a GP needs two rows; n = 1: test_kernel_expansion
    for (const int d : {1, 5, 12}) {
      SCOPED_TRACE("M " + std::to_string(m_train) + " d " + std::to_string(d));
      const GpData dat = smooth_data(m_train, d, 7, 0.05, static_cast<unsigned>(m_train + d));
      const bool ard = d == 5;
      const SeKernelParams p = ard ? SeKernelParams::ard(1.3, Eigen::VectorXd::LinSpaced(d, 0.5, 2.0), 0.1)
                                   : SeKernelParams::isotropic(1.3, 0.8 * std::sqrt(d), 0.1);
      const GpModel m = make_gp_model("a", dat.x, dat.y, p, Standardizer::fit(dat.x));
      GpScratch packed(m);
      ASSERT_NE(packed.mean_expansion, nullptr);
      GpScratch direct(m);
      direct.mean_expansion.reset();
      const double a2 = std::exp(2 * m.params.log_alpha);
      const double g2 = std::exp(2 * m.params.log_gamma);
      const Eigen::MatrixXd probe = Eigen::MatrixXd::Random(6, d) * 2.5;
      Eigen::VectorXd mean_packed(7);
      Eigen::VectorXd mean_direct(7);
      for (Eigen::Index i = 0; i < probe.rows(); ++i) {
        double var_packed = 0;
        double var_direct = 0;
        ASSERT_TRUE(predict_frame(m, probe.row(i).transpose(), mean_packed, packed, &var_packed));
        ASSERT_TRUE(predict_frame(m, probe.row(i).transpose(), mean_direct, direct, &var_direct));
        // Each output to 1e-12 of Σ_i |w_ij| k_i, the size of its terms.
        const Eigen::VectorXd scale = m.weights.cwiseAbs().transpose() * direct.k.cwiseAbs();
        for (Eigen::Index j = 0; j < 7; ++j)
          EXPECT_NEAR(mean_packed(j), mean_direct(j), 1e-12 * scale(j) + 1e-15 * std::abs(m.y_mean(j)));
        EXPECT_NEAR(var_packed, var_direct, 1e-9 * (a2 + g2));
      }
    }
}

TEST(GpModel, SingleFrameRejectsWrongSizesWithoutThrowing) {
  const GpData dat = smooth_data(20, 2, 3, 0.05, 1);
  const GpModel m = train_gp("a", dat.x, dat.y).model;
  GpScratch scratch(m);
  Eigen::VectorXd out = Eigen::VectorXd::Constant(3, 42.0);
  EXPECT_FALSE(predict_frame(m, Eigen::VectorXd::Zero(3), out, scratch));
  Eigen::VectorXd small(2);
  EXPECT_FALSE(predict_frame(m, Eigen::VectorXd::Zero(2), small, scratch));
  GpScratch empty;
  EXPECT_FALSE(predict_frame(m, Eigen::VectorXd::Zero(2), out, empty));
  EXPECT_FALSE(predict_frame(m, Eigen::Vector2d(0, std::nan("")), out, scratch));
  EXPECT_EQ(out, Eigen::VectorXd::Constant(3, 42.0));  // nothing written
  EXPECT_TRUE(predict_frame(m, Eigen::VectorXd::Zero(2), out, scratch));
}

TEST(GpModel, BadPredictionInputsThrowInvalidArgumentNamingTheProblem) {
  const GpData dat = smooth_data(10, 2, 2, 0.05, 1);
  const GpModel m = train_gp("walk", dat.x, dat.y).model;
  EXPECT_NE(invalid_argument_message([&] { predict_mean(m, Eigen::MatrixXd::Zero(2, 3)); }).find("expects 2"),
            std::string::npos);
  EXPECT_NE(invalid_argument_message([&] { predict_frame_mean(m, Eigen::VectorXd::Zero(5)); }).find("'walk'"),
            std::string::npos);
  EXPECT_THROW(predict_variance(m, Eigen::MatrixXd::Constant(1, 2, std::nan(""))), InvalidArgument);
}

}  // namespace
}  // namespace imupose
