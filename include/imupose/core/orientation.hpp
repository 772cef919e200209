// Sensor orientation as yaw, pitch, roll: Z-Y'-X'' intrinsic Euler angles of the sensor frame in a
// right-handed Z-up world, the convention the BNO08x (rotation vector / UART-RVC) and the InertiaCube
// report and the one the paper's sensors use (Section 2.1: "pitch and roll", yaw discarded).
//
//   R_world_sensor = Rz(yaw) * Ry(pitch) * Rx(roll)
//
// R maps sensor-frame coordinates to world coordinates (its columns are the sensor axes in the world).
// Ranges: yaw and roll in (-pi, pi], pitch in [-pi/2, pi/2]. With this sign convention a positive pitch
// tilts the sensor's x axis DOWN (Ry(+theta) turns +x towards -z), so a sensor whose x axis points
// straight down sits at pitch +pi/2.
//
// Singularity: at pitch = +-pi/2 only yaw - roll (pitch +pi/2) or yaw + roll (pitch -pi/2) is defined.
// matrix_to_ypr() / quaternion_to_ypr() (angles.hpp) then return roll = 0 and put the whole rotation
// about the vertical into yaw, never NaN. Near the singularity roll is ill-conditioned (a tiny rotation
// changes it by a lot): that is physics, not a numerical bug, and the reason sensor_features.hpp offers the
// gravity-vector representation. The generic Euler code of angles.hpp extracts pitch as atan2(-R20,
// hypot(R00, R10)), accurate near the singularity where asin(-R20) loses half the digits.
//
// This header only adds the sensor-specific pieces to angles.hpp (ZYX = yaw-pitch-roll there):
// Vector3d overloads, the rotation matrix, and the gravity direction in the sensor frame.
#pragma once

#include "imupose/core/angles.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace imupose {

/// Rotation matrix (sensor -> world) of yaw, pitch, roll [rad], Z-Y'-X'' intrinsic.
[[nodiscard]] inline Eigen::Matrix3d ypr_to_matrix(const Eigen::Vector3d& ypr) noexcept {
  const double cy = std::cos(ypr.x()), sy = std::sin(ypr.x());
  const double cp = std::cos(ypr.y()), sp = std::sin(ypr.y());
  const double cr = std::cos(ypr.z()), sr = std::sin(ypr.z());
  Eigen::Matrix3d r;
  r << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return r;
}

/// Unit quaternion (sensor -> world) of yaw, pitch, roll [rad] (angles.hpp's ZYX Euler sequence).
[[nodiscard]] inline Eigen::Quaterniond ypr_to_quaternion(const Eigen::Vector3d& ypr) noexcept {
  return euler_to_quaternion(ypr, EulerOrder::zyx());
}

/// Yaw, pitch, roll [rad] of a rotation matrix (sensor -> world): yaw, roll in (-pi, pi], pitch in
/// [-pi/2, pi/2], roll = 0 at the pitch singularity (angles.hpp's matrix_to_euler for ZYX, which
/// also gives quaternion_to_ypr()). The input must be a rotation; rounding-level deviations are fine.
[[nodiscard]] inline Eigen::Vector3d matrix_to_ypr(const Eigen::Matrix3d& r) noexcept {
  return matrix_to_euler(r, EulerOrder::zyx());
}

/// Direction of gravity (world -z) expressed in the sensor frame: g_s = R^T * (0, 0, -1), a unit vector.
/// Equal to (sin p, -cos p sin r, -cos p cos r) for pitch p and roll r, independent of yaw: the same
/// information as (pitch, roll), but smooth everywhere (no wrap-around, no singularity). A resting
/// accelerometer measures the opposite vector (specific force points up).
[[nodiscard]] inline Eigen::Vector3d gravity_in_sensor(const Eigen::Vector3d& ypr) noexcept {
  const double cp = std::cos(ypr.y()), sp = std::sin(ypr.y());
  const double cr = std::cos(ypr.z()), sr = std::sin(ypr.z());
  return {sp, -cp * sr, -cp * cr};
}

/// Gravity direction in the sensor frame of a unit quaternion (sensor -> world).
[[nodiscard]] inline Eigen::Vector3d gravity_in_sensor(const Eigen::Quaterniond& q) noexcept {
  return q.normalized().conjugate() * Eigen::Vector3d(0.0, 0.0, -1.0);
}

/// Rotation angle [rad] between two orientations, in [0, pi] (used by tests and error reports).
[[nodiscard]] inline double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) noexcept {
  return a.normalized().angularDistance(b.normalized());
}

}  // namespace imupose
