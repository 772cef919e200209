// Virtual sensors on hand-built skeletons with known pitch and roll; layouts; site lookup.
#include "imupose/motion/virtual_sensor.hpp"

#include <gtest/gtest.h>

namespace imupose {
namespace {

constexpr double kDeg = kPi / 180.0;

// Root "Hips" with a left forearm whose bone runs along local +y (CMU-like hanging arm when Y-up) and
// a Bandai-like right forearm along local -x.
Skeleton make_skeleton() {
  Skeleton s;
  Joint hips;
  hips.name = "Hips";
  hips.channels = {ChannelType::kZrotation, ChannelType::kYrotation, ChannelType::kXrotation};
  const int h = s.add_joint(hips);
  Joint lf;
  lf.name = "LeftForeArm";
  lf.parent = h;
  lf.offset = Eigen::Vector3d(1, 0, 0);
  lf.channels = {ChannelType::kZrotation, ChannelType::kYrotation, ChannelType::kXrotation};
  const int l = s.add_joint(lf);
  s.add_end_site(l, Eigen::Vector3d(0, -2, 0));  // bone points along local -y (down when Y-up)
  Joint rf;
  rf.name = "LowerArm_R";
  rf.parent = h;
  rf.offset = Eigen::Vector3d(-1, 0, 0);
  rf.channels = {ChannelType::kZrotation, ChannelType::kXrotation, ChannelType::kYrotation};
  const int r = s.add_joint(rf);
  Joint hand;
  hand.name = "Hand_R";
  hand.parent = r;
  hand.offset = Eigen::Vector3d(-3, 0, 0);  // along local -x
  s.add_joint(hand);
  return s;
}

TEST(VirtualSensor, SiteNamesAndLayouts) {
  EXPECT_EQ(site_name(BodySite::kRightShin), "right_shin");
  EXPECT_EQ(parse_site("left_wrist"), BodySite::kLeftWrist);
  EXPECT_THROW((void)parse_site("head"), InvalidArgument);
  EXPECT_EQ(sensor_layout(4).size(), 4u);
  EXPECT_EQ(sensor_layout(3),
            (std::vector<BodySite>{BodySite::kLeftWrist, BodySite::kRightWrist, BodySite::kLeftShin}));
  EXPECT_EQ(sensor_layout(2), (std::vector<BodySite>{BodySite::kLeftWrist, BodySite::kRightShin}));
  EXPECT_THROW((void)sensor_layout(1), InvalidArgument);
  EXPECT_EQ(site_names(sensor_layout(2)), (std::vector<std::string>{"left_wrist", "right_shin"}));
}

TEST(VirtualSensor, LayoutsListEachSiteOnce) {
  EXPECT_NO_THROW(validate_layout(sensor_layout(4)));
  try {
    validate_layout({BodySite::kLeftWrist, BodySite::kLeftWrist});
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "sensor layout: site 'left_wrist' is listed twice");
  }
  EXPECT_THROW(validate_layout({}), InvalidArgument);
}

TEST(VirtualSensor, FindsJointsByName) {
  const Skeleton s = make_skeleton();
  EXPECT_EQ(find_site_joint(s, BodySite::kLeftWrist), 1);
  EXPECT_EQ(find_site_joint(s, BodySite::kRightWrist), 2);
  EXPECT_EQ(find_site_joint(s, BodySite::kLeftShin), -1);
  EXPECT_THROW((void)make_virtual_sensors(s, sensor_layout(2)), InvalidArgument);
  EXPECT_THROW((void)make_virtual_sensors(s, {BodySite::kLeftWrist}, {{BodySite::kLeftWrist, "Nope", {}}}),
               InvalidArgument);
  // An explicit placement puts a site on any joint.
  const auto v = make_virtual_sensors(s, {BodySite::kLeftShin}, {{BodySite::kLeftShin, "LowerArm_R", {}}});
  EXPECT_EQ(v[0].joint, 2);
}

TEST(VirtualSensor, MountingPutsXAlongTheBone) {
  const Skeleton s = make_skeleton();
  const auto v = make_virtual_sensors(s, {BodySite::kLeftWrist, BodySite::kRightWrist});
  EXPECT_TRUE((v[0].mounting * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d(0, -1, 0), 1e-12));
  EXPECT_TRUE((v[1].mounting * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12));
  // Half turn about z for the -x bone keeps local z.
  EXPECT_TRUE((v[1].mounting * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
}

TEST(VirtualSensor, KnownPitchAndRollThroughForwardKinematics) {
  const Skeleton s = make_skeleton();
  const ForwardKinematics fk(s);  // Y-up file -> Z-up world
  const auto v = make_virtual_sensors(s, {BodySite::kLeftWrist, BodySite::kRightWrist});
  Eigen::VectorXd frame = Eigen::VectorXd::Zero(s.num_channels());
  // Rest pose: the left forearm hangs (file -y = world -z): x down = pitch +90 deg.
  Pose p = fk.compute(frame);
  EXPECT_NEAR(v[0].ypr(p).y(), 90.0 * kDeg, 1e-9);
  // Right forearm along file -x = world -x: level, pointing backwards-ish: pitch 0, yaw 180 deg, and
  // its z axis (file +z -> world -y) is horizontal, so roll is +-90 deg.
  Eigen::Vector3d r = v[1].ypr(p);
  EXPECT_NEAR(r.y(), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(r.x()), kPi, 1e-12);
  EXPECT_NEAR(std::abs(r.z()), 90.0 * kDeg, 1e-12);

  // Raise the left forearm by rotating its joint 30 deg about file z (Zrotation channel of joint 1):
  // the bone (file -y) turns towards file +x... pitch = 90 - 30 = 60 deg.
  frame(3) = 30.0 * kDeg;
  p = fk.compute(frame);
  EXPECT_NEAR(v[0].ypr(p).y(), 60.0 * kDeg, 1e-9);
  // Hips yaw about the vertical (file Y = world Z) changes yaw only.
  frame(1) = 50.0 * kDeg;  // Hips Yrotation
  const Pose p2 = fk.compute(frame);
  const Eigen::Vector3d a = v[0].ypr(p), b = v[0].ypr(p2);
  EXPECT_NEAR(b.y(), a.y(), 1e-9);
  EXPECT_NEAR(b.z(), a.z(), 1e-9);
  EXPECT_NEAR(wrap_angle(b.x() - a.x()), 50.0 * kDeg, 1e-9);
}

TEST(VirtualSensor, ExtraMountingTurnAddsToRoll) {
  const Skeleton s = make_skeleton();
  const ForwardKinematics fk(s);
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(25.0 * kDeg, Eigen::Vector3d::UnitX()));
  const auto plain = make_virtual_sensors(s, {BodySite::kRightWrist});
  const auto turned = make_virtual_sensors(s, {BodySite::kRightWrist}, {{BodySite::kRightWrist, "", turn}});
  Eigen::VectorXd frame = Eigen::VectorXd::Zero(s.num_channels());
  frame(7) = 20.0 * kDeg;  // LowerArm_R Xrotation: some pitch/roll away from the singularity
  frame(6) = 10.0 * kDeg;
  const Pose p = fk.compute(frame);
  const Eigen::Vector3d a = plain[0].ypr(p), b = turned[0].ypr(p);
  EXPECT_NEAR(b.y(), a.y(), 1e-9);
  EXPECT_NEAR(wrap_angle(b.z() - a.z()), 25.0 * kDeg, 1e-9);
}

TEST(VirtualSensor, TracksHaveOneRowPerPose) {
  const Skeleton s = make_skeleton();
  const ForwardKinematics fk(s);
  std::vector<Pose> poses(4, fk.compute(Eigen::VectorXd::Zero(s.num_channels())));
  const auto t = sensor_tracks(make_virtual_sensors(s, {BodySite::kLeftWrist}), poses);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].rows(), 4);
}

