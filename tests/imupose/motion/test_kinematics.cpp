// Forward kinematics on hand-built skeletons with known answers, Y-up -> Z-up conversion, position
// channels replacing OFFSETs, End Sites.
#include "imupose/motion/kinematics.hpp"

#include <gtest/gtest.h>

namespace imupose {
namespace {

constexpr double kDeg = kPi / 180.0;

// base (6 channels ZYX) -> tip (offset (1,0,0), 3 channels ZYX) -> End Site (0.5,0,0)
Skeleton two_joint_chain() {
  Skeleton s;
  Joint base;
  base.name = "base";
  base.channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition,
                   ChannelType::kZrotation, ChannelType::kYrotation, ChannelType::kXrotation};
  s.add_joint(base);
  Joint tip;
  tip.name = "tip";
  tip.parent = 0;
  tip.offset = Eigen::Vector3d(1, 0, 0);
  tip.channels = {ChannelType::kZrotation, ChannelType::kYrotation, ChannelType::kXrotation};
  const int t = s.add_joint(tip);
  s.add_end_site(t, Eigen::Vector3d(0.5, 0, 0));
  return s;
}

Eigen::VectorXd frame(std::initializer_list<double> v) {
  Eigen::VectorXd f(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) f[i++] = x;
  return f;
}

TEST(Kinematics, ZUpChainRotated90AboutZ) {
  const ForwardKinematics fk(two_joint_chain(), KinematicsOptions{UpAxis::kZ});
  const Pose p = fk.compute(frame({0, 0, 0, 90 * kDeg, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(p.global_position[0].isZero(1e-12));
  EXPECT_TRUE(p.global_position[1].isApprox(Eigen::Vector3d(0, 1, 0), 1e-12))
      << p.global_position[1].transpose();
  EXPECT_TRUE(fk.end_site_position(p, 1).isApprox(Eigen::Vector3d(0, 1.5, 0), 1e-12));
  // The child has no rotation of its own: same global orientation as the base.
  EXPECT_TRUE(p.global_rotation[1].isApprox(p.global_rotation[0], 1e-12));
  EXPECT_TRUE((p.global_rotation[1] * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

TEST(Kinematics, ChannelOrderIsCompositionOrder) {
  // base rotation Z=90 then (intrinsic) Y=90: local x -> world... R = Rz(90) Ry(90): x -> Rz(90)(0,0,-1) =
  // (0,0,-1)
  const ForwardKinematics fk(two_joint_chain(), KinematicsOptions{UpAxis::kZ});
  const Pose p = fk.compute(frame({0, 0, 0, 90 * kDeg, 90 * kDeg, 0, 0, 0, 0}));
  EXPECT_TRUE(p.global_position[1].isApprox(Eigen::Vector3d(0, 0, -1), 1e-12))
      << p.global_position[1].transpose();
  // Elbow-like: base Z=90, tip Z=90 -> the End Site points along -X from the tip at (0,1,0).
  const Pose q = fk.compute(frame({0, 0, 0, 90 * kDeg, 0, 0, 90 * kDeg, 0, 0}));
  EXPECT_TRUE(fk.end_site_position(q, 1).isApprox(Eigen::Vector3d(-0.5, 1, 0), 1e-12));
  EXPECT_TRUE(q.local_rotation[1].isApprox(
      Eigen::Quaterniond(Eigen::AngleAxisd(90 * kDeg, Eigen::Vector3d::UnitZ())), 1e-12));
}

TEST(Kinematics, YUpFileIsTurnedIntoZUpWorld) {
  // In a Y-up file a chain pointing up (+Y) must point up (+Z) in the world, and file +Z maps to -Y.
  Skeleton s;
  Joint root;
  root.name = "root";
  root.channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition,
                   ChannelType::kZrotation};
  s.add_joint(root);
  Joint up;
  up.name = "up";
  up.parent = 0;
  up.offset = Eigen::Vector3d(0, 2, 0);
  s.add_joint(up);
  Joint fwd;
  fwd.name = "fwd";
  fwd.parent = 0;
  fwd.offset = Eigen::Vector3d(0, 0, 3);
  s.add_joint(fwd);
  const ForwardKinematics fk(s);  // default: Y-up file
  const Pose p = fk.compute(frame({1, 2, 3, 0}));
  EXPECT_TRUE(p.global_position[0].isApprox(Eigen::Vector3d(1, -3, 2), 1e-12));
  EXPECT_TRUE((p.global_position[1] - p.global_position[0]).isApprox(Eigen::Vector3d(0, 0, 2), 1e-12));
  EXPECT_TRUE((p.global_position[2] - p.global_position[0]).isApprox(Eigen::Vector3d(0, -3, 0), 1e-12));
  // Right-handed: the world rotation is proper.
  EXPECT_NEAR(fk.world_from_file().toRotationMatrix().determinant(), 1.0, 1e-12);
  // A 90 deg file-Z rotation of the root (about the file's forward-horizontal axis) tips "up" to -X.
  const Pose q = fk.compute(frame({0, 0, 0, 90 * kDeg}));
  EXPECT_TRUE(q.global_position[1].isApprox(Eigen::Vector3d(-2, 0, 0), 1e-12))
      << q.global_position[1].transpose();
}

TEST(Kinematics, PositionChannelsReplaceOffsetAxes) {
  Skeleton s;
  Joint root;
  root.name = "root";
  root.offset = Eigen::Vector3d(100, 100, 100);  // ignored on axes that have a position channel
  root.channels = {ChannelType::kYposition, ChannelType::kXrotation};
  s.add_joint(root);
  const ForwardKinematics fk(s, KinematicsOptions{UpAxis::kZ});
  const Pose p = fk.compute(frame({5, 0}));
  EXPECT_TRUE(p.global_position[0].isApprox(Eigen::Vector3d(100, 5, 100), 1e-12));
}

TEST(Kinematics, ThreeJointChainMatchesHandComputation) {
  // shoulder at origin, elbow 0.3 along x, wrist 0.25 along x; shoulder Z=30 deg, elbow Y=-90 deg
  Skeleton s;
  Joint a;
  a.name = "shoulder";
  a.channels = {ChannelType::kZrotation, ChannelType::kXrotation, ChannelType::kYrotation};
  s.add_joint(a);
  Joint b = a;
  b.name = "elbow";
  b.parent = 0;
  b.offset = Eigen::Vector3d(0.3, 0, 0);
  s.add_joint(b);
  Joint c;
  c.name = "wrist";
  c.parent = 1;
  c.offset = Eigen::Vector3d(0.25, 0, 0);
  s.add_joint(c);
  const ForwardKinematics fk(s, KinematicsOptions{UpAxis::kZ});
  const Pose p = fk.compute(frame({30 * kDeg, 0, 0, 0, 0, -90 * kDeg}));
  const Eigen::Vector3d elbow(0.3 * std::cos(30 * kDeg), 0.3 * std::sin(30 * kDeg), 0);
  EXPECT_TRUE(p.global_position[1].isApprox(elbow, 1e-12));
  // Ry(-90) maps x to +z; the Z rotation of the parent leaves z alone.
  EXPECT_TRUE(p.global_position[2].isApprox(elbow + Eigen::Vector3d(0, 0, 0.25), 1e-12))
      << p.global_position[2].transpose();
}

TEST(Kinematics, MotionHelpersAndErrors) {
  Motion m;
  m.skeleton = two_joint_chain();
  m.frames = Motion::Frames::Zero(3, 9);
  m.frames(2, 3) = 90 * kDeg;
  m.frame_time = 1.0 / 30;
  const ForwardKinematics fk(m.skeleton, KinematicsOptions{UpAxis::kZ});
  const auto all = fk.compute_all(m);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_TRUE(all[0].global_position[1].isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  EXPECT_TRUE(all[2].global_position[1].isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  EXPECT_TRUE(fk.compute(m, 2).global_position[1].isApprox(all[2].global_position[1]));
  EXPECT_THROW(fk.compute(m, 3), InvalidArgument);
  EXPECT_THROW(fk.compute(Eigen::VectorXd::Zero(4)), InvalidArgument);
}

TEST(Kinematics, FileFromDiskKnownAnswer) {
  const Motion m = load_bvh(std::string(IMUPOSE_SOURCE_DIR) + "/tests/data/bvh/two_joint_zup.bvh");
  const ForwardKinematics fk(m.skeleton, KinematicsOptions{UpAxis::kZ});
  const Pose p = fk.compute(m, 1);
  EXPECT_TRUE(p.global_position[1].isApprox(Eigen::Vector3d(1, 3, 3), 1e-12))
      << p.global_position[1].transpose();
  EXPECT_TRUE(fk.end_site_position(p, 1).isApprox(Eigen::Vector3d(1, 3.5, 3), 1e-12));
}

}  // namespace
}  // namespace imupose
