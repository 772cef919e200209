// Body model structure checks and joint-angle extraction: identity with channels for world-aligned
// frames, heading invariance of the pelvis tilt, invariance to Maya-style joint frames given the
// reference pose, multi-joint spans, continuity over time, reference-pose estimation.
#include "imupose/motion/body_model.hpp"

#include <random>

#include "support/synthetic_body.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace imupose {
namespace {

using ::testing::HasSubstr;

using test_support::kDeg;
using test_support::kZyx;
using test_support::make_model;
using test_support::make_skeleton;
using test_support::random_motion;

TEST(BodyModel, StructureChecks) {
  BodyModel m = make_model();
  EXPECT_EQ(m.num_dofs(), 35);
  EXPECT_TRUE(m.problems().empty());
  EXPECT_EQ(m.dof_names().size(), 35u);
  EXPECT_EQ(m.dof_chains()[0], Chain::kTorso);
  EXPECT_EQ(m.dof_chains()[11], Chain::kLeftArm);
  m.joints[1].dofs.pop_back();
  ASSERT_FALSE(m.problems().empty());
  EXPECT_THAT(m.problems()[0], HasSubstr("has 34 dofs; expected exactly 35"));
  m = make_model();
  m.joints[1].dofs[1].component = 0;
  EXPECT_THAT(m.problems()[0], HasSubstr("uses component 0 twice"));
  EXPECT_THROW(JointAngleExtractor(m, make_skeleton()), InvalidArgument);
  EXPECT_EQ(chain_group(Chain::kRightArm), ChainGroup::kArms);
  EXPECT_EQ(parse_chain("left_leg"), Chain::kLeftLeg);
  EXPECT_FALSE(parse_chain("tail").has_value());
}

TEST(BodyModel, MissingJointsAreAllListed) {
  Skeleton s;
  Joint root;
  root.name = "pelvis";
  root.channels = kZyx;
  s.add_joint(root);
  const BodyModel m = make_model();
  EXPECT_FALSE(m.fits(s));
  try {
    JointAngleExtractor ex(m, s);
    ADD_FAILURE();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("'spine1'"));
    EXPECT_THAT(e.what(), HasSubstr("'r_ank'"));
  }
  EXPECT_TRUE(m.fits(make_skeleton()));
}

TEST(BodyModel, WorldAlignedFramesGiveTheChannelAngles) {
  const Skeleton s = make_skeleton();
  const Motion m = random_motion(s, 20, 1);
  const Eigen::MatrixXd a = extract_joint_angles(make_model(), m);
  ASSERT_EQ(a.rows(), 20);
  ASSERT_EQ(a.cols(), 35);
  const int sp = s.joint(s.joint_index("spine1")).first_channel;
  const int kn = s.joint(s.joint_index("l_knee")).first_channel;
  for (int f = 0; f < 20; ++f) {
    EXPECT_NEAR(a(f, 2), m.frames(f, sp), 1e-9);      // lower_spine Z
    EXPECT_NEAR(a(f, 4), m.frames(f, sp + 2), 1e-9);  // lower_spine X
    EXPECT_NEAR(a(f, 11 + 6 + 3), m.frames(f, kn + 2), 1e-9) << "left knee X";
  }
}

TEST(BodyModel, MultiJointSpanIsTheCompositeRotation) {
  const Skeleton s = make_skeleton();
  Motion m = random_motion(s, 1, 2);
  const ForwardKinematics fk(s);
  const Pose p = fk.compute(m, 0);
  const JointAngleExtractor ex(make_model(), s);
  const Eigen::Quaterniond a = ex.anatomical_rotation(p, 3, fk.world_from_file());
  const Eigen::Quaterniond expect = p.local_rotation[static_cast<std::size_t>(s.joint_index("neck1"))] *
                                    p.local_rotation[static_cast<std::size_t>(s.joint_index("neck2"))];
  EXPECT_NEAR(a.angularDistance(expect), 0.0, 1e-12);
}

