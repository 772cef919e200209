// Tests of the baseline predictors (mean pose, nearest neighbour, ridge with CV-chosen λ).
#include "imupose/learn/baselines.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

using Eigen::MatrixXd;

struct Problem {
  MatrixXd x, y;
};

// y = x·W + b + noise, with features of very different scales (standardisation matters).
Problem linear_problem(int rows, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  Problem p;
  p.x.resize(rows, 3);
  p.y.resize(rows, 2);
  for (int r = 0; r < rows; ++r) {
    p.x(r, 0) = n01(rng);
    p.x(r, 1) = 100 * n01(rng);
    p.x(r, 2) = 0.01 * n01(rng);
    p.y(r, 0) = 2 * p.x(r, 0) + 0.03 * p.x(r, 1) + 5 + noise * n01(rng);
    p.y(r, 1) = -p.x(r, 0) + 300 * p.x(r, 2) - 1 + noise * n01(rng);
  }
  return p;
}

}  // namespace

TEST(MeanPose, PredictsTrainingMean) {
  MatrixXd x(3, 2), y(3, 2);
  x << 1, 2, 3, 4, 5, 6;
  y << 0, 10, 3, 20, 6, 30;
  const auto m = imupose::fit_mean_pose(x, y);
  const MatrixXd p = imupose::predict_mean(m, MatrixXd::Zero(4, 2));
  ASSERT_EQ(p.rows(), 4);
  for (int r = 0; r < 4; ++r) {
    EXPECT_DOUBLE_EQ(p(r, 0), 3.0);
    EXPECT_DOUBLE_EQ(p(r, 1), 20.0);
  }
  EXPECT_THROW(imupose::predict_mean(m, MatrixXd::Zero(1, 3)), imupose::InvalidArgument);
}

TEST(NearestNeighbor, ReturnsTargetOfClosestStandardisedRow) {
  // Feature 1 has a 1000× larger spread; without standardisation it dominates the distance.
  MatrixXd x(4, 2), y(4, 1);
  x << 0, 0,    //
      1, 0,     //
      0, 1000,  //
      1, 1000;
  y << 10, 20, 30, 40;
  const auto m = imupose::fit_nearest_neighbor(x, y);
  MatrixXd q(2, 2);
  q << 0.9, 100,  // standardised: closest to row 1 (1, 0)
      0.1, 900;   // closest to row 2 (0, 1000)
  const MatrixXd p = imupose::predict_mean(m, q);
  EXPECT_DOUBLE_EQ(p(0, 0), 20);
  EXPECT_DOUBLE_EQ(p(1, 0), 30);
  imupose::NearestNeighborOptions raw;
  raw.standardize_inputs = false;
  const auto mr = imupose::fit_nearest_neighbor(x, y, raw);
  // In raw units the second feature decides: query 0 is nearest to a row with feature 1 == 0.
  EXPECT_DOUBLE_EQ(imupose::predict_mean(mr, q)(0, 0), 20);
  imupose::NearestNeighborOptions k2;
  k2.k = 2;
  const auto m2 = imupose::fit_nearest_neighbor(x, y, k2);
  EXPECT_DOUBLE_EQ(imupose::predict_mean(m2, q)(0, 0), 15);  // rows 0 and 1
  // Exact training inputs are reproduced.
  EXPECT_TRUE(imupose::predict_mean(m, x).isApprox(y));
}

TEST(NearestNeighbor, RejectsBadInput) {
  MatrixXd x(2, 1), y(3, 1);
  x << 0, 1;
  y << 0, 1, 2;
  EXPECT_THROW(imupose::fit_nearest_neighbor(x, y), imupose::InvalidArgument);
  MatrixXd y2(2, 1);
  y2 << 0, std::nan("");
  EXPECT_THROW(imupose::fit_nearest_neighbor(x, y2), imupose::InvalidArgument);
}

TEST(Ridge, RecoversLinearMapAndChoosesSmallLambdaOnCleanData) {
  const Problem tr = linear_problem(400, 0.01, 1), te = linear_problem(100, 0.0, 2);
  const auto m = imupose::fit_ridge(tr.x, tr.y);
  const MatrixXd p = imupose::predict_mean(m, te.x);
  EXPECT_LT((p - te.y).cwiseAbs().maxCoeff(), 0.05);
  EXPECT_LE(m.lambda, 1.0);
  ASSERT_EQ(m.cv_errors.size(), m.cv_lambdas.size());
  for (double e : m.cv_errors) EXPECT_TRUE(std::isfinite(e));
  // The chosen λ has the smallest CV error.
  const auto best = std::min_element(m.cv_errors.begin(), m.cv_errors.end()) - m.cv_errors.begin();
  EXPECT_DOUBLE_EQ(m.cv_lambdas[static_cast<std::size_t>(best)], m.lambda);
}

TEST(Ridge, ChoosesLargeLambdaWhenTargetsArePureNoise) {
  // Targets independent of the inputs: the CV error is lowest with heavy shrinkage.
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  MatrixXd x(60, 10), y(60, 1);
  for (int r = 0; r < 60; ++r) {
    for (int c = 0; c < 10; ++c) x(r, c) = n01(rng);
    y(r, 0) = n01(rng);
  }
  const auto m = imupose::fit_ridge(x, y);
  EXPECT_GE(m.lambda, 10.0);
}

TEST(Ridge, GroupsKeepSequencesInOneFold) {
  const auto ids = imupose::detail::cv_fold_ids(6, 2, {5, 5, 7, 7, 9, 9});
  EXPECT_EQ(ids[0], ids[1]);
  EXPECT_EQ(ids[2], ids[3]);
  EXPECT_EQ(ids[4], ids[5]);
  EXPECT_NE(ids[0], ids[2]);
  const auto blocks = imupose::detail::cv_fold_ids(6, 3, {});
  EXPECT_EQ(blocks, (std::vector<int>{0, 0, 1, 1, 2, 2}));
  const Problem tr = linear_problem(40, 0.1, 3);
  std::vector<int> groups(40);
  for (int i = 0; i < 40; ++i) groups[static_cast<std::size_t>(i)] = i / 10;
  EXPECT_NO_THROW(imupose::fit_ridge(tr.x, tr.y, {}, groups));
  groups.pop_back();
  EXPECT_THROW(imupose::fit_ridge(tr.x, tr.y, {}, groups), imupose::InvalidArgument);
}

TEST(Ridge, SingleLambdaSkipsCvAndMatchesClosedForm) {
  MatrixXd x(5, 1), y(5, 1);
  x << -2, -1, 0, 1, 2;
  y << -4, -2, 0, 2, 4;
  imupose::RidgeOptions o;
  o.lambdas = {10.0};
  o.standardize_inputs = false;
  const auto m = imupose::fit_ridge(x, y, o);
  // w = Σxy / (Σx² + λ) = 20 / (10 + 10) = 1
  EXPECT_NEAR(m.coef(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(m.intercept(0), 0.0, 1e-12);
}
