// Yaw/pitch/roll from one input report of a HID Sensor orientation collection (hid_descriptor.hpp
// locates the fields). Pure, noexcept and allocation-free: it runs for every report.
//
// Per representation (HidSensorLayout::Representation), values are logical value × 10^unit exponent:
//  - quaternion: HID order X, Y, Z, W (HID Sensor Usages, "Orientation Quaternion"); firmware that
//    sends W first is read with `quaternion_wxyz`. Normalised, so any fixed-point scale works.
//  - rotation matrix: nine values M11, M12, M13, M21, ..., M33 (row-major), the matrix of the same
//    rotation the quaternion describes (sensor frame → world frame). Turned into a quaternion and
//    normalised, so a matrix with quantised entries gives the nearest orientation.
//  - tilt: tilt X, Y, Z are the rotations about the sensor's x, y, z axes: roll = tilt X,
//    pitch = tilt Y, yaw = tilt Z, in degrees unless the field's unit is radians. Windows names tilt X
//    "pitch" and tilt Y "roll" (its device frame has y forward): `tilt_windows_axes` swaps the two.
// Orientations come out as Z-Y'-X'' intrinsic yaw, pitch, roll in radians (angles.hpp).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "imupose/core/angles.hpp"
#include "imupose/sensors/hid_descriptor.hpp"

namespace imupose {

struct HidOrientationOptions {
  bool quaternion_wxyz = false;    ///< the device sends W, X, Y, Z instead of HID's X, Y, Z, W
  bool tilt_windows_axes = false;  ///< tilt X = pitch, tilt Y = roll
};

/// Reads the orientation of sensor `s` from report data `data` (`size` bytes after the report-id byte).
/// False when a value lies outside the buffer or the orientation is degenerate (all zero, not finite).
inline bool read_hid_orientation(const HidSensorLayout& s, const std::uint8_t* data, std::size_t size,
                                 const HidOrientationOptions& options, Eigen::Vector3d& ypr) noexcept {
  using Rep = HidSensorLayout::Representation;
  if (s.representation == Rep::kTilt) {
    double t[3];
    for (int k = 0; k < 3; ++k) {
      if (!s.tilt[k].read(data, size, t[k]) || !std::isfinite(t[k])) return false;
      if (s.tilt[k].unit != hid_sensor::kUnitRadians) t[k] = deg_to_rad(t[k]);
    }
    const double roll = options.tilt_windows_axes ? t[1] : t[0];
    const double pitch = options.tilt_windows_axes ? t[0] : t[1];
    ypr = Eigen::Vector3d(wrap_angle(t[2]), pitch, wrap_angle(roll));
    return true;
  }
  Eigen::Quaterniond q;
  if (s.representation == Rep::kQuaternion) {
    double v[4];
    for (int k = 0; k < 4; ++k)
      if (!s.quaternion[k].read(data, size, v[k])) return false;
    q = options.quaternion_wxyz ? Eigen::Quaterniond(v[0], v[1], v[2], v[3])
                                : Eigen::Quaterniond(v[3], v[0], v[1], v[2]);
  } else {
    Eigen::Matrix3d m;
    for (int k = 0; k < 9; ++k)
      if (!s.rotation_matrix[k].read(data, size, m(k / 3, k % 3))) return false;
    if (!m.allFinite() || !(m.squaredNorm() > 1e-6)) return false;
    q = Eigen::Quaterniond(m);
  }
  const double n2 = q.squaredNorm();
  if (!(n2 > 1e-6) || !std::isfinite(n2)) return false;
  ypr = quaternion_to_ypr(q);
  return true;
}

}  // namespace imupose
