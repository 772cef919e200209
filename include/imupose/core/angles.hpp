// Angle utilities: wrapping, unwrapping over time, degrees/radians, and Euler angles <-> quaternions
// for any axis sequence.
//
// Convention used everywhere in imupose: an Euler sequence "ABC" is INTRINSIC and means
//   R = R_A(a0) * R_B(a1) * R_C(a2)
// i.e. rotate about A, then about the new B', then about the new C''. This is exactly how a BVH joint
// with channels "Arotation Brotation Crotation" composes its local rotation, and "ZYX" is the
// yaw-pitch-roll (Z-Y'-X'') sequence the BNO08x and the InertiaCube report.
//
// The paper's error metric (Eq. 8) is a mean absolute difference of joint angles; differences are
// wrapped to (-pi, pi] before averaging (see pose_error.hpp), and angle trajectories taken from Euler
// decompositions are unwrapped over time before training so that a +-180 deg crossing is not a jump.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imupose/core/error.hpp"

namespace imupose {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegPerRad = 180.0 / kPi;
inline constexpr double kRadPerDeg = kPi / 180.0;

constexpr double deg_to_rad(double deg) noexcept {
  return deg * kRadPerDeg;
}
constexpr double rad_to_deg(double rad) noexcept {
  return rad * kDegPerRad;
}

/// Wraps an angle (radians) to the half-open interval (-pi, pi]. NaN stays NaN.
inline double wrap_angle(double a) noexcept {
  if (a > -kPi && a <= kPi) return a;
  double w = std::remainder(a, 2.0 * kPi);  // in [-pi, pi]
  if (w <= -kPi) w += 2.0 * kPi;            // -pi maps to +pi so the interval is (-pi, pi]
  return w;
}

/// Wraps an angle in degrees to (-180, 180].
inline double wrap_angle_deg(double a) noexcept {
  if (a > -180.0 && a <= 180.0) return a;
  double w = std::remainder(a, 360.0);
  if (w <= -180.0) w += 360.0;
  return w;
}

/// Returns the angle equal to `a` modulo 2*pi that is closest to `reference` (radians).
inline double unwrap_near(double a, double reference) noexcept {
  return reference + wrap_angle(a - reference);
}

/// Unwraps a sequence of angles (radians) in place: each sample is replaced by the value equal to it
/// modulo 2*pi that is closest to the previous (already unwrapped) sample, so that steps are in
/// (-pi, pi]. Like numpy.unwrap. Works on any Eigen vector or column/row expression.
template <typename Derived>
void unwrap_in_place(Eigen::DenseBase<Derived>& angles) noexcept {
  for (Eigen::Index i = 1; i < angles.size(); ++i) angles(i) = unwrap_near(angles(i), angles(i - 1));
}

/// Unwraps every column of a (frames x channels) matrix over time (rows), in place.
template <typename Derived>
void unwrap_columns_in_place(Eigen::DenseBase<Derived>& m) noexcept {
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    for (Eigen::Index r = 1; r < m.rows(); ++r) m(r, c) = unwrap_near(m(r, c), m(r - 1, c));
  }
}

/// An Euler axis sequence (0 = X, 1 = Y, 2 = Z), intrinsic: R = R_axes[0] * R_axes[1] * R_axes[2].
/// Consecutive axes must differ; axes[0] == axes[2] is a proper Euler sequence (e.g. ZXZ), otherwise
/// Tait-Bryan (e.g. ZYX).
struct EulerOrder {
  std::array<int, 3> axes{2, 1, 0};

  static constexpr EulerOrder zyx() noexcept { return EulerOrder{{2, 1, 0}}; }
  static constexpr EulerOrder xyz() noexcept { return EulerOrder{{0, 1, 2}}; }