TEST(BodyModel, PelvisTiltIgnoresHeading) {
  const Skeleton s = make_skeleton();
  Motion m = random_motion(s, 2, 3);
  // Frame 1 = frame 0 turned about the vertical (file Y) by 130 deg: rotate the root's rotation.
  const EulerOrder zyx = EulerOrder::zyx();
  const Eigen::Vector3d r0(m.frames(0, 3), m.frames(0, 4), m.frames(0, 5));
  const Eigen::Quaterniond turned =
      Eigen::Quaterniond(Eigen::AngleAxisd(130 * kDeg, Eigen::Vector3d::UnitY())) *
      euler_to_quaternion(r0, zyx);
  m.frames.row(1) = m.frames.row(0);
  m.frames.block(1, 3, 1, 3) = quaternion_to_euler(turned, zyx).transpose();
  const JointAngleExtractor ex(make_model(), s);
  const ForwardKinematics fk(s);
  Eigen::VectorXd a0(35);
  Eigen::VectorXd a1(35);
  ex.extract_frame(fk.compute(m, 0), fk.world_from_file(), a0);
  ex.extract_frame(fk.compute(m, 1), fk.world_from_file(), a1);
  EXPECT_NEAR(a0[0], a1[0], 1e-9);
  EXPECT_NEAR(a0[1], a1[1], 1e-9);
  EXPECT_TRUE(a0.isApprox(a1, 1e-9));  // every other dof is relative to a parent: also unchanged
}

TEST(BodyModel, MayaStyleFramesWithReferencePoseGiveTheSameAngles) {
  // Same motion, but every joint frame rotated by a constant C_j (bones no longer along world
  // axes, zero pose no longer the rest pose): L'_j = C_p^-1 L_j C_j, t'_j = C_p^-1 t_j. With the
  // reference pose L0'_j = C_p^-1 C_j (the rest pose expressed in the new frames) the anatomical
  // angles must be those of the world-aligned skeleton.
  const Skeleton s = make_skeleton();
  const Motion m = random_motion(s, 15, 4);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  std::vector<Eigen::Quaterniond> c(static_cast<std::size_t>(s.num_joints()));
  for (auto& q : c) q = euler_to_quaternion(Eigen::Vector3d(u(rng), u(rng) / 2, u(rng)), EulerOrder::zyx());
  Skeleton s2;
  BodyModel model2 = make_model();
  for (int j = 0; j < s.num_joints(); ++j) {
    Joint jj = s.joint(j);
    const int p = jj.parent;
    const Eigen::Quaterniond cp = p < 0 ? Eigen::Quaterniond::Identity() : c[static_cast<std::size_t>(p)];
    jj.offset = cp.conjugate() * jj.offset;
    jj.channels = {ChannelType::kZrotation, ChannelType::kXrotation, ChannelType::kYrotation};  // Maya ZXY
    if (p < 0) {
      jj.channels.insert(jj.channels.begin(),
                         {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition});
    }
    s2.add_joint(jj);
    model2.reference_pose.push_back({jj.name, cp.conjugate() * c[static_cast<std::size_t>(j)]});
  }
  Motion m2;
  m2.skeleton = s2;
  m2.frame_time = m.frame_time;
  m2.frames.resize(m.num_frames(), s2.num_channels());
  const EulerOrder zxy = parse_euler_order("ZXY");
  for (int f = 0; f < m.num_frames(); ++f) {
    for (int j = 0; j < s.num_joints(); ++j) {
      const Joint& a = s.joint(j);
      const Joint& b = s2.joint(j);
      const Eigen::Quaterniond cp =
          a.parent < 0 ? Eigen::Quaterniond::Identity() : c[static_cast<std::size_t>(a.parent)];
      const Eigen::Quaterniond l = joint_local_rotation(a, m.frame(f));
      const Eigen::Vector3d e = quaternion_to_euler(cp.conjugate() * l * c[static_cast<std::size_t>(j)], zxy);
      int k = b.first_channel;
      if (a.parent < 0) {
        for (int n = 0; n < 3; ++n) m2.frames(f, k++) = m.frames(f, a.first_channel + n);
      }
      for (int n = 0; n < 3; ++n) m2.frames(f, k++) = e[n];
    }
  }
  // Sanity: the two skeletons put the joints at the same places.
  const Pose p1 = ForwardKinematics(s).compute(m, 5);
  const Pose p2 = ForwardKinematics(s2).compute(m2, 5);
  ASSERT_TRUE(p1.global_position.back().isApprox(p2.global_position.back(), 1e-9));
  const Eigen::MatrixXd a1 = extract_joint_angles(make_model(), m);
  const Eigen::MatrixXd a2 = extract_joint_angles(model2, m2);
  EXPECT_LT((a1 - a2).cwiseAbs().maxCoeff(), 1e-8);
  // Without the reference pose the raw angles differ grossly.
  EXPECT_GT((a1 - extract_joint_angles(make_model(), m2)).cwiseAbs().maxCoeff(), 10 * kDeg);
}

