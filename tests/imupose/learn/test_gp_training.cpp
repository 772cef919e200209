// train_gp (Eq. 5): the optimised likelihood against scikit-learn's, the fit report, jitter for a
// singular K, the γ lower bound, restarts and ARD, and input checks.
#include "imupose/learn/gp_training.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <tuple>

#include "support/gp_reference_data.hpp"
#include "support/gp_test_support.hpp"

namespace imupose {
namespace {

using testing::GpData;
using testing::GpReference;
using testing::invalid_argument_message;
using testing::load_gp_reference;
using testing::smooth_data;

GpTrainOptions no_bound() {
  GpTrainOptions o;
  o.min_gamma = 0;
  o.min_gamma_fraction = 0;
  return o;
}

class GpTrainingVsSklearn : public ::testing::TestWithParam<std::tuple<std::string, GpOptimizer>> {};

TEST_P(GpTrainingVsSklearn, OptimisedNllIsNoWorseThanSklearn) {
  const GpReference ref = load_gp_reference(std::get<0>(GetParam()));
  GpTrainOptions opt = no_bound();
  opt.optimizer = std::get<1>(GetParam());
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
  opt.bfgs.gradient_tolerance = 1e-6;
  opt.bfgs.function_tolerance = 0;
  opt.bfgs.max_iterations = 3000;
  opt.bfgs.max_evaluations = 10000;
  const GpTrainResult r = train_gp("ref", ref.x(), ref.y(), opt);
  EXPECT_EQ(r.report.optimizer, gp_optimizer_name(opt.optimizer));
  const double sk = ref.scalar("nll_opt");
  EXPECT_LE(r.report.nll, sk + 1e-6 * ref.m) << "ours " << r.report.nll << " sklearn " << sk;
  EXPECT_LE(r.report.nll, r.report.initial_nll);
  // The report's NLL is the likelihood of the returned model.
  GpLikelihood lik(r.model.x_train, ref.y().rowwise() - r.model.y_mean.transpose(), opt.kernel);
  EXPECT_NEAR(lik.evaluate(r.model.params, nullptr, r.model.jitter), r.report.nll,
              1e-9 * std::abs(sk) + 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Problems, GpTrainingVsSklearn,
                         ::testing::Combine(::testing::ValuesIn(testing::gp_reference_names()),
                                            ::testing::Values(GpOptimizer::kBfgs, GpOptimizer::kCg)),
                         [](const auto& param_info) {
                           return std::get<0>(param_info.param) + "_" +
                                  gp_optimizer_name(std::get<1>(param_info.param));
                         });

TEST(GpTraining, BfgsReachesCgsOptimumWithFewerEvaluations) {
  const GpData dat = smooth_data(200, 4, 6, 0.05, 31);
  GpTrainOptions cg;
  cg.optimizer = GpOptimizer::kCg;
  const GpTrainResult c = train_gp("a", dat.x, dat.y, cg);
  const GpTrainResult b = train_gp("a", dat.x, dat.y);  // BFGS is the default
  EXPECT_EQ(b.report.optimizer, "bfgs");
  EXPECT_EQ(c.report.optimizer, "cg");
  EXPECT_TRUE(b.report.converged) << b.report.stop_reason;
  EXPECT_TRUE(c.report.converged) << c.report.stop_reason;
  EXPECT_EQ(c.report.gradient_evaluations, c.report.evaluations);  // CG: a gradient with every value
  EXPECT_LE(b.report.gradient_evaluations, b.report.evaluations);
  EXPECT_LT(b.report.evaluations, c.report.evaluations);
  // Both stop within the gradient tolerance 1e-6·M·D of the same optimum.
  EXPECT_NEAR(b.report.nll, c.report.nll, 1e-6 * 200 * 6);
  EXPECT_LT((b.report.params.to_vector() - c.report.params.to_vector()).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(GpTraining, FitsAreDeterministicAndIndependentOfTheThreadCount) {
  const GpData dat = smooth_data(260, 5, 8, 0.05, 37);  // five blocks of the dense kernels
  for (const GpOptimizer o : {GpOptimizer::kBfgs, GpOptimizer::kCg}) {
    GpTrainOptions opt;
    opt.optimizer = o;
    opt.threads = 2;
    const GpTrainResult a = train_gp("a", dat.x, dat.y, opt);
    const GpTrainResult b = train_gp("a", dat.x, dat.y, opt);
    opt.threads = 1;
    const GpTrainResult one = train_gp("a", dat.x, dat.y, opt);
    EXPECT_EQ(a.report.params.to_vector(), b.report.params.to_vector()) << gp_optimizer_name(o);
    EXPECT_EQ(a.report.params.to_vector(), one.report.params.to_vector()) << gp_optimizer_name(o);
    EXPECT_EQ(a.report.nll, one.report.nll);
    EXPECT_EQ(a.report.evaluations, one.report.evaluations);
    EXPECT_EQ(a.model.weights, one.model.weights);
  }
}

TEST(GpTraining, WarmStartReachesTheSameOptimumWithFewerFullEvaluations) {
  const GpData dat = smooth_data(400, 4, 6, 0.05, 41);
  GpTrainOptions cold;
  cold.warm_start_rows = 0;
  const GpTrainResult c = train_gp("a", dat.x, dat.y, cold);
  const GpTrainResult w = train_gp("a", dat.x, dat.y);  // default: warm start on 100 rows (M/4)
  EXPECT_EQ(c.report.warm_start_rows, 0);
  EXPECT_EQ(c.report.warm_start_evaluations, 0);
  EXPECT_EQ(w.report.warm_start_rows, 100);
  EXPECT_GT(w.report.warm_start_evaluations, 0);
  EXPECT_TRUE(c.report.converged) << c.report.stop_reason;
  EXPECT_TRUE(w.report.converged) << w.report.stop_reason;
  EXPECT_LT(w.report.evaluations, c.report.evaluations);
  EXPECT_LT(w.report.gradient_evaluations, c.report.gradient_evaluations);
  // Both stop within the gradient tolerance (1e-6·M·D) of the same optimum.
  EXPECT_NEAR(w.report.nll, c.report.nll, 1e-6 * 400 * 6);
  EXPECT_LT((w.report.params.to_vector() - c.report.params.to_vector()).cwiseAbs().maxCoeff(), 1e-3);
  // The warm start's θ is where the optimisation began: already close to the optimum.
  EXPECT_LT(w.report.initial_nll - w.report.nll, 0.1 * (c.report.initial_nll - c.report.nll));
  // The model is the one make_gp_model builds at the fitted θ (to rounding: blocked vs Eigen kernels).
  const GpModel ref = make_gp_model("a", dat.x, dat.y, w.report.params, w.model.input_standardizer);
  EXPECT_LT((w.model.weights - ref.weights).cwiseAbs().maxCoeff(), 1e-8 * ref.weights.cwiseAbs().maxCoeff());
  EXPECT_LT((w.model.chol_lower - ref.chol_lower).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(w.model.x_train, ref.x_train);
  EXPECT_EQ(w.model.y_mean, ref.y_mean);
  EXPECT_NO_THROW(w.model.validate());
  // Below kMinWarmStartRows rows of subset (M < 128) there is none.
  const GpData small = smooth_data(120, 4, 6, 0.05, 41);
  EXPECT_EQ(train_gp("a", small.x, small.y).report.warm_start_rows, 0);
  EXPECT_EQ(warm_start_rows(500, 256), 125);
  EXPECT_EQ(warm_start_rows(2000, 256), 256);
  EXPECT_EQ(warm_start_rows(127, 256), 0);
}

TEST(GpTraining, FitReportIsFilledIn) {
  const GpData dat = smooth_data(60, 3, 4, 0.05, 7);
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

TEST(GpTraining, BadInputsThrowInvalidArgumentNamingTheProblem) {
  const GpData dat = smooth_data(10, 2, 2, 0.05, 1);
  Eigen::MatrixXd x = dat.x;
  x(3, 1) = std::nan("");
  EXPECT_NE(invalid_argument_message([&] { train_gp("a", x, dat.y); }).find("X(3, 1) is NaN or Inf"),
            std::string::npos);
  Eigen::MatrixXd y = dat.y;
  y(5, 0) = std::numeric_limits<double>::infinity();
  EXPECT_NE(invalid_argument_message([&] { train_gp("a", dat.x, y); }).find("Y(5, 0)"), std::string::npos);
  EXPECT_NE(
      invalid_argument_message([&] { train_gp("a", dat.x, dat.y.topRows(9)); }).find("10 rows but Y has 9"),
      std::string::npos);
  EXPECT_NE(
      invalid_argument_message([&] { train_gp("a", dat.x.topRows(1), dat.y.topRows(1)); }).find("at least 2"),
      std::string::npos);
  GpTrainOptions bad;
  bad.min_gamma = -1;
  EXPECT_THROW(train_gp("a", dat.x, dat.y, bad), InvalidArgument);
}

TEST(GpTraining, DuplicatedInputsNeedJitterWhichIsReported) {
  GpData dat = smooth_data(10, 2, 2, 0.0, 2);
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

TEST(GpTraining, JitterLadderTerminatesForAnyOptions) {
  GpData dat = smooth_data(10, 2, 2, 0.0, 2);
  Eigen::MatrixXd x(20, 2), y(20, 2);
  x << dat.x, dat.x;
  y << dat.y, dat.y;
  // γ_min = 1e200: α² + γ² overflowed to inf, so an infinite bound was never exceeded by ×10 steps.
  GpTrainOptions huge;
  huge.min_gamma = 1e200;
  try {
    (void)train_gp("dup", x, y, huge);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("is too large (its square overflows)"), std::string::npos)
        << e.what();
  }
  // The same overflow through θ itself: the ladder refuses an infinite bound instead of looping.
  GpTrainOptions huge_alpha;
  huge_alpha.optimize = false;
  huge_alpha.initial = SeKernelParams::isotropic(1e200, 1.0, 1.0);
  try {
    (void)train_gp("dup", x, y, huge_alpha);
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a finite positive number"), std::string::npos) << e.what();
  }
  // A ladder of 600 decades is cut at kMaxJitterSteps attempts.
  GpTrainOptions wide;
  wide.optimize = false;
  wide.initial = SeKernelParams::isotropic(1.0, 1.0, 1e-12);
  wide.relative_jitter_start = 1e-300;
  wide.relative_jitter_max = 1e300;
  try {
    (void)train_gp("dup", x, y, wide);
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(detail::kMaxJitterSteps + 1) + " attempts"),
              std::string::npos)
        << e.what();
  }
  GpTrainOptions inverted;
  inverted.relative_jitter_start = 1e-2;
  inverted.relative_jitter_max = 1e-4;
  EXPECT_THROW(train_gp("dup", x, y, inverted), InvalidArgument);
}

TEST(GpTraining, GammaLowerBoundHolds) {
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

TEST(GpTraining, RestartsAndArd) {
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

TEST(GpTraining, StandardisationCanBeDisabled) {
  const GpData dat = smooth_data(30, 2, 2, 0.05, 4);
  GpTrainOptions opt;
  opt.standardize_inputs = false;
  const GpModel m = train_gp("a", dat.x, dat.y, opt).model;
  EXPECT_FALSE(m.input_standardizer.enabled);
  EXPECT_EQ(m.x_train, dat.x);
}

}  // namespace
}  // namespace imupose
