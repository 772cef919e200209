// Eq. 8 error metric: wrapped absolute differences, per frame / dof / chain group.
#include "imupose/motion/pose_error.hpp"

#include <gtest/gtest.h>

namespace imupose {
namespace {

constexpr double kDeg = kPi / 180.0;

TEST(PoseError, WrapsEachDifferenceBeforeAveraging) {
  Eigen::MatrixXd est(2, 3);
  Eigen::MatrixXd tru(2, 3);
  // frame 0: 359 vs 1 deg -> 2 deg; 10 vs 0 -> 10; -170 vs 170 -> 20  => mean 32/3
  est.row(0) << 359 * kDeg, 10 * kDeg, -170 * kDeg;
  tru.row(0) << 1 * kDeg, 0, 170 * kDeg;
  // frame 1: unwrapped trajectories 2*pi apart are no error; 180 apart is 180
  est.row(1) << 2 * kPi + 0.5, 0.3, kPi;
  tru.row(1) << 0.5, 0.3, 0.0;
  const Eigen::VectorXd e = frame_errors_deg(est, tru);
  ASSERT_EQ(e.size(), 2);
  EXPECT_NEAR(e[0], 32.0 / 3.0, 1e-9);
  EXPECT_NEAR(e[1], 60.0, 1e-9);
  EXPECT_NEAR(mean_pose_error_deg(est, tru), (32.0 / 3.0 + 60.0) / 2.0, 1e-9);
  EXPECT_NEAR(abs_angle_errors_deg(est, tru)(0, 2), 20.0, 1e-9);
}

TEST(PoseError, PerDofAndPerChainGroup) {
  const std::vector<Chain> chains = {Chain::kTorso,   Chain::kLeftArm,  Chain::kRightArm,
                                     Chain::kLeftLeg, Chain::kRightLeg, Chain::kRightLeg};
  Eigen::MatrixXd tru = Eigen::MatrixXd::Zero(3, 6);
  Eigen::MatrixXd est = tru;
  est.col(0).setConstant(1 * kDeg);             // torso 1
  est.col(1).setConstant(2 * kDeg);             // left arm 2
  est.col(2) << 4 * kDeg, -4 * kDeg, 4 * kDeg;  // right arm 4 (sign irrelevant)
  est.col(3).setConstant(6 * kDeg);             // legs: 6, 0, 3
  est.col(5).setConstant(-3 * kDeg);
  const PoseErrorReport r = pose_error(est, tru, chains);
  EXPECT_NEAR(r.per_dof_deg[2], 4.0, 1e-9);
  EXPECT_NEAR(r.group(ChainGroup::kTorso), 1.0, 1e-9);
  EXPECT_NEAR(r.group(ChainGroup::kArms), 3.0, 1e-9);
  EXPECT_NEAR(r.group(ChainGroup::kLegs), 3.0, 1e-9);
  EXPECT_NEAR(r.chain(Chain::kRightLeg), 1.5, 1e-9);
  EXPECT_NEAR(r.mean_deg, 16.0 / 6.0, 1e-9);
  EXPECT_EQ(r.per_frame_deg.size(), 3);
  EXPECT_NEAR(r.per_frame_deg[1], 16.0 / 6.0, 1e-9);
  // A group without dofs is NaN, not 0.
  const PoseErrorReport t = pose_error(est.leftCols(1), tru.leftCols(1), {Chain::kTorso});
  EXPECT_TRUE(std::isnan(t.group(ChainGroup::kArms)));
}

TEST(PoseError, RejectsMismatchedShapes) {
  EXPECT_THROW(frame_errors_deg(Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Zero(3, 3)), InvalidArgument);
  EXPECT_THROW(pose_error(Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Zero(2, 3), {Chain::kTorso}),
               InvalidArgument);
  EXPECT_THROW(mean_pose_error_deg(Eigen::MatrixXd::Zero(0, 3), Eigen::MatrixXd::Zero(0, 3)),
               InvalidArgument);
}

}  // namespace
}  // namespace imupose