TEST(BodyModel, AnglesAreContinuousThroughWrapAndGimbal) {
  const Skeleton s = make_skeleton();
  Motion m = random_motion(s, 200, 5);
  for (int f = 1; f < 200; ++f) m.frames.row(f) = m.frames.row(0);  // static except the sweeps below
  const int ls = s.joint(s.joint_index("spine1")).first_channel;
  const int kn = s.joint(s.joint_index("l_knee")).first_channel;
  for (int f = 0; f < 200; ++f) {
    // spine1 Y (the middle angle of ZYX) sweeps from 0 to 170 deg: crosses gimbal lock at 90.
    m.frames(f, ls) = 0.3;
    m.frames(f, ls + 1) = 170.0 * kDeg * f / 199;
    m.frames(f, ls + 2) = -0.2;
    // knee X spins 2 full turns.
    m.frames(f, kn + 2) = 4 * kPi * f / 199;
  }
  const Eigen::MatrixXd a = extract_joint_angles(make_model(), m);
  for (int f = 1; f < 200; ++f) {
    ASSERT_LT((a.row(f) - a.row(f - 1)).cwiseAbs().maxCoeff(), 30 * kDeg) << "frame " << f;
  }
  EXPECT_NEAR(a(199, 11 + 6 + 3), 4 * kPi, 1e-6);  // unwrapped, not wrapped back to 0
}

TEST(BodyModel, EstimateReferencePoseTurnsTheBodyToFacePlusZ) {
  const Skeleton s = make_skeleton();
  Motion m = random_motion(s, 10, 6);
  // Root turned so the hips' lateral axis points along file -Z.
  const int j = s.joint_index("l_elb");
  const int e = s.joint(j).first_channel;
  for (int f = 0; f < 10; ++f) {
    m.frames.block(f, 3, 1, 3) << 0.0, 90 * kDeg + 0.01 * f, 0.0;
    m.frames.row(f).segment(e, 3) << 0.2, -0.3, 0.05 * f;  // the elbow turns about its X only
  }
  const std::vector<ReferenceRotation> ref = estimate_reference_pose(m, 0, 10, "l_hip", "r_hip");
  ASSERT_EQ(ref.front().joint, "pelvis");
  ASSERT_EQ(ref.size(), static_cast<std::size_t>(s.num_joints()));
  // With the root reference applied the lateral (l_hip - r_hip) direction is +X.
  const Eigen::Vector3d lat = ref.front().rotation * (s.joint(s.joint_index("l_hip")).offset -
                                                      s.joint(s.joint_index("r_hip")).offset);
  EXPECT_NEAR(lat.normalized().x(), 1.0, 1e-9);
  // Non-root joints: the mean of their local rotations (here the middle of a uniform turn).
  const Eigen::Quaterniond mid =
      joint_local_rotation(s.joint(j), m.frame(0)).slerp(0.5, joint_local_rotation(s.joint(j), m.frame(9)));
  EXPECT_LT(ref[static_cast<std::size_t>(j)].rotation.angularDistance(mid), 1e-9);
}

}  // namespace
}  // namespace imupose
