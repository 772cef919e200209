#include <gtest/gtest.h>

#include <cmath>

#include "support/chain_figure.hpp"

namespace {

using imupose::viewer::point_position_sigma;
using imupose::viewer::test::ChainFigure;

TEST(PointPositionSigma, StraightChainAccumulatesLeverArms) {
  const ChainFigure f(2);
  std::vector<Eigen::Vector3d> pts;
  f.compute({0.0, 0.0}, pts);  // (0,0,0) (1,0,0) (2,0,0)
  // one shared variance v: point 2 moves by angle 0 over 2 m and angle 1 over 1 m
  const std::vector<double> s = point_position_sigma(f, pts, {0.01});
  ASSERT_EQ(s.size(), 3u);
  EXPECT_DOUBLE_EQ(s[0], 0.0);
  EXPECT_NEAR(s[1], std::sqrt(0.01 * 1.0), 1e-15);
  EXPECT_NEAR(s[2], std::sqrt(0.01 * 4.0 + 0.01 * 1.0), 1e-15);
}

TEST(PointPositionSigma, PerAngleVarianceUsesEachJointsOwn) {
  const ChainFigure f(2);
  std::vector<Eigen::Vector3d> pts;
  f.compute({0.5 * M_PI, 0.0}, pts);  // (0,0,0) (0,1,0) (0,2,0)
  const std::vector<double> s = point_position_sigma(f, pts, {0.04, 0.0});
  EXPECT_NEAR(s[1], 0.2, 1e-15);
  EXPECT_NEAR(s[2], 0.4, 1e-15);  // angle 1 is certain: only angle 0 over 2 m
}

TEST(PointPositionSigma, NoVarianceMeansZero) {
  const ChainFigure f(3);
  std::vector<Eigen::Vector3d> pts;
  f.compute({0.1, 0.2, 0.3}, pts);
  for (double s : point_position_sigma(f, pts, {})) EXPECT_EQ(s, 0.0);
}

}  // namespace
