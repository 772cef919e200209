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

#include <gtest/gtest.h>

#include <cmath>

#include "support/gp_reference_data.hpp"

namespace imupose {
namespace {

using testing::GpReference;
using testing::load_gp_reference;

double rel_err(double a, double b) {
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

struct Data {
  Eigen::MatrixXd x, y;
};

// Smooth functions of the inputs plus noise.
Data smooth_data(int m, int d, int dd, double noise, unsigned seed) {
  std::srand(seed);
  Data out;
  out.x = Eigen::MatrixXd::Random(m, d) * 2.0;
  const Eigen::MatrixXd w = Eigen::MatrixXd::Random(d, dd);
  out.y = (out.x * w).array().sin().matrix() + noise * Eigen::MatrixXd::Random(m, dd);
  return out;
}

GpTrainOptions no_bound() {
  GpTrainOptions o;
  o.min_gamma = 0;
  o.min_gamma_fraction = 0;
  return o;
}

class GpVsSklearn : public ::testing::TestWithParam<std::string> {};

TEST_P(GpVsSklearn, MeanAndVarianceAtFixedTheta) {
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

TEST_P(GpVsSklearn, OptimisedNllIsNoWorseThanSklearn) {
  const GpReference ref = load_gp_reference(GetParam());
  GpTrainOptions opt = no_bound();
  opt.kernel = ref.kind == "ard" ? KernelKind::kArd : KernelKind::kIsotropic;
  opt.restarts = 3;
  // The same constraint as scikit-learn's noise_level >= 1e-8 (γ >= 1e-4): two problems have their
  // optimum there (γ → 0 interpolates), which CG approaches only slowly, so give it a long budget.
  opt.min_gamma = 1e-4;
  opt.relative_gradient_tolerance = 0;
  opt.cg.gradient_tolerance = 1e-6;
  opt.cg.function_tolerance = 0;
  opt.cg.max_iterations = 3000;
  opt.cg.max_evaluations = 10000;
  const GpTrainResult r = train_gp("ref", ref.x(), ref.y(), opt);
  const double sk = ref.scalar("nll_opt");
  EXPECT_LE(r.report.nll, sk + 1e-6 * ref.m) << "ours " << r.report.nll << " sklearn " << sk;
  EXPECT_LE(r.report.nll, r.report.initial_nll);
  // The report's NLL is the likelihood of the returned model.
  GpLikelihood lik(r.model.x_train, ref.y().rowwise() - r.model.y_mean.transpose(), opt.kernel);
  EXPECT_NEAR(lik.evaluate(r.model.params, nullptr, r.model.jitter), r.report.nll,
              1e-9 * std::abs(sk) + 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Problems, GpVsSklearn, ::testing::ValuesIn(testing::gp_reference_names()));

TEST(GpRegression, FitReportIsFilledIn) {
  const Data dat = smooth_data(60, 3, 4, 0.05, 7);
  const GpTrainResult r = train_gp("walk", dat.x, dat.y);
  const GpTrainReport& rep = r.report;
  EXPECT_EQ(rep.activity, "walk");
  EXPECT_EQ(r.model.activity, "walk");
  EXPECT_GT(rep.iterations, 0);
  EXPECT_GE(rep.evaluations, rep.iterations);
  EXPECT_TRUE(rep.converged) << rep.stop_reason;
  EXPECT_LT(rep.nll, rep.initial_nll);
  EXPECT_LT(rep.gradient_norm, 1e-3);
  EXPECT_GT(rep.seconds, 0.0);
  EXPECT_EQ(rep.jitter, 0.0);
  EXPECT_EQ(rep.params.to_vector(), r.model.params.to_vector());
  EXPECT_TRUE(r.model.input_standardizer.enabled);
  EXPECT_EQ(r.model.num_train(), 60);
  EXPECT_EQ(r.model.input_dim(), 3);
  EXPECT_EQ(r.model.output_dim(), 4);
  EXPECT_NO_THROW(r.model.validate());
  // The fit recovers roughly the injected noise level (uniform(-0.05, 0.05): sd 0.029).
  EXPECT_GT(r.model.params.gamma(), 0.01);
  EXPECT_LT(r.model.params.gamma(), 0.08);
}

TEST(GpRegression, NoiseFreeInterpolation) {
  const Data dat = smooth_data(40, 2, 3, 0.0, 3);
  const SeKernelParams p = SeKernelParams::isotropic(1.0, 0.8, 1e-5);
  const GpModel m = make_gp_model("a", dat.x, dat.y, p, Standardizer::fit(dat.x));
  const Eigen::MatrixXd mean = predict_mean(m, dat.x);
  EXPECT_LT((mean - dat.y).cwiseAbs().maxCoeff(), 1e-6);
  // The latent variance vanishes at the training inputs.
  EXPECT_LT(predict_variance(m, dat.x, VarianceKind::kLatent).maxCoeff(), 1e-8);
}

TEST(GpRegression, VarianceIsNonNegativeAndTendsToThePriorFarFromData) {
  const Data dat = smooth_data(50, 3, 2, 0.05, 11);
  const GpTrainResult r = train_gp("a", dat.x, dat.y);
  const GpModel& m = r.model;
  const double a2 = std::exp(2 * m.params.log_alpha);
  const double g2 = std::exp(2 * m.params.log_gamma);
  Eigen::MatrixXd probe = Eigen::MatrixXd::Random(200, 3) * 3.0;
  const Eigen::VectorXd v = predict_variance(m, probe);
  const Eigen::VectorXd vl = predict_variance(m, probe, VarianceKind::kLatent);
  EXPECT_GE(vl.minCoeff(), 0.0);
  EXPECT_GE(v.minCoeff(), g2 * (1 - 1e-12));
  EXPECT_LE(v.maxCoeff(), (a2 + g2) * (1 + 1e-12));
  EXPECT_TRUE((v - vl).isApprox(Eigen::VectorXd::Constant(200, g2), 1e-12));
  const Eigen::MatrixXd far = Eigen::MatrixXd::Constant(1, 3, 1e3);
  EXPECT_NEAR(predict_variance(m, far)(0), a2 + g2, 1e-12 * a2);
  EXPECT_NEAR(predict_variance(m, far, VarianceKind::kLatent)(0), a2, 1e-12 * a2);
  // ... and the mean tends to ȳ.
  EXPECT_TRUE(predict_mean(m, far).row(0).transpose().isApprox(m.y_mean, 1e-12));
}

// Far from the data every kernel value underflows and is flushed to exactly 0 (kernel_exp.hpp): the
// prediction is then exactly the prior, single frame and batch alike, with no subnormal on the way.
TEST(GpRegression, FarFromTheDataThePredictionIsExactlyThePrior) {
  const Data dat = smooth_data(50, 3, 2, 0.05, 11);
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
TEST(GpRegression, KernelValuesNeverGoSubnormal) {
  const Data dat = smooth_data(50, 3, 2, 0.05, 11);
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

TEST(GpRegression, SingleFrameMatchesBatchAndIsAllocationFree) {
  const Data dat = smooth_data(80, 4, 6, 0.05, 5);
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

TEST(GpRegression, SingleFrameRejectsWrongSizesWithoutThrowing) {
  const Data dat = smooth_data(20, 2, 3, 0.05, 1);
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

template <typename F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "<no InvalidArgument>";
}

TEST(GpRegression, BadInputsThrowInvalidArgumentNamingTheProblem) {
  const Data dat = smooth_data(10, 2, 2, 0.05, 1);
  Eigen::MatrixXd x = dat.x;
  x(3, 1) = std::nan("");
  EXPECT_NE(message_of([&] { train_gp("a", x, dat.y); }).find("X(3, 1) is NaN or Inf"), std::string::npos);
  Eigen::MatrixXd y = dat.y;
  y(5, 0) = std::numeric_limits<double>::infinity();
  EXPECT_NE(message_of([&] { train_gp("a", dat.x, y); }).find("Y(5, 0)"), std::string::npos);
  EXPECT_NE(message_of([&] { train_gp("a", dat.x, dat.y.topRows(9)); }).find("10 rows but Y has 9"),
            std::string::npos);
  EXPECT_NE(message_of([&] { train_gp("a", dat.x.topRows(1), dat.y.topRows(1)); }).find("at least 2"),
            std::string::npos);
  const GpModel m = train_gp("walk", dat.x, dat.y).model;
  EXPECT_NE(message_of([&] { predict_mean(m, Eigen::MatrixXd::Zero(2, 3)); }).find("expects 2"),
            std::string::npos);
  EXPECT_NE(message_of([&] { predict_frame_mean(m, Eigen::VectorXd::Zero(5)); }).find("'walk'"),
            std::string::npos);
  EXPECT_THROW(predict_variance(m, Eigen::MatrixXd::Constant(1, 2, std::nan(""))), InvalidArgument);
  GpTrainOptions bad;
  bad.min_gamma = -1;
  EXPECT_THROW(train_gp("a", dat.x, dat.y, bad), InvalidArgument);
}

TEST(GpRegression, DuplicatedInputsNeedJitterWhichIsReported) {
  Data dat = smooth_data(10, 2, 2, 0.0, 2);
  Eigen::MatrixXd x(20, 2), y(20, 2);
  x << dat.x, dat.x;  // every input twice
  y << dat.y, dat.y;
  GpTrainOptions opt;
  opt.optimize = false;
  opt.initial = SeKernelParams::isotropic(1.0, 1.0, 1e-12);
  const GpTrainResult r = train_gp("dup", x, y, opt);
  EXPECT_GT(r.report.jitter, 0.0);
  EXPECT_EQ(r.report.jitter, r.model.jitter);
  EXPECT_LE(r.report.jitter, opt.relative_jitter_max * (1.0 + 1e-24) * (1 + 1e-12));
  EXPECT_LT((predict_mean(r.model, dat.x) - dat.y).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_EQ(r.report.stop_reason, "not_optimized");
  // A bound too small to rescue the factorisation is a NumericalError.
  opt.relative_jitter_start = 1e-20;
  opt.relative_jitter_max = 1e-19;
  EXPECT_THROW(train_gp("dup", x, y, opt), NumericalError);
}

TEST(GpRegression, GammaLowerBoundHolds) {
  // Clean, densely sampled smooth data: the ML fit drives γ towards 0.
  Eigen::MatrixXd x(80, 1), y(80, 2);
  for (int i = 0; i < 80; ++i) {
    x(i, 0) = 0.05 * i;
    y(i, 0) = std::sin(x(i, 0));
    y(i, 1) = std::cos(2 * x(i, 0));
  }
  const GpTrainResult free = train_gp("clean", x, y, no_bound());
  GpTrainOptions bounded = no_bound();
  bounded.min_gamma = 0.02;
  const GpTrainResult b = train_gp("clean", x, y, bounded);
  EXPECT_LT(free.model.params.gamma(), 0.005);
  EXPECT_GE(b.model.params.gamma(), 0.02);
  EXPECT_LT(b.model.params.gamma(), 0.03);
  EXPECT_EQ(b.report.gamma_lower_bound, 0.02);
  EXPECT_LE(free.report.nll, b.report.nll);  // the bound can only cost likelihood
  // Relative bound: min_gamma_fraction · RMS target sd.
  GpTrainOptions rel = no_bound();
  rel.min_gamma_fraction = 0.1;
  const GpTrainResult r = train_gp("clean", x, y, rel);
  const double s_y = std::sqrt((y.rowwise() - y.colwise().mean()).array().square().mean());
  EXPECT_DOUBLE_EQ(r.report.gamma_lower_bound, 0.1 * s_y);
  EXPECT_GE(r.model.params.gamma(), 0.1 * s_y);
}

TEST(GpRegression, RestartsAndArd) {
  std::srand(9);
  Eigen::MatrixXd x = Eigen::MatrixXd::Random(70, 3) * 2.0;
  Eigen::MatrixXd y(70, 2);
  y.col(0) = x.col(0).array().sin();
  y.col(1) = (0.5 * x.col(1)).array().cos();  // input 2 is irrelevant
  y += 0.02 * Eigen::MatrixXd::Random(70, 2);
  GpTrainOptions opt;
  opt.kernel = KernelKind::kArd;
  const GpTrainResult one = train_gp("a", x, y, opt);
  opt.restarts = 2;
  const GpTrainResult three = train_gp("a", x, y, opt);
  EXPECT_EQ(three.report.restarts, 2);
  EXPECT_LE(three.report.nll, one.report.nll + 1e-9);
  EXPECT_GT(three.report.evaluations, one.report.evaluations);
  const SeKernelParams& p = three.model.params;
  ASSERT_EQ(p.log_beta.size(), 3);
  EXPECT_GT(p.beta(2), 3 * p.beta(0));
  EXPECT_GT(p.beta(2), 3 * p.beta(1));
  GpTrainOptions iso;
  const GpTrainResult i = train_gp("a", x, y, iso);
  EXPECT_LT(three.report.nll, i.report.nll);  // ARD nests the isotropic kernel
}

TEST(GpRegression, StandardisationCanBeDisabled) {
  const Data dat = smooth_data(30, 2, 2, 0.05, 4);
  GpTrainOptions opt;
  opt.standardize_inputs = false;
  const GpModel m = train_gp("a", dat.x, dat.y, opt).model;
  EXPECT_FALSE(m.input_standardizer.enabled);
  EXPECT_EQ(m.x_train, dat.x);
}

}  // namespace
}  // namespace imupose
