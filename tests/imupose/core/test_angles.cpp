// Angle wrapping/unwrapping and Euler <-> quaternion conversions for every axis sequence.
#include "imupose/core/angles.hpp"

#include <random>

#include <gtest/gtest.h>

namespace imupose {
namespace {

TEST(Angles, WrapToHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);  // -pi is excluded
  EXPECT_NEAR(wrap_angle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(2 * kPi + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(wrap_angle(-2 * kPi - 0.1), -0.1, 1e-12);
  EXPECT_DOUBLE_EQ(wrap_angle(0.5), 0.5);
  EXPECT_DOUBLE_EQ(wrap_angle_deg(-180.0), 180.0);
  EXPECT_DOUBLE_EQ(wrap_angle_deg(190.0), -170.0);
  EXPECT_DOUBLE_EQ(wrap_angle_deg(-190.0), 170.0);
  EXPECT_DOUBLE_EQ(wrap_angle_deg(720.0), 0.0);
}

TEST(Angles, UnwrapRemovesTwoPiJumps) {
  Eigen::VectorXd a(6);
  a << deg_to_rad(170), deg_to_rad(179), deg_to_rad(-179), deg_to_rad(-170), deg_to_rad(175), deg_to_rad(0);
  unwrap_in_place(a);
  EXPECT_NEAR(rad_to_deg(a[2]), 181.0, 1e-9);
  EXPECT_NEAR(rad_to_deg(a[3]), 190.0, 1e-9);
  EXPECT_NEAR(rad_to_deg(a[4]), 175.0, 1e-9);
  EXPECT_NEAR(rad_to_deg(a[5]), 0.0, 1e-9);
  Eigen::MatrixXd m(3, 2);
  m << 3.0, 0.0, -3.0, 0.1, 3.1, 0.2;
  unwrap_columns_in_place(m);
  EXPECT_NEAR(m(1, 0), 2 * kPi - 3.0, 1e-12);
  EXPECT_NEAR(m(2, 0), 3.1, 1e-12);
  EXPECT_DOUBLE_EQ(m(2, 1), 0.2);
}

TEST(Angles, ParseEulerOrder) {
  EXPECT_EQ(parse_euler_order("ZYX"), EulerOrder::zyx());
  EXPECT_EQ(parse_euler_order("zxy").to_string(), "ZXY");
  EXPECT_TRUE(parse_euler_order("ZXZ").valid());
  EXPECT_FALSE(parse_euler_order("ZXZ").is_tait_bryan());
  EXPECT_THROW(parse_euler_order("ZZX"), InvalidArgument);
  EXPECT_THROW(parse_euler_order("ZY"), InvalidArgument);
  EXPECT_THROW(parse_euler_order("ABC"), InvalidArgument);
}

TEST(Angles, EulerComposesIntrinsically) {
  // Z-Y'-X'': yaw 90 then pitch 90 about the new Y: the body x axis ends up pointing down (-Z).
  const Eigen::Quaterniond q = ypr_to_quaternion(deg_to_rad(90), deg_to_rad(90), 0.0);
  const Eigen::Vector3d x = q * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x.z(), -1.0, 1e-12);
  // Yaw 90 alone turns x into y.
  EXPECT_TRUE((ypr_to_quaternion(kPi / 2, 0, 0) * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

class EulerAllOrders : public ::testing::TestWithParam<const char*> {};

TEST_P(EulerAllOrders, RoundTripAndMatchesEigen) {
  const EulerOrder order = parse_euler_order(GetParam());
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  std::uniform_real_distribution<double> mid =
      order.is_tait_bryan() ? std::uniform_real_distribution<double>(-kPi / 2 + 1e-3, kPi / 2 - 1e-3)
                            : std::uniform_real_distribution<double>(1e-3, kPi - 1e-3);
  for (int n = 0; n < 500; ++n) {
    const Eigen::Vector3d a(u(rng), mid(rng), u(rng));
    const Eigen::Quaterniond q = euler_to_quaternion(a, order);
    const Eigen::Matrix3d ref = (Eigen::AngleAxisd(a[0], Eigen::Vector3d::Unit(order.axes[0])) *
                                 Eigen::AngleAxisd(a[1], Eigen::Vector3d::Unit(order.axes[1])) *
                                 Eigen::AngleAxisd(a[2], Eigen::Vector3d::Unit(order.axes[2])))
                                    .toRotationMatrix();
    ASSERT_TRUE(q.toRotationMatrix().isApprox(ref, 1e-12));
    const Eigen::Vector3d b = quaternion_to_euler(q, order);
    ASSERT_NEAR(b[0], a[0], 1e-8) << GetParam();
    ASSERT_NEAR(b[1], a[1], 1e-8) << GetParam();
    ASSERT_NEAR(b[2], a[2], 1e-8) << GetParam();
  }
}

TEST_P(EulerAllOrders, GimbalLockStillReproducesTheRotation) {
  const EulerOrder order = parse_euler_order(GetParam());
  const double lock = order.is_tait_bryan() ? kPi / 2 : 0.0;
  for (double s : {1.0, -1.0}) {
    const Eigen::Vector3d a(0.3, s * lock + (order.is_tait_bryan() ? 0.0 : (s < 0 ? kPi : 0.0)), -0.7);
    const Eigen::Quaterniond q = euler_to_quaternion(a, order);
    const Eigen::Vector3d b = quaternion_to_euler(q, order);
    EXPECT_TRUE(euler_to_quaternion(b, order).toRotationMatrix().isApprox(q.toRotationMatrix(), 1e-9))
        << GetParam() << " b=" << b.transpose();
    EXPECT_DOUBLE_EQ(b[2], 0.0);
  }
}

TEST_P(EulerAllOrders, ClosestSolutionFollowsPrevious) {
  const EulerOrder order = parse_euler_order(GetParam());
  // A trajectory whose middle angle passes beyond the principal range must stay continuous.
  Eigen::Vector3d prev(0.2, order.is_tait_bryan() ? 1.4 : 0.3, -0.4);
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector3d truth(0.2 + 0.05 * k, (order.is_tait_bryan() ? 1.4 : 0.3) + 0.02 * k,
                                -0.4 + 0.1 * k);
    const Eigen::Vector3d got = euler_closest_to(euler_to_quaternion(truth, order), order, prev);
    ASSERT_NEAR((got - truth).norm(), 0.0, 1e-8) << GetParam() << " step " << k;
    prev = got;
  }
}

INSTANTIATE_TEST_SUITE_P(AllSequences, EulerAllOrders,
                         ::testing::Values("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY",
                                           "YZY", "ZXZ", "ZYZ"));

}  // namespace
}  // namespace imupose
