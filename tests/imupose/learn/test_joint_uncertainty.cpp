// Per-joint uncertainty (joint_uncertainty.hpp, joint_uncertainty_fit.hpp) and its blend in the
// Estimator: signal scales of outputs with known amplitudes, the block leave-one-out formula against
// an explicit refit at fixed θ, the coverage calibration on Gaussian samples, the low-confidence
// quantile, and the mixture / weighted blends of two activities against hand computation.
#include "support/alloc_counter.hpp"  // first: replaces operator new, enables Eigen's malloc check

#include "imupose/learn/estimator.hpp"
#include "imupose/learn/gp_training.hpp"
#include "imupose/learn/joint_uncertainty_fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace imupose {
namespace {

// 60 frames of a 2-D input, 3 outputs y_j = a_j (sin(x0) + 0.5 x1 + noise) with a = (0.25, 0.5, 1): the
// outputs differ only by their amplitude (small enough that no residual is wrapped).
struct Problem {
  Eigen::MatrixXd x, y;
  std::vector<int> takes;  ///< 4 "takes" of 15 consecutive frames
};

Problem scaled_outputs(double noise = 0.05) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  Problem p;
  p.x.resize(60, 2);
  p.y.resize(60, 3);
  for (Eigen::Index i = 0; i < 60; ++i) {
    p.x(i, 0) = 0.1 * static_cast<double>(i) + 0.05 * n01(rng);
    p.x(i, 1) = std::cos(0.2 * static_cast<double>(i));
    const double f = std::sin(p.x(i, 0)) + 0.5 * p.x(i, 1) + noise * n01(rng);
    p.y.row(i) << 0.25 * f, 0.5 * f, f;
    p.takes.push_back(static_cast<int>(i / 15));
  }
  return p;
}

// The pure ML fit (no lower bound on γ), so that the ML identities hold.
GpModel fit(const std::string& name, const Problem& p) {
  GpTrainOptions o;
  o.min_gamma_fraction = 0.0;
  return train_gp(name, p.x, p.y, o).model;
}

TEST(JointUncertainty, SignalScalesFollowTheOutputAmplitudes) {
  const Problem p = scaled_outputs();
  const GpModel gp = fit("walk", p);
  const Eigen::VectorXd c = output_signal_scales(gp);
  // y_jᵀK⁻¹y_j is quadratic in y_j: amplitudes in the ratios 1 : 2 : 4 give c in the ratios 1 : 4 : 16, σ_j
  // as 1 : 2 : 4.
  EXPECT_NEAR(c(1) / c(0), 4.0, 1e-9);
  EXPECT_NEAR(c(2) / c(0), 16.0, 1e-9);
  // At the ML θ (α and γ both free) a common scale of K cannot lower the NLL: the c_j average to 1.
  EXPECT_NEAR(c.mean(), 1.0, 0.02);
  // Equal to the definition y_jᵀ K⁻¹ y_j / M computed from the data.
  const Eigen::MatrixXd centred = p.y.rowwise() - gp.y_mean.transpose();
  for (Eigen::Index j = 0; j < 3; ++j)
    EXPECT_NEAR(c(j), centred.col(j).dot(gp.weights.col(j)) / 60.0, 1e-9 * c(j));
}

// Rows of group g predicted from the other rows at the same θ, ȳ and jitter: the GP posterior computed
// from scratch with an explicit inverse of the reduced K.
void refit_without(const GpModel& gp, const Problem& p, int g, Eigen::MatrixXd& residual,
                   Eigen::VectorXd& var) {
  const Eigen::MatrixXd z = gp.input_standardizer.apply(p.x);
  Eigen::MatrixXd k = se_cross_covariance(gp.params, z, z);
  k.diagonal().array() += std::exp(2 * gp.params.log_gamma) + gp.jitter;
  std::vector<Eigen::Index> in, out;
  for (Eigen::Index i = 0; i < 60; ++i) (p.takes[static_cast<std::size_t>(i)] == g ? out : in).push_back(i);
  const Eigen::MatrixXd kii = k(in, in), koi = k(out, in), koo = k(out, out);
  const Eigen::MatrixXd yc = p.y.rowwise() - gp.y_mean.transpose();
  const Eigen::MatrixXd kinv = kii.inverse();
  residual = yc(out, Eigen::all) - koi * kinv * yc(in, Eigen::all);
  var = (koo - koi * kinv * koi.transpose()).diagonal();
}

