// Calibration statistics of the study (eval/calibration.hpp): coverage of Gaussian residuals with the
// true σ is 68.3 % / 95.4 % and the reliability curve the diagonal; a wrong σ shows; chains are
// counted apart; Spearman's ρ on known rankings; the JSON round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "eval/calibration.hpp"

namespace ev = imupose::eval;

namespace {

// 4000 frames of 6 joints in 2 chains (0, 0, 0, 1, 1, 1); joint j has σ_j = 0.01 (j + 1) rad and the
// error of every joint value is drawn from N(0, σ_j²); the variance handed over is (scale σ_j)².
ev::CoverageAccumulator gaussian_frames(double scale, std::uint32_t seed = 5) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  const std::vector<int> chains{0, 0, 0, 1, 1, 1};
  ev::CoverageAccumulator acc(2);
  Eigen::VectorXd truth(6), estimate(6), variance(6);
  for (int f = 0; f < 4000; ++f) {
    for (Eigen::Index j = 0; j < 6; ++j) {
      const double sigma = 0.01 * static_cast<double>(j + 1);
      truth(j) = 0.3 * std::sin(0.01 * f + static_cast<double>(j));
      estimate(j) = truth(j) + sigma * n01(rng);
      variance(j) = scale * scale * sigma * sigma;
    }
    acc.add_frame(estimate, truth, variance, chains);
  }
  return acc;
}

}  // namespace

// 24000 Bernoulli draws: the s.d. of a coverage fraction is at most 0.32 points; ±1.2 points is about
// 4 s.d. (the seed is fixed, so the test is deterministic anyway).
TEST(Calibration, GaussianResidualsGiveTheNominalCoverage) {
  const ev::CalibrationVariant v = gaussian_frames(1.0).summary("true", "true sigma", {"a", "b"});
  EXPECT_NEAR(v.overall.within_1sigma, 0.6827, 0.012);
  EXPECT_NEAR(v.overall.within_2sigma, 0.9545, 0.006);
  EXPECT_EQ(v.overall.values, 24000u);
  EXPECT_EQ(v.frames, 4000u);
  ASSERT_EQ(v.per_chain.size(), 2u);
  EXPECT_EQ(v.per_chain.at("a").values, 12000u);
  EXPECT_NEAR(v.per_chain.at("b").within_1sigma, 0.6827, 0.017);
  ASSERT_EQ(v.nominal.size(), ev::reliability_levels().size());
  for (std::size_t k = 0; k < v.nominal.size(); ++k) EXPECT_NEAR(v.observed[k], v.nominal[k], 0.012) << k;
  // mean σ in degrees: the mean of 0.01..0.06 rad
  EXPECT_NEAR(v.mean_sigma_deg, 0.035 * 180.0 / M_PI, 1e-9);
}

TEST(Calibration, ATooSmallSigmaUndercovers) {
  const ev::CalibrationVariant v = gaussian_frames(0.5).summary("half", "", {"a", "b"});
  // |z| < 0.5 and < 1 for z ~ N(0, 1): 38.3 % and 68.3 %.
  EXPECT_NEAR(v.overall.within_1sigma, 0.3829, 0.012);
  EXPECT_NEAR(v.overall.within_2sigma, 0.6827, 0.012);
}

TEST(Calibration, SharedVarianceAndMerging) {
  ev::CoverageAccumulator a(1), b(1);
  const std::vector<int> chains{0, 0};
  // Errors 0.1 and 0.3 rad, σ = 0.2 shared: one joint within 1σ, both within 2σ.
  a.add_frame(Eigen::Vector2d(0.1, 0.3), Eigen::Vector2d::Zero(), Eigen::VectorXd::Constant(1, 0.04), chains);
  // Wrapped: 2π − 0.05 from the truth is 0.05 away.
  b.add_frame(Eigen::Vector2d(2 * M_PI - 0.05, 0.5), Eigen::Vector2d::Zero(),
              Eigen::VectorXd::Constant(1, 0.04), chains);
  a.merge(b);
  const ev::CalibrationVariant v = a.summary("s", "", {"all"});
  EXPECT_EQ(v.overall.values, 4u);
  EXPECT_DOUBLE_EQ(v.overall.within_1sigma, 0.5);   // 0.1, 0.05
  EXPECT_DOUBLE_EQ(v.overall.within_2sigma, 0.75);  // and 0.3
  EXPECT_EQ(v.frames, 2u);
}

TEST(Calibration, LowConfidenceFlagCountsFramesAboveTheThreshold) {
  ev::CoverageAccumulator acc(1);
  const std::vector<int> chains{0, 0};
  // RMS σ 0.1 (error 1 rad per joint) and 0.3 (error 2 rad): only the second above 0.2.
  acc.add_frame(Eigen::Vector2d(1, 1), Eigen::Vector2d::Zero(), Eigen::Vector2d(0.01, 0.01), chains, 0.2);
  acc.add_frame(Eigen::Vector2d(2, 2), Eigen::Vector2d::Zero(), Eigen::Vector2d(0.09, 0.09), chains, 0.2);
  const ev::CalibrationVariant v = acc.summary("f", "", {"c"});
  EXPECT_DOUBLE_EQ(v.flagged_fraction, 0.5);
  EXPECT_NEAR(v.flagged_error_deg, 2 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(v.unflagged_error_deg, 180 / M_PI, 1e-9);
  // No threshold: nothing to report.
  EXPECT_TRUE(std::isnan(gaussian_frames(1.0).summary("n", "", {"a", "b"}).flagged_fraction));
}

TEST(Calibration, SpearmanRho) {
  EXPECT_DOUBLE_EQ(ev::spearman_rho({1, 2, 3, 4}, {10, 20, 30, 45}), 1.0);
  EXPECT_DOUBLE_EQ(ev::spearman_rho({1, 2, 3, 4}, {4, 3, 2, 1}), -1.0);
  // Ties get mean ranks: ranks (1.5, 1.5, 3) and (1, 2, 3) → ρ = 0.866…
  EXPECT_NEAR(ev::spearman_rho({5, 5, 7}, {1, 2, 3}), std::sqrt(3.0) / 2.0, 1e-12);
  EXPECT_TRUE(std::isnan(ev::spearman_rho({1, 1, 1}, {1, 2, 3})));
  EXPECT_TRUE(std::isnan(ev::spearman_rho({1}, {1})));
  // σ that ranks frames by their error: ρ near 1 for the Gaussian frames with a σ growing over time.
  ev::CoverageAccumulator acc(1);
  const std::vector<int> chains{0};
  for (int f = 1; f <= 200; ++f)
    acc.add_frame(Eigen::VectorXd::Constant(1, 0.001 * f), Eigen::VectorXd::Zero(1),
                  Eigen::VectorXd::Constant(1, 1e-6 * f * f), chains);
  EXPECT_NEAR(acc.summary("r", "", {"c"}).spearman_frames, 1.0, 1e-12);
}

TEST(Calibration, JsonRoundTrip) {
  ev::CalibrationResult r;
  r.variants.push_back(gaussian_frames(1.0).summary("shared", "one σ", {"a", "b"}));
  r.variants.push_back(gaussian_frames(2.0).summary("wide", "two σ", {"a", "b"}));
  r.chosen = "wide";
  const nlohmann::json j = r;
  const auto back = j.get<ev::CalibrationResult>();
  EXPECT_EQ(nlohmann::json(back), j);
  EXPECT_EQ(back.variants[1].per_chain.at("b").values, 12000u);
}