  bool valid() const noexcept {
    for (int a : axes) {
      if (a < 0 || a > 2) return false;
    }
    return axes[0] != axes[1] && axes[1] != axes[2];
  }
  bool is_tait_bryan() const noexcept { return axes[0] != axes[2]; }
  /// "ZYX" etc.
  std::string to_string() const {
    std::string s(3, '?');
    for (int i = 0; i < 3; ++i)
      s[static_cast<std::size_t>(i)] = static_cast<char>('X' + axes[static_cast<std::size_t>(i)]);
    return s;
  }
  friend bool operator==(const EulerOrder& a, const EulerOrder& b) noexcept { return a.axes == b.axes; }
  friend bool operator!=(const EulerOrder& a, const EulerOrder& b) noexcept { return !(a == b); }
};

/// Parses "ZYX", "zxy", "XYX", ... Throws InvalidArgument naming the text otherwise.
inline EulerOrder parse_euler_order(std::string_view text) {
  EulerOrder order;
  bool ok = text.size() == 3;
  for (std::size_t i = 0; ok && i < 3; ++i) {
    const char c = text[i];
    if (c == 'X' || c == 'x') {
      order.axes[i] = 0;
    } else if (c == 'Y' || c == 'y') {
      order.axes[i] = 1;
    } else if (c == 'Z' || c == 'z') {
      order.axes[i] = 2;
    } else {
      ok = false;
    }
  }
  if (!ok || !order.valid()) {
    throw InvalidArgument("Euler order '" + std::string(text) +
                          "': expected three axis letters from X/Y/Z with no two consecutive equal "
                          "(e.g. ZYX, ZXY, XYZ, ZXZ)");
  }
  return order;
}

/// Unit vector of axis 0/1/2.
inline Eigen::Vector3d unit_axis(int axis) noexcept {
  return Eigen::Vector3d::Unit(axis);
}

/// Rotation by `angle` radians about coordinate axis 0/1/2.
inline Eigen::Quaterniond axis_rotation(int axis, double angle) noexcept {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, unit_axis(axis)));
}

/// R = R_a0(angles[0]) * R_a1(angles[1]) * R_a2(angles[2]) (radians).
inline Eigen::Quaterniond euler_to_quaternion(const Eigen::Vector3d& angles,
                                              const EulerOrder& order) noexcept {
  return axis_rotation(order.axes[0], angles[0]) * axis_rotation(order.axes[1], angles[1]) *
         axis_rotation(order.axes[2], angles[2]);
}

inline Eigen::Matrix3d euler_to_matrix(const Eigen::Vector3d& angles, const EulerOrder& order) noexcept {
  return euler_to_quaternion(angles, order).toRotationMatrix();
}