TEST(JointUncertainty, LeaveGroupOutEqualsAnExplicitRefitAtFixedTheta) {
  const Problem p = scaled_outputs();
  const GpModel gp = fit("walk", p);
  const LeaveGroupOut loo = leave_group_out(gp, p.takes);
  EXPECT_EQ(loo.groups, 4);
  for (int g = 0; g < 4; ++g) {
    Eigen::MatrixXd r;
    Eigen::VectorXd v;
    refit_without(gp, p, g, r, v);
    for (Eigen::Index i = 0; i < 15; ++i) {
      const Eigen::Index row = 15 * g + i;
      EXPECT_NEAR(loo.variance(row), v(i), 1e-7 * v(i)) << row;
      for (Eigen::Index j = 0; j < 3; ++j)
        EXPECT_NEAR(loo.residual(row, j), r(i, j), 1e-7) << row << "," << j;
    }
  }
  // A single group: 5 contiguous blocks instead.
  EXPECT_EQ(leave_group_out(gp, std::vector<int>(60, 7)).groups, 5);
  EXPECT_THROW(leave_group_out(gp, std::vector<int>(59, 0)), InvalidArgument);
}

TEST(JointUncertainty, GaussianQuantilesAndCoverageCalibration) {
  EXPECT_NEAR(gaussian_coverage_quantile(0.682689492137), 1.0, 1e-9);
  EXPECT_NEAR(gaussian_coverage_quantile(0.954499736104), 2.0, 1e-9);
  EXPECT_THROW(gaussian_coverage_quantile(1.0), InvalidArgument);
  std::mt19937 rng(11);
  std::normal_distribution<double> n01;
  std::vector<double> unit, wide;
  for (int i = 0; i < 20000; ++i) {
    const double z = n01(rng);
    unit.push_back(z * z);
    wide.push_back(9.0 * z * z);  // σ underestimated 3×: the variance needs a factor 9
  }
  // The grid step of the fit is 1 % in b; 20000 samples put the coverage within about ±0.4 points.
  EXPECT_NEAR(coverage_calibration_factor(unit), 1.0, 0.05);
  EXPECT_NEAR(coverage_calibration_factor(wide), 9.0, 0.45);
  EXPECT_EQ(coverage_calibration_factor({}), 1.0);
}

// The factor as first written: a binary search per calibration level and grid step. The incremental
// counts of coverage_calibration_factor must reproduce it exactly.
double coverage_calibration_factor_by_search(std::vector<double> z2) {
  z2.erase(std::remove_if(z2.begin(), z2.end(), [](double v) { return !std::isfinite(v); }), z2.end());
  if (z2.empty()) return 1.0;
  std::sort(z2.begin(), z2.end());
  const std::vector<double> levels = calibration_levels();
  std::vector<double> q2;
  for (double p : levels) q2.push_back(std::pow(gaussian_coverage_quantile(p), 2));
  auto cost = [&](double log_b) {
    const double b = std::exp(log_b);
    double s = 0.0;
    for (std::size_t k = 0; k < levels.size(); ++k) {
      const auto below = std::lower_bound(z2.begin(), z2.end(), b * q2[k]) - z2.begin();
      const double cov = static_cast<double>(below) / static_cast<double>(z2.size());
      s += (cov - levels[k]) * (cov - levels[k]);
    }
    return s;
  };
  constexpr int kSteps = 3200;
  constexpr double kLo = -18.42, kHi = 18.42;
  double best = cost(kLo);
  int first = 0, last = 0;
  for (int i = 1; i <= kSteps; ++i) {
    const double c = cost(kLo + (kHi - kLo) * i / kSteps);
    if (c < best - 1e-15) {
      best = c;
      first = last = i;
    } else if (c <= best + 1e-15 && last == i - 1) {
      last = i;
    }
  }
  return std::exp(kLo + (kHi - kLo) * 0.5 * (first + last) / kSteps);
}

