// Joint-position errors (eval/metrics.hpp) on the synthetic body: a 90° knee error moves the ankle by
// sqrt(2) x the shin, which is what the all-joint and end-effector means must say.
#include <gtest/gtest.h>

#include <cmath>

#include "eval/metrics.hpp"
#include "support/synthetic_body.hpp"

namespace imupose::eval {
namespace {

TEST(PositionErrors, AKneeErrorMovesTheAnkleAndTheFoot) {
  Skeleton s = test_support::make_skeleton();
  s.add_end_site(s.joint_index("l_ank"), Eigen::Vector3d(0, 0, 0.1));
  const BodySkeleton body = make_body_skeleton(test_support::make_model(), s);
  ASSERT_EQ(body.dof_names()[20], "l_knee_2");
  Eigen::MatrixXd truth = Eigen::MatrixXd::Zero(2, 35);
  Eigen::MatrixXd pred = truth;
  pred(1, 20) = kPi / 2;  // frame 1: the left knee 90° off
  const PositionErrors e = frame_position_errors_cm(body, pred, truth);
  EXPECT_EQ(e.joints_cm(0), 0.0);
  EXPECT_EQ(e.end_effectors_cm(0), 0.0);
  // Only the ankle (0.42 m below the knee) moves among the 17 joint centres.
  EXPECT_NEAR(e.joints_cm(1), 100.0 * 0.42 * std::sqrt(2.0) / 17.0, 1e-9);
  // The one End Site, 0.1 m in front of the ankle: (0, -0.42, 0.1) becomes (0, -0.1, -0.42).
  EXPECT_NEAR(e.end_effectors_cm(1), 100.0 * std::sqrt(0.32 * 0.32 + 0.52 * 0.52), 1e-9);
  EXPECT_THROW((void)frame_position_errors_cm(body, pred, truth.topRows(1)), InvalidArgument);
}

}  // namespace
}  // namespace imupose::eval
