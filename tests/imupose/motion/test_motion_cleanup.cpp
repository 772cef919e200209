// Clean-up: leading reference-pose/degenerate frames, frame ranges, resampling (slerp, linear).
#include "imupose/motion/motion_cleanup.hpp"

#include <gtest/gtest.h>

#include "imupose/motion/kinematics.hpp"

namespace imupose {
namespace {

constexpr double kDeg = kPi / 180.0;

// root (Xpos Ypos Zpos Zrot Yrot Xrot) -> child (Zrot Xrot Yrot, offset (0,1,0)): 9 channels.
Motion make_motion(int frames, double frame_time) {
  Motion m;
  Joint root;
  root.name = "root";
  root.channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition,
                   ChannelType::kZrotation, ChannelType::kYrotation, ChannelType::kXrotation};
  m.skeleton.add_joint(root);
  Joint child;
  child.name = "child";
  child.parent = 0;
  child.offset = Eigen::Vector3d(0, 1, 0);
  child.channels = {ChannelType::kZrotation, ChannelType::kXrotation, ChannelType::kYrotation};
  m.skeleton.add_joint(child);
  m.frame_time = frame_time;
  m.frames.resize(frames, 9);
  for (int f = 0; f < frames; ++f) {
    const double t = f * frame_time;
    // Captured-like: no exact zeros (the clock starts at 0.37 s).
    const double u = t + 0.37;
    m.frames.row(f) << 1.0 + t, 0.9, -2.0 * u, 0.3 * std::sin(u), 0.2 + 0.1 * t, -0.1, 0.5 * u, 0.05,
        0.02 * u;
  }
  return m;
}

TEST(MotionCleanup, DetectsReferencePoseAndDegenerateFrames) {
  Motion m = make_motion(20, 1.0 / 120);
  // Frame 0: a CMU-style reference pose (root at frame 1's position, rotations 0 except a few round values).
  m.frames.row(0) << m.frames(2, 0), m.frames(2, 1), m.frames(2, 2), 0, 0, 0, 21 * kDeg, 0, 0;
  // Frame 1: degenerate (all channels zero).
  m.frames.row(1).setZero();
  EXPECT_EQ(count_leading_non_motion_frames(m), 2);
  int dropped = -1;
  const Motion c = drop_leading_non_motion_frames(m, {}, &dropped);
  EXPECT_EQ(dropped, 2);
  EXPECT_EQ(c.num_frames(), 18);
  EXPECT_EQ(c.frames.row(0), m.frames.row(2));
  EXPECT_DOUBLE_EQ(zero_fraction_of_active_channels(m, 1), 1.0);
  EXPECT_NEAR(zero_fraction_of_active_channels(m, 0), 5.0 / 9.0, 1e-12);
}

TEST(MotionCleanup, KeepsRealMotionAndStaticChannels) {
  Motion m = make_motion(10, 1.0 / 30);
  m.frames.col(5).setZero();  // a channel that never moves is not "active": its zeros do not count
  EXPECT_EQ(count_leading_non_motion_frames(m), 0);
  EXPECT_DOUBLE_EQ(zero_fraction_of_active_channels(m, 0), 0.0);
  // A frame with one exact zero among active channels is still motion.
  m.frames(0, 3) = 0.0;
  EXPECT_EQ(count_leading_non_motion_frames(m), 0);
  // Never drops the whole take, and respects max_frames.
  Motion z = make_motion(3, 1.0 / 30);
  z.frames.setZero();
  EXPECT_EQ(count_leading_non_motion_frames(z), 0);  // nothing is active anywhere
  Motion zz = make_motion(6, 1.0 / 30);
  zz.frames.topRows(4).setZero();
  EXPECT_EQ(count_leading_non_motion_frames(zz), 4);
  LeadingFrameOptions o;
  o.max_frames = 1;
  EXPECT_EQ(count_leading_non_motion_frames(zz, o), 1);
}

TEST(MotionCleanup, SelectFrames) {
  const Motion m = make_motion(10, 0.1);
  const Motion s = select_frames(m, 3, 4);
  EXPECT_EQ(s.num_frames(), 4);
  EXPECT_EQ(s.frames.row(0), m.frames.row(3));
  EXPECT_EQ(select_frames(m, 7).num_frames(), 3);
  EXPECT_THROW(select_frames(m, 8, 3), InvalidArgument);
  EXPECT_THROW(select_frames(m, -1, 2), InvalidArgument);
}

TEST(MotionCleanup, ResampleLinearPositionsAndFrameCount) {
  const Motion m = make_motion(121, 1.0 / 120);  // exactly 1 s
  const Motion r = resample(m, 30.0);
  EXPECT_EQ(r.num_frames(), 31);
  EXPECT_DOUBLE_EQ(r.frame_time, 1.0 / 30);
  for (int k = 0; k < r.num_frames(); ++k) {
    const double t = k / 30.0;
    EXPECT_NEAR(r.frames(k, 0), 1.0 + t, 1e-9);
    EXPECT_NEAR(r.frames(k, 2), -2.0 * (t + 0.37), 1e-9);
    // Child angles are linear in time and small: slerp + re-decomposition must reproduce them closely.
    EXPECT_NEAR(r.frames(k, 6), 0.5 * (t + 0.37), 1e-5);
  }
  // Upsampling 120 -> 240 Hz keeps the original samples at even output frames.
  const Motion u = resample(m, 240.0);
  EXPECT_EQ(u.num_frames(), 241);
  EXPECT_NEAR(u.frames(10, 3), m.frames(5, 3), 1e-9);
  EXPECT_THROW(resample(m, 0.0), InvalidArgument);
}

TEST(MotionCleanup, ResampleSlerpsJointRotations) {
  // Two frames 1 s apart: the child turns from 0 to 120 deg about X (Xrotation is its 2nd channel),
  // while its Z channel goes 0 -> 90 deg. Halfway the rotation must be the slerp midpoint, not the
  // Euler-average.
  Motion m = make_motion(2, 1.0);
  m.frames.row(0) << 0, 0, 0, 0, 0, 0, 0, 0, 0;
  m.frames.row(1) << 0, 0, 0, 0, 0, 0, 90 * kDeg, 120 * kDeg, 0;
  const Motion r = resample(m, 2.0);
  ASSERT_EQ(r.num_frames(), 3);
  const EulerOrder zxy = parse_euler_order("ZXY");
  const Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond q1 = euler_to_quaternion(Eigen::Vector3d(90 * kDeg, 120 * kDeg, 0), zxy);
  const Eigen::Quaterniond mid = q0.slerp(0.5, q1);
  const Eigen::Vector3d got(r.frames(1, 6), r.frames(1, 7), r.frames(1, 8));
  EXPECT_NEAR(euler_to_quaternion(got, zxy).angularDistance(mid), 0.0, 1e-9);
  EXPECT_GT(euler_to_quaternion(Eigen::Vector3d(45 * kDeg, 60 * kDeg, 0), zxy).angularDistance(mid), 1e-3);
  // End frame exact.
  EXPECT_NEAR(r.frames(2, 6), 90 * kDeg, 1e-9);
  EXPECT_NEAR(r.frames(2, 7), 120 * kDeg, 1e-9);
}

TEST(MotionCleanup, ResampleAcrossWrapHasNoJump) {
  // Channel goes 170 deg -> -170 deg (= 190 deg): the midpoint is 180, not 0.
  Motion m = make_motion(2, 1.0);
  m.frames.row(0) << 0, 0, 0, 170 * kDeg, 0, 0, 0, 0, 0;
  m.frames.row(1) << 0, 0, 0, -170 * kDeg, 0, 0, 0, 0, 0;
  const Motion r = resample(m, 2.0);
  EXPECT_NEAR(std::abs(wrap_angle(r.frames(1, 3))), kPi, 1e-9);
  // FK of the resampled midpoint equals FK of the slerped rotation.
  const ForwardKinematics fk(m.skeleton);
  const Pose p = fk.compute(r, 1);
  EXPECT_NEAR(p.local_rotation[0].angularDistance(
                  Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()))),
              0.0, 1e-9);
}

}  // namespace
}  // namespace imupose