TEST(JointUncertainty, CoverageCalibrationEqualsTheBinarySearchPerLevel) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  std::uniform_real_distribution<double> spread(-6.0, 6.0);
  for (const std::size_t n : {std::size_t{1}, std::size_t{7}, std::size_t{60}, std::size_t{500}}) {
    for (int trial = 0; trial < 4; ++trial) {
      const double scale = std::exp(spread(rng));  // factors from about 0.0025 to 400
      std::vector<double> z2;
      for (std::size_t i = 0; i < n; ++i) {
        const double z = n01(rng);
        z2.push_back(scale * z * z);
      }
      if (trial == 3) {  // ties, exact zeros and non-finite values, as real residuals can have
        z2.push_back(0.0);
        z2.push_back(z2.front());
        z2.push_back(std::numeric_limits<double>::infinity());
        z2.push_back(std::numeric_limits<double>::quiet_NaN());
      }
      EXPECT_EQ(coverage_calibration_factor(z2), coverage_calibration_factor_by_search(z2))
          << n << " values, trial " << trial;
    }
  }
}

TEST(JointUncertainty, FitGivesPositiveFactorsAndAHighQuantileThreshold) {
  const Problem p = scaled_outputs();
  const std::vector<GpModel> gps{fit("walk", p)};
  const JointUncertainty u = fit_joint_uncertainty(gps, {p.takes});
  u.validate({"walk"}, 3);
  ASSERT_EQ(u.activities.size(), 1U);
  const JointVarianceScale& s = u.activities[0];
  EXPECT_NEAR(s.signal_scale(2) / s.signal_scale(0), 16.0, 1e-9);
  // The standardised residuals z = r_j / sqrt(c_j v) are the same for the three outputs (they differ by
  // their amplitude only), so is the calibration.
  EXPECT_NEAR(s.calibration(1), s.calibration(0), 1e-9 * s.calibration(0));
  EXPECT_NEAR(s.calibration(2), s.calibration(0), 1e-9 * s.calibration(0));
  // The threshold is the 99th percentile of sqrt(mean_j s_j · v_i) over the held-out frames.
  const LeaveGroupOut loo = leave_group_out(gps[0], p.takes);
  std::vector<double> rms;
  for (Eigen::Index i = 0; i < 60; ++i) rms.push_back(std::sqrt(s.factor().mean() * loo.variance(i)));
  std::sort(rms.begin(), rms.end());
  EXPECT_EQ(u.low_confidence_sigma, rms[59]);  // floor(0.99 · 60) = 59
  EXPECT_EQ(u.low_confidence_quantile, 0.99);
  JointUncertaintyOptions plain;
  plain.signal_scale = false;
  plain.calibrate = false;
  const JointUncertainty ones = fit_joint_uncertainty(gps, {p.takes}, plain);
  EXPECT_EQ(ones.activities[0].factor(), Eigen::VectorXd::Ones(3));
}

// Activities are fitted on worker threads: the result must be that of one thread, bit for bit, and
// activity n's factors must be those of gps[n] fitted alone (a mix-up of slots or order would show).
TEST(JointUncertainty, FitIsTheSameForAnyNumberOfThreads) {
  std::vector<GpModel> gps;
  std::vector<std::vector<int>> groups;
  const char* names[] = {"walk", "run", "jump", "wave", "sit"};
  for (int n = 0; n < 5; ++n) {
    Problem p = scaled_outputs(0.02 + 0.04 * n);
    p.y.col(n % 3) *= 1.0 + 0.5 * n;  // different factors per activity
    gps.push_back(fit(names[n], p));
    groups.push_back(p.takes);
  }
  JointUncertaintyOptions one;
  one.threads = 1;
  const JointUncertainty ref = fit_joint_uncertainty(gps, groups, one);
  ASSERT_EQ(ref.activities.size(), 5U);
  std::vector<double> rms;
  for (std::size_t n = 0; n < gps.size(); ++n) {
    const JointUncertainty alone = fit_joint_uncertainty({gps[n]}, {groups[n]}, one);
    EXPECT_EQ(ref.activities[n].activity, names[n]);
    EXPECT_EQ(ref.activities[n].signal_scale, alone.activities[0].signal_scale) << n;
    EXPECT_EQ(ref.activities[n].calibration, alone.activities[0].calibration) << n;
    const LeaveGroupOut loo = leave_group_out(gps[n], groups[n]);
    for (Eigen::Index i = 0; i < loo.variance.size(); ++i)
      rms.push_back(std::sqrt(ref.activities[n].factor().mean() * loo.variance(i)));
  }
  EXPECT_NE(ref.activities[0].calibration, ref.activities[4].calibration);
  std::sort(rms.begin(), rms.end());
  EXPECT_EQ(ref.low_confidence_sigma, rms[static_cast<std::size_t>(std::floor(0.99 * 300))]);
  for (unsigned threads : {2U, 3U, 8U, 0U}) {
    JointUncertaintyOptions o;
    o.threads = threads;
    const JointUncertainty u = fit_joint_uncertainty(gps, groups, o);
    ASSERT_EQ(u.activities.size(), ref.activities.size()) << threads;
    for (std::size_t n = 0; n < gps.size(); ++n) {
      EXPECT_EQ(u.activities[n].activity, ref.activities[n].activity) << threads;
      EXPECT_EQ(u.activities[n].signal_scale, ref.activities[n].signal_scale) << threads << " " << n;
      EXPECT_EQ(u.activities[n].calibration, ref.activities[n].calibration) << threads << " " << n;
    }
    EXPECT_EQ(u.low_confidence_sigma, ref.low_confidence_sigma) << threads;
    EXPECT_EQ(u.low_confidence_quantile, ref.low_confidence_quantile) << threads;
  }
  // Bad labels of two activities: the error names the first of them, whatever the thread count.
  groups[1].pop_back();
  groups[3].pop_back();
  for (unsigned threads : {1U, 2U, 5U}) {
    JointUncertaintyOptions o;
    o.threads = threads;
    try {
      (void)fit_joint_uncertainty(gps, groups, o);
      ADD_FAILURE() << "no error with " << threads << " threads";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("training rows of 'run'"), std::string::npos) << e.what();
    }
  }
}

