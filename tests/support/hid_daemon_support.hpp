// Shared by the HID daemon tests (in-process and end to end): an LCM collector for pose_t and
// sensor_frame_t, the frame → offline-estimator check, and helpers to script HID reports.
#pragma once

#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>

#include "imupose/pose_t.hpp"
#include "imupose/sensor_frame_t.hpp"

#include <cstdio>
#include <string>
#include <vector>

#include "imupose/motion/sensor_features.hpp"
#include "support/fake_estimator.hpp"

namespace imupose::test {

struct PoseCollector {
  std::vector<imupose::pose_t> poses;
  std::vector<imupose::sensor_frame_t> frames;
  void on_pose(const lcm::ReceiveBuffer*, const std::string&, const imupose::pose_t* m) {
    poses.push_back(*m);
  }
  void on_frame(const lcm::ReceiveBuffer*, const std::string&, const imupose::sensor_frame_t* m) {
    frames.push_back(*m);
  }
  void subscribe(lcm::LCM& lcm) {
    lcm.subscribe("IMUPOSE_POSE", &PoseCollector::on_pose, this);
    lcm.subscribe("IMUPOSE_SENSORS", &PoseCollector::on_frame, this);
  }
};

/// Per-site yaw/pitch/roll of a published frame as a 3 × num_sites matrix.
inline Eigen::Matrix3Xd frame_ypr(const imupose::sensor_frame_t& f) {
  Eigen::Matrix3Xd ypr(3, f.num_sites);
  for (int s = 0; s < f.num_sites; ++s) {
    const auto k = static_cast<std::size_t>(s);
    ypr.col(s) = Eigen::Vector3d(f.yaw[k], f.pitch[k], f.roll[k]);
  }
  return ypr;
}

/// Every pose equals the offline fake estimator (pitch/roll features) on the frame published with it.
inline void expect_poses_equal_offline(const PoseCollector& got, int sites) {
  ASSERT_EQ(got.poses.size(), got.frames.size());
  FakeEstimator offline(sites, FeatureRepresentation::kPitchRoll, "offline");
  server::PoseOutput out = offline.make_output();
  SensorFeatures features(FeatureRepresentation::kPitchRoll, sites);
  Eigen::VectorXd x(features.dimension());
  for (std::size_t k = 0; k < got.poses.size(); ++k) {
    const auto& p = got.poses[k];
    ASSERT_EQ(p.seq, got.frames[k].seq);
    features.compute(frame_ypr(got.frames[k]), x);
    offline.compute(x, out);
    ASSERT_EQ(p.num_joints, out.mean.size());
    for (int j = 0; j < p.num_joints; ++j)
      ASSERT_EQ(p.joint_angles[static_cast<std::size_t>(j)], out.mean(j)) << "frame " << k << " joint " << j;
    ASSERT_EQ(p.variance[0], out.variance(0)) << "frame " << k;
    ASSERT_EQ(p.frame_class, out.frame_class) << "frame " << k;
  }
}

/// Smooth test motion of site s at step i (radians).
inline Eigen::Vector3d test_motion(int s, int i) {
  return {0.3 * std::sin(0.05 * i + s), 0.4 * std::sin(0.07 * i + 0.5 * s), 0.5 * std::cos(0.04 * i - s)};
}

inline std::string to_hex(const std::vector<std::uint8_t>& b) {
  std::string s;
  char buf[3];
  for (auto v : b) {
    std::snprintf(buf, sizeof buf, "%02x", v);
    s += buf;
  }
  return s;
}

}  // namespace imupose::test