/// Decomposes a rotation matrix into Euler angles of the given sequence (radians).
///
/// Tait-Bryan (i, j, k distinct): a1 in [-pi/2, pi/2], a0 and a2 in (-pi, pi]. Proper Euler (i, j, i):
/// a1 in [0, pi]. At gimbal lock (a1 = +-pi/2 resp. 0/pi) only a0 +- a2 is defined: a2 is set to 0.
/// The other solution of a Tait-Bryan sequence is (a0 + pi, pi - a1, a2 + pi); see
/// euler_closest_to() for picking the one nearest a previous frame.
inline Eigen::Vector3d matrix_to_euler(const Eigen::Matrix3d& r, const EulerOrder& order) noexcept {
  const int i = order.axes[0];
  const int j = order.axes[1];
  // Parity: +1 when (i, j, k) is a cyclic permutation of (0, 1, 2).
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  Eigen::Vector3d out;
  constexpr double kLock = 1e-10;
  if (order.is_tait_bryan()) {
    const int k = order.axes[2];
    // R(i,k) = s * sin(a1); R(j,k) = -s cos a1 sin a0; R(k,k) = cos a1 cos a0;
    // R(i,j) = -s cos a1 sin a2; R(i,i) = cos a1 cos a2.
    const double sin1 = std::clamp(s * r(i, k), -1.0, 1.0);
    const double cos1 = std::hypot(r(i, i), r(i, j));
    out[1] = std::atan2(sin1, cos1);
    if (cos1 > kLock) {
      out[0] = std::atan2(-s * r(j, k), r(k, k));
      out[2] = std::atan2(-s * r(i, j), r(i, i));
    } else {
      // Gimbal lock: R = R_i(a0) R_j(+-90) with a2 = 0, so the second column (axis j) of R is
      // R_i(a0) e_j: R(j, j) = cos a0, R(k, j) = s sin a0.
      out[0] = std::atan2(s * r(k, j), r(j, j));
      out[2] = 0.0;
    }
  } else {
    const int k = 3 - i - j;
    // R(i,i) = cos a1; R(i,j) = sin a1 sin a2; R(i,k) = s sin a1 cos a2;
    // R(j,i) = sin a0 sin a1; R(k,i) = -s cos a0 sin a1.
    const double cos1 = std::clamp(r(i, i), -1.0, 1.0);
    const double sin1 = std::hypot(r(i, j), r(i, k));
    out[1] = std::atan2(sin1, cos1);
    if (sin1 > kLock) {
      out[0] = std::atan2(r(j, i), -s * r(k, i));
      out[2] = std::atan2(r(i, j), s * r(i, k));
    } else {
      // a1 = 0 or pi: R = R_i(a0 +- a2) R_j(a1); with a2 = 0 read a0 from the (j, k) block.
      out[0] = std::atan2(s * r(k, j), r(j, j));
      out[2] = 0.0;
    }
  }
  for (int n = 0; n < 3; ++n) out[n] = wrap_angle(out[n]);
  return out;
}

inline Eigen::Vector3d quaternion_to_euler(const Eigen::Quaterniond& q, const EulerOrder& order) noexcept {
  return matrix_to_euler(q.normalized().toRotationMatrix(), order);
}

/// Of the two Euler solutions for `q` (Tait-Bryan: (a0, a1, a2) and (a0 + pi, pi - a1, a2 + pi);
/// proper Euler: (a0 + pi, -a1, a2 + pi)), each angle shifted by multiples of 2*pi, returns the one
/// closest (sum of squared differences) to `previous`. Use it to keep decomposed trajectories
/// continuous over time (near gimbal lock the principal solution flips).
inline Eigen::Vector3d euler_closest_to(const Eigen::Quaterniond& q, const EulerOrder& order,
                                        const Eigen::Vector3d& previous) noexcept {
  const Eigen::Vector3d a = quaternion_to_euler(q, order);
  Eigen::Vector3d b;
  if (order.is_tait_bryan()) {
    b = Eigen::Vector3d(a[0] + kPi, kPi - a[1], a[2] + kPi);
  } else {
    b = Eigen::Vector3d(a[0] + kPi, -a[1], a[2] + kPi);
  }
  Eigen::Vector3d best;
  double best_d = 0.0;
  bool first = true;
  for (const Eigen::Vector3d* cand : {&a, static_cast<const Eigen::Vector3d*>(&b)}) {
    Eigen::Vector3d c;
    for (int n = 0; n < 3; ++n) c[n] = unwrap_near((*cand)[n], previous[n]);
    const double d = (c - previous).squaredNorm();
    if (first || d < best_d) {
      best = c;
      best_d = d;
      first = false;
    }
  }
  return best;
}

/// Yaw-pitch-roll (Z-Y'-X'' intrinsic, radians) of an orientation, as orientation sensors report.
inline Eigen::Vector3d quaternion_to_ypr(const Eigen::Quaterniond& q) noexcept {
  return quaternion_to_euler(q, EulerOrder::zyx());
}
inline Eigen::Quaterniond ypr_to_quaternion(double yaw, double pitch, double roll) noexcept {
  return euler_to_quaternion(Eigen::Vector3d(yaw, pitch, roll), EulerOrder::zyx());
}

}  // namespace imupose