// Two activities with constant weights 0.7 / 0.3: an SVM without support vectors whose Platt
// probabilities are fixed by its biases, in frame mode with probability weighting.
struct TwoActivities {
  std::vector<GpModel> gps;
  SvmModel svm;
  JointUncertainty u;
  WindowSettings settings;
};

TwoActivities two_activities() {
  TwoActivities t;
  Problem p = scaled_outputs();
  t.gps.push_back(fit("walk", p));
  p.y.col(0) = (0.3 - p.y.col(0).array()).matrix();  // the second activity disagrees on output 0
  t.gps.push_back(fit("run", p));
  t.svm.class_names = {"run", "walk"};
  t.svm.standardizer = Standardizer::identity(2);
  t.svm.gamma = 1;
  t.svm.c = 1;
  t.svm.support_vectors.resize(0, 2);
  t.svm.coefficients.resize(0, 2);
  t.svm.bias = Eigen::Vector2d::Zero();
  t.svm.platt_a = Eigen::Vector2d::Zero();
  t.svm.platt_b = Eigen::Vector2d(std::log(1 / 0.3 - 1), std::log(1 / 0.7 - 1));  // p(run) 0.3, p(walk) 0.7
  t.u = fit_joint_uncertainty(t.gps, {p.takes, p.takes});
  t.settings.mode = WindowMode::kFrame;
  t.settings.probability_weighted = true;
  return t;
}

