// Body skeleton: measured from a skeleton and body model, angles -> joint positions agree with the
// library's ForwardKinematics (of the original motion when it moves only in the model's dofs, and of
// the exported BVH motion always), and the exported motion's angles read back through the body model.
#include "imupose/motion/body_skeleton.hpp"

#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/synthetic_body.hpp"

namespace imupose {
namespace {

using test_support::kDeg;
using test_support::make_model;
using test_support::make_skeleton;
using ::testing::HasSubstr;

Eigen::MatrixXd random_angles(int frames, int dofs, unsigned seed, double amplitude = 40 * kDeg) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  Eigen::VectorXd base(dofs);
  Eigen::VectorXd rate(dofs);
  for (int d = 0; d < dofs; ++d) {
    base[d] = u(rng);
    rate[d] = 0.05 * u(rng);
  }
  Eigen::MatrixXd a(frames, dofs);
  for (int f = 0; f < frames; ++f) a.row(f) = (base + f * rate).transpose();
  return a;
}

// The synthetic skeleton with Maya-style frames: every joint frame turned by a random constant C_j,
// L'_j = C_p^-1 L_j C_j, t'_j = C_p^-1 t_j, and the reference pose L0'_j = C_p^-1 C_j.
struct TurnedBody {
  Skeleton skeleton;
  BodyModel model;
};
TurnedBody turned_body(unsigned seed) {
  const Skeleton s = make_skeleton();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  std::vector<Eigen::Quaterniond> c(static_cast<std::size_t>(s.num_joints()));
  for (auto& q : c) q = euler_to_quaternion(Eigen::Vector3d(u(rng), u(rng) / 2, u(rng)), EulerOrder::zyx());
  TurnedBody out;
  out.model = make_model();
  for (int j = 0; j < s.num_joints(); ++j) {
    Joint joint = s.joint(j);
    const Eigen::Quaterniond cp =
        joint.parent < 0 ? Eigen::Quaterniond::Identity() : c[static_cast<std::size_t>(joint.parent)];
    joint.offset = cp.conjugate() * joint.offset;
    out.skeleton.add_joint(joint);
    out.model.reference_pose.push_back({joint.name, (cp.conjugate() * c[static_cast<std::size_t>(j)])});
  }
  out.skeleton.add_end_site(out.skeleton.joint_index("l_wri"), Eigen::Vector3d(0.1, 0.02, -0.03));
  return out;
}

TEST(BodySkeleton, MeasuredFromTheSkeletonAndBodyModel) {
  const TurnedBody t = turned_body(3);
  const BodySkeleton b = make_body_skeleton(t.model, t.skeleton);
  EXPECT_TRUE(b.problems().empty());
  EXPECT_EQ(b.body_model, "test");
  ASSERT_EQ(b.num_segments(), t.skeleton.num_joints());
  EXPECT_EQ(b.num_dofs(), 35);
  EXPECT_EQ(b.dof_names(), t.model.dof_names());
  const int knee = b.find_segment("l_knee");
  ASSERT_GE(knee, 0);
  EXPECT_EQ(b.segments[static_cast<std::size_t>(knee)].parent, b.find_segment("l_hip"));
  EXPECT_TRUE(b.segments[static_cast<std::size_t>(knee)].offset.isApprox(t.skeleton.joint(knee).offset, 0.0));
  EXPECT_EQ(b.segments[static_cast<std::size_t>(b.find_segment("l_wri"))].end_sites.size(), 1u);
  // The neck spans neck1 + neck2 and drives its first segment.
  EXPECT_EQ(b.joints[3].name, "neck");
  EXPECT_EQ(b.joints[3].segment, b.find_segment("neck1"));
}

TEST(BodySkeleton, ProblemsAreNamed) {
  BodySkeleton b = make_body_skeleton(make_model(), make_skeleton());
  b.segments[2].parent = 5;
  b.joints[1].segment = b.joints[0].segment;
  b.joints[2].dofs[1].component = b.joints[2].dofs[0].component;
  b.segments[3].rest_rotation = Eigen::Quaterniond(2, 0, 0, 0);
  const std::vector<std::string> p = b.problems();
  ASSERT_EQ(p.size(), 4u);
  EXPECT_THAT(p[0], HasSubstr("segment 2 'spine2': parent 5 out of range; expected 0..1"));
  EXPECT_THAT(p[1], HasSubstr("segment 3 'neck1': rest rotation is not a unit quaternion"));
  EXPECT_THAT(p[2], HasSubstr("joint 1 'lower_spine': drives the same segment as joint 0"));
  EXPECT_THAT(p[3], HasSubstr("joint 2 'upper_spine': component 0 twice"));
  EXPECT_THROW(BodyKinematics{b}, InvalidArgument);
}

TEST(BodySkeleton, PositionsEqualForwardKinematicsOfAMotionInTheModelsDofs) {
  // World-aligned frames, ZYX channels: a motion whose channel rotations are exactly what the 35
  // angles carry (no pelvis heading, no root translation, neck2 rigid, unused components zero).
  const Skeleton s = make_skeleton();
  const BodyModel model = make_model();
  const BodySkeleton body = make_body_skeleton(model, s);
  const BodyKinematics kin(body);
  const Eigen::MatrixXd angles = random_angles(5, 35, 11);
  Motion m;
  m.skeleton = s;
  m.frame_time = 1.0 / 30;
  m.frames.setZero(angles.rows(), s.num_channels());
  for (int f = 0; f < 5; ++f) {
    for (int k = 0; k < static_cast<int>(body.joints.size()); ++k) {
      const Eigen::Quaterniond a = kin.joint_rotation(angles.row(f).transpose(), k);
      const Joint& j = s.joint(body.joints[static_cast<std::size_t>(k)].segment);
      const int c = j.first_channel + (j.parent < 0 ? 3 : 0);
      m.frames.block(f, c, 1, 3) = quaternion_to_euler(a, EulerOrder::zyx()).transpose();
    }
  }
  const ForwardKinematics fk(s);
  for (int f = 0; f < 5; ++f) {
    const Pose p = fk.compute(m, f);
    const BodyPose bp = kin.compute(angles.row(f).transpose());
    for (int j = 0; j < s.num_joints(); ++j) {
      const auto uj = static_cast<std::size_t>(j);
      EXPECT_LT((bp.position[uj] - p.global_position[uj]).norm(), 1e-12) << s.joint(j).name;
      EXPECT_LT(bp.rotation[uj].angularDistance(p.global_rotation[uj]), 1e-12) << s.joint(j).name;
    }
  }
  // And the extraction reads the angles back from the original motion.
  EXPECT_LT((extract_joint_angles(model, m) - angles).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(BodySkeleton, ExportedMotionMatchesForwardKinematicsAndReadsBackTheAngles) {
  const TurnedBody t = turned_body(5);
  const BodySkeleton body = make_body_skeleton(t.model, t.skeleton);
  const BodyKinematics kin(body);
  const Eigen::MatrixXd angles = random_angles(30, 35, 12, 70 * kDeg);
  const Motion m = body_motion(body, angles, 1.0 / 60);
  EXPECT_EQ(m.num_frames(), 30);
  EXPECT_DOUBLE_EQ(m.frame_time, 1.0 / 60);
  const ForwardKinematics fk(m.skeleton);
  double worst = 0.0;
  for (int f = 0; f < m.num_frames(); ++f) {
    const Pose p = fk.compute(m, f);
    const BodyPose bp = kin.compute(angles.row(f).transpose());
    for (int j = 0; j < m.skeleton.num_joints(); ++j)
      worst = std::max(
          worst,
          (bp.position[static_cast<std::size_t>(j)] - p.global_position[static_cast<std::size_t>(j)]).norm());
    const int wri = body.find_segment("l_wri");
    EXPECT_LT((fk.end_site_position(p, wri) - bp.end_site_position[0]).norm(), 1e-12);
  }
  EXPECT_LT(worst, 1e-12);
  const Eigen::MatrixXd back = extract_joint_angles(body_model_of(body), m);
  EXPECT_LT((back - angles).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(BodySkeleton, ZeroAnglesGiveTheReferencePose) {
  // With all angles zero every segment is in its reference pose: for the turned skeleton that is the
  // world-aligned rest pose of the synthetic body (positions = sums of the original offsets).
  const TurnedBody t = turned_body(9);
  const BodySkeleton body = make_body_skeleton(t.model, t.skeleton);
  const std::vector<Eigen::Vector3d> p = body_joint_positions(body, Eigen::VectorXd::Zero(35));
  const Skeleton s = make_skeleton();
  const ForwardKinematics fk(s);
  const Pose rest = fk.compute(Eigen::VectorXd::Zero(s.num_channels()));
  for (int j = 0; j < s.num_joints(); ++j)
    EXPECT_LT((p[static_cast<std::size_t>(j)] - rest.global_position[static_cast<std::size_t>(j)]).norm(),
              1e-12);
  // The knee sits below the hip (Z-up world): 0.45 m.
  EXPECT_NEAR(p[static_cast<std::size_t>(s.joint_index("l_hip"))].z() -
                  p[static_cast<std::size_t>(s.joint_index("l_knee"))].z(),
              0.45, 1e-12);
  EXPECT_THROW(body_joint_positions(body, Eigen::VectorXd::Zero(34)), InvalidArgument);
}

TEST(BodySkeleton, MeanOfTakesAveragesTheBoneLengths) {
  const Skeleton s = make_skeleton();
  BodySkeleton a = make_body_skeleton(make_model(), s);
  BodySkeleton b = a;
  const int knee = a.find_segment("l_knee");
  b.segments[static_cast<std::size_t>(knee)].offset = Eigen::Vector3d(0, -0.47, 0.02);
  const BodySkeleton m = mean_body_skeleton({a, b});
  EXPECT_TRUE(
      m.segments[static_cast<std::size_t>(knee)].offset.isApprox(Eigen::Vector3d(0, -0.46, 0.01), 1e-15));
  EXPECT_EQ(m.segments[1].offset, a.segments[1].offset);
  b.segments[2].parent = 0;
  EXPECT_THROW((void)mean_body_skeleton({a, b}), InvalidArgument);
  EXPECT_THROW((void)mean_body_skeleton({}), InvalidArgument);
}

}  // namespace
}  // namespace imupose
