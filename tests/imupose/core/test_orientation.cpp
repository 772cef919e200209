// Yaw/pitch/roll (Z-Y'-X'' intrinsic) <-> rotation round trips, the pitch singularity, gravity vector.
#include "imupose/core/orientation.hpp"

#include <gtest/gtest.h>

#include <random>

namespace imupose {
namespace {

Eigen::Matrix3d rz(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}
Eigen::Matrix3d ry(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d rx(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

TEST(Orientation, MatrixIsIntrinsicZyx) {
  const Eigen::Vector3d ypr(0.3, -0.7, 2.1);
  EXPECT_TRUE(ypr_to_matrix(ypr).isApprox(rz(0.3) * ry(-0.7) * rx(2.1), 1e-14));
  EXPECT_TRUE(ypr_to_quaternion(ypr).toRotationMatrix().isApprox(ypr_to_matrix(ypr), 1e-14));
}

TEST(Orientation, PositivePitchTiltsXDown) {
  // Documented sign: x axis of the sensor (first column) points down at pitch +90 deg.
  const Eigen::Matrix3d r = ypr_to_matrix({0.0, 0.5 * kPi, 0.0});
  EXPECT_NEAR(r(2, 0), -1.0, 1e-15);
}

TEST(Orientation, RoundTripRandom) {
  std::mt19937_64 gen(42);
  std::uniform_real_distribution<double> yaw(-kPi, kPi), pitch(-0.5 * kPi, 0.5 * kPi);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d a(yaw(gen), pitch(gen), yaw(gen));
    const Eigen::Vector3d b = matrix_to_ypr(ypr_to_matrix(a));
    EXPECT_NEAR(b.x(), a.x(), 1e-9);
    EXPECT_NEAR(b.y(), a.y(), 1e-12);
    EXPECT_NEAR(b.z(), a.z(), 1e-9);
    const Eigen::Vector3d c = quaternion_to_ypr(ypr_to_quaternion(a));
    EXPECT_LT((c - a).norm(), 1e-9);
  }
}

TEST(Orientation, RangesHalfOpen) {
  const Eigen::Vector3d a = matrix_to_ypr(ypr_to_matrix({-kPi, 0.2, -kPi}));
  EXPECT_GT(a.x(), 0.0);  // -pi is reported as +pi
  EXPECT_GT(a.z(), 0.0);
  EXPECT_NEAR(a.x(), kPi, 1e-12);
  EXPECT_NEAR(a.z(), kPi, 1e-12);
}

TEST(Orientation, NearSingularRoundTripsTheRotation) {
  // Near pitch +-90 deg the angles are ill-conditioned but the ROTATION must survive the round trip.
  for (double sign : {1.0, -1.0}) {
    for (double eps : {0.0, 1e-14, 1e-10, 1e-7, 1e-4}) {
      const Eigen::Vector3d a(0.4, sign * (0.5 * kPi - eps), -1.1);
      const Eigen::Matrix3d r = ypr_to_matrix(a);
      const Eigen::Vector3d b = matrix_to_ypr(r);
      ASSERT_TRUE(b.allFinite());
      EXPECT_LE(std::abs(b.y()), 0.5 * kPi);
      EXPECT_TRUE(ypr_to_matrix(b).isApprox(r, 1e-9)) << "eps " << eps << " sign " << sign;
    }
    // Exactly singular: roll reported as 0, yaw absorbs the vertical rotation (yaw - roll for +90).
    const Eigen::Vector3d b = matrix_to_ypr(ypr_to_matrix({0.4, sign * 0.5 * kPi, -1.1}));
    EXPECT_NEAR(b.z(), 0.0, 1e-12);
    EXPECT_NEAR(b.x(), sign > 0 ? 0.4 - (-1.1) : 0.4 + (-1.1), 1e-9);
  }
}

TEST(Orientation, GravityMatchesRotation) {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d a(u(gen), 0.5 * u(gen), u(gen));
    const Eigen::Vector3d g = gravity_in_sensor(a);
    EXPECT_NEAR(g.norm(), 1.0, 1e-14);
    EXPECT_TRUE(g.isApprox(ypr_to_matrix(a).transpose() * Eigen::Vector3d(0, 0, -1), 1e-12));
    EXPECT_TRUE(g.isApprox(gravity_in_sensor(ypr_to_quaternion(a)), 1e-12));
    // Independent of yaw.
    EXPECT_TRUE(g.isApprox(gravity_in_sensor(Eigen::Vector3d(0.0, a.y(), a.z())), 1e-14));
  }
  // Level sensor: gravity along -z of the sensor.
  EXPECT_TRUE(gravity_in_sensor(Eigen::Vector3d(1.0, 0.0, 0.0)).isApprox(Eigen::Vector3d(0, 0, -1)));
}

}  // namespace
}  // namespace imupose