TEST(JointUncertainty, EstimatorBlendsPerJointVariances) {
  const TwoActivities t = two_activities();
  EstimatorOptions mixture;
  mixture.variance = true;
  EstimatorOptions weighted = mixture;
  weighted.joint_blend = JointVarianceBlend::kWeighted;
  EstimatorOptions shared = mixture;
  shared.joint_variance = false;
  Estimator em(t.gps, t.svm, t.settings, mixture, t.u);
  Estimator ew(t.gps, t.svm, t.settings, weighted, t.u);
  Estimator es(t.gps, t.svm, t.settings, shared, t.u);
  Estimator none(t.gps, t.svm, t.settings, mixture);
  const Eigen::Vector2d x(1.3, 0.2);
  for (Estimator* e : {&em, &ew, &es, &none}) ASSERT_TRUE(e->update(x));
  ASSERT_NEAR(em.weights()(0), 0.7, 1e-12);
  EXPECT_TRUE(em.has_joint_variance());
  EXPECT_FALSE(es.has_joint_variance());
  EXPECT_FALSE(none.has_joint_variance());
  EXPECT_EQ(es.joint_variance(), Eigen::VectorXd::Zero(3));
  Eigen::VectorXd mu[2];
  double var[2];
  for (int g = 0; g < 2; ++g) {
    const auto& gp = t.gps[static_cast<std::size_t>(g)];
    mu[g] = predict_frame_mean(gp, x);
    var[g] = predict_variance(gp, x.transpose())(0);
  }
  const double w[2] = {0.7, 0.3};
  const Eigen::VectorXd s0 = t.u.at("walk").factor(), s1 = t.u.at("run").factor();
  const Eigen::VectorXd mean = w[0] * mu[0] + w[1] * mu[1];
  const Eigen::VectorXd weighted_var = w[0] * var[0] * s0 + w[1] * var[1] * s1;
  const Eigen::VectorXd spread = (w[0] * mu[0].cwiseAbs2() + w[1] * mu[1].cwiseAbs2()) - mean.cwiseAbs2();
  for (Eigen::Index j = 0; j < 3; ++j) {
    EXPECT_NEAR(ew.joint_variance()(j), weighted_var(j), 1e-12 * weighted_var(j)) << j;
    EXPECT_NEAR(em.joint_variance()(j), weighted_var(j) + spread(j), 1e-10) << j;
  }
  // The activities disagree on output 0 only: the mixture widens its variance only..
  EXPECT_GT(spread(0), 0.005);  // 0.7 · 0.3 · (μ_walk − μ_run)²
  EXPECT_NEAR(spread(1), 0.0, 1e-12);
  // The shared variance, the mean and uncertainty() are those of Eq. 4 and 7.
  for (Estimator* e : {&ew, &es, &none}) {
    EXPECT_EQ(e->mean(), em.mean());
    EXPECT_EQ(e->variance(), em.variance());
  }
  EXPECT_NEAR(em.variance(), w[0] * var[0] + w[1] * var[1], 1e-12);
  EXPECT_DOUBLE_EQ(em.uncertainty(), std::sqrt(em.joint_variance().mean()));
  EXPECT_DOUBLE_EQ(es.uncertainty(), std::sqrt(es.variance()));
  // Switching the per-joint variance off and on between frames.
  em.set_joint_variance(false);
  ASSERT_TRUE(em.update(x));
  EXPECT_FALSE(em.has_joint_variance());
  EXPECT_EQ(em.joint_variance(), Eigen::VectorXd::Zero(3));
  em.set_joint_variance(true);
  ASSERT_TRUE(em.update(x));
  EXPECT_NEAR(em.joint_variance()(0), weighted_var(0) + spread(0), 1e-10);
}

TEST(JointUncertainty, FarFromTheDataTheUncertaintyExceedsTheTrainingQuantile) {
  const Problem p = scaled_outputs();
  const std::vector<GpModel> gps{fit("walk", p)};
  const JointUncertainty u = fit_joint_uncertainty(gps, {p.takes});
  EstimatorOptions o;
  o.variance = true;
  Estimator e(gps, std::nullopt, {}, o, u);
  for (Eigen::Index i = 0; i < 60; i += 7) {
    ASSERT_TRUE(e.update(p.x.row(i).transpose()));
    // More data than any held-out prediction had: below the largest held-out σ (the 99th percentile
    // of 60 frames).
    EXPECT_LT(e.uncertainty(), u.low_confidence_sigma) << "training frame " << i;
  }
  ASSERT_TRUE(e.update(Eigen::Vector2d(40.0, -30.0)));
  EXPECT_GT(e.uncertainty(), u.low_confidence_sigma);
}

TEST(JointUncertainty, PerJointUpdateIsAllocationFree) {
  const TwoActivities t = two_activities();
  EstimatorOptions o;
  o.variance = true;
  Estimator e(t.gps, t.svm, t.settings, o, t.u);
  long allocations = 0;
  bool ok = true;
  {
    test::AllocationScope scope;
    for (int i = 0; i < 20; ++i) ok = e.update(Eigen::Vector2d(0.1 * i, 0.3)) && ok;
    allocations = scope.allocations();
  }
  EXPECT_TRUE(ok);
  EXPECT_EQ(allocations, 0);
}

TEST(JointUncertainty, ValidationNamesTheProblem) {
  const TwoActivities t = two_activities();
  JointUncertainty u = t.u;
  EXPECT_NO_THROW(u.validate({"run", "walk"}, 3));
  EXPECT_THROW(u.validate({"run", "walk"}, 4), InvalidArgument);
  EXPECT_THROW(u.validate({"run", "swim"}, 3), InvalidArgument);
  u.activities[1].calibration(0) = 0.0;
  EXPECT_THROW(u.validate({"run", "walk"}, 3), InvalidArgument);
  u = t.u;
  u.low_confidence_quantile = 1.0;
  EXPECT_THROW(u.validate({"run", "walk"}, 3), InvalidArgument);
  EXPECT_THROW(Estimator(t.gps, t.svm, t.settings, {}, u), InvalidArgument);
}

}  // namespace
}  // namespace imupose