// A T-pose body (file Y-up, X = body left, Z = forward): legs down, arms sideways.
Skeleton make_body() {
  Skeleton s;
  auto add = [&s](const std::string& name, int parent, const Eigen::Vector3d& offset) {
    Joint j;
    j.name = name;
    j.parent = parent;
    j.offset = offset;
    j.channels = {ChannelType::kZrotation, ChannelType::kXrotation, ChannelType::kYrotation};
    return s.add_joint(j);
  };
  const int hips = add("Hips", -1, Eigen::Vector3d::Zero());
  for (double side : {1.0, -1.0}) {
    const std::string p = side > 0 ? "Left" : "Right";
    const int up = add(p + "UpLeg", hips, Eigen::Vector3d(side, 0, 0));
    const int leg = add(p + "Leg", up, Eigen::Vector3d(0, -4, 0));
    add(p + "Foot", leg, Eigen::Vector3d(0, -4, 0));
    const int fore = add(p + "ForeArm", hips, Eigen::Vector3d(side * 2, 5, 0));
    add(p + "Hand", fore, Eigen::Vector3d(side * 3, 0, 0));
  }
  return s;
}

TEST(VirtualSensor, AnatomicalMountingFromReferencePose) {
  const Skeleton s = make_body();
  const Pose ref = reference_pose(s, {}, UpAxis::kY);
  EXPECT_TRUE(body_left_direction(s, ref).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  const auto v = make_virtual_sensors(s, sensor_layout(4), {}, &ref);
  // T-pose arms: x along the arm, z up: level, roll 0; the right one faces the other way.
  EXPECT_TRUE(v[0].ypr(ref).isApprox(Eigen::Vector3d(0, 0, 0), 1e-12));
  const Eigen::Vector3d r = v[1].ypr(ref);
  EXPECT_NEAR(std::abs(r.x()), kPi, 1e-12);
  EXPECT_NEAR(r.y(), 0.0, 1e-12);
  EXPECT_NEAR(r.z(), 0.0, 1e-12);
  // Shins: x down (pitch +90), z pointing outwards (left shin: world +x).
  for (int k : {2, 3}) {
    const Eigen::Quaterniond o = v[static_cast<std::size_t>(k)].orientation(
        ref.global_rotation[static_cast<std::size_t>(v[static_cast<std::size_t>(k)].joint)]);
    EXPECT_NEAR(v[static_cast<std::size_t>(k)].ypr(ref).y(), 0.5 * kPi, 1e-9);
    EXPECT_TRUE((o * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d(k == 2 ? 1.0 : -1.0, 0, 0), 1e-12));
  }
  // A shin swung forwards or backwards by 20 deg (hip rotation about the lateral file X axis):
  // pitch 70 deg and roll +-90 deg, far from the +-180 deg wrap.
  const ForwardKinematics fk(s);
  for (double swing : {20.0, -20.0}) {
    Eigen::VectorXd frame = Eigen::VectorXd::Zero(s.num_channels());
    frame(s.joint(s.joint_index("LeftUpLeg")).first_channel + 1) = swing * kDeg;  // Xrotation
    const Eigen::Vector3d a = v[2].ypr(fk.compute(frame));
    EXPECT_NEAR(a.y(), 70.0 * kDeg, 1e-9);
    EXPECT_NEAR(std::abs(a.z()), 90.0 * kDeg, 1e-9);
  }
  EXPECT_THROW((void)reference_pose(s, {{"Nope", Eigen::Quaterniond::Identity()}}, UpAxis::kY),
               InvalidArgument);
}

}  // namespace
}  // namespace imupose
