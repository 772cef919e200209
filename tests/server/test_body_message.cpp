// The body skeleton in skeleton_t: through the LCM encoding and back to the same tree and the same
// joint positions; inconsistent messages are rejected with the field named.
#include "server/body_message.hpp"
#include "server/lcm_link.hpp"

#include <memory>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/synthetic_body.hpp"

namespace imupose::server {
namespace {

using ::testing::HasSubstr;

BodySkeleton test_body() {
  Skeleton s = test_support::make_skeleton();
  s.add_end_site(s.joint_index("l_wri"), Eigen::Vector3d(0.1, 0, 0));
  s.add_end_site(s.joint_index("neck2"), Eigen::Vector3d(0, 0.15, 0.01));
  BodyModel m = test_support::make_model();
  m.reference_pose.push_back({"l_sho", Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()))});
  return make_body_skeleton(m, s);
}

imupose::skeleton_t message_of(const BodySkeleton& body) {
  imupose::skeleton_t msg{};
  msg.joint_names = body.dof_names();
  msg.num_joints = static_cast<std::int32_t>(msg.joint_names.size());
  msg.joint_units.assign(msg.joint_names.size(), "rad");
  set_body(msg, body);
  return msg;
}

TEST(BodyMessage, RoundTripThroughTheEncoding) {
  const BodySkeleton body = test_body();
  const imupose::skeleton_t msg = message_of(body);
  EXPECT_EQ(msg.num_segments, 17);
  EXPECT_EQ(msg.num_end_sites, 2);
  EXPECT_EQ(msg.num_body_joints, 16);
  EXPECT_EQ(msg.num_dofs, 35);
  EXPECT_EQ(msg.body_joint_order[0], "YXZ");
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(msg.getEncodedSize()));
  ASSERT_EQ(msg.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  imupose::skeleton_t decoded;
  ASSERT_EQ(decoded.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  const std::optional<BodySkeleton> back = body_from_message(decoded);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->body_model, body.body_model);
  EXPECT_EQ(back->dof_names(), body.dof_names());
  ASSERT_EQ(back->num_segments(), body.num_segments());
  for (int i = 0; i < body.num_segments(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    EXPECT_EQ(back->segments[ui].name, body.segments[ui].name);
    EXPECT_EQ(back->segments[ui].parent, body.segments[ui].parent);
    EXPECT_EQ(back->segments[ui].offset, body.segments[ui].offset);
    EXPECT_EQ(back->segments[ui].rest_rotation.coeffs(), body.segments[ui].rest_rotation.coeffs());
    EXPECT_EQ(back->segments[ui].end_sites, body.segments[ui].end_sites);
  }
  Eigen::VectorXd angles(35);
  for (int d = 0; d < 35; ++d) angles[d] = 0.05 * d - 0.8;
  const BodyPose a = BodyKinematics(body).compute(angles);
  const BodyPose b = BodyKinematics(*back).compute(angles);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.end_site_position, b.end_site_position);
}

TEST(BodyMessage, NoBodyMeansZeroCounts) {
  imupose::skeleton_t msg = message_of(test_body());
  set_body(msg, std::nullopt);
  EXPECT_EQ(msg.num_segments, 0);
  EXPECT_EQ(msg.num_dofs, 0);
  EXPECT_TRUE(msg.segment_offset.empty());
  EXPECT_FALSE(body_from_message(msg).has_value());
}

TEST(BodyMessage, InconsistentMessagesAreRejected) {
  const imupose::skeleton_t good = message_of(test_body());
  auto expect_error = [](const imupose::skeleton_t& msg, const std::string& what) {
    try {
      (void)body_from_message(msg);
      ADD_FAILURE() << "expected FormatError containing " << what;
    } catch (const FormatError& e) {
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  };
  imupose::skeleton_t m = good;
  m.segment_offset.pop_back();
  expect_error(m, "skeleton_t: segment_offset has 16 entries for a count of 17");
  m = good;
  m.up_axis = "X";
  expect_error(m, "up_axis 'X'");
  m = good;
  m.dof_joint[5] = 99;
  expect_error(m, "dof 5 on body joint 99, out of range");
  m = good;
  m.segment_parent[4] = 7;
  expect_error(m, "segment 4 'neck2': parent 7 out of range");
  m = good;
  m.body_joint_order[2] = "XXY";
  expect_error(m, "body joint 'upper_spine'");
  m = good;
  m.end_site_segment[0] = -1;
  expect_error(m, "end site 0 on segment -1");
}

struct SkeletonCollector {
  std::vector<imupose::skeleton_t> got;
  void on(const lcm::ReceiveBuffer*, const std::string&, const imupose::skeleton_t* m) { got.push_back(*m); }
};

TEST(BodyMessage, LcmLinkPublishesTheModelsBody) {
  auto lcm = std::make_shared<lcm::LCM>("memq://");
  ASSERT_TRUE(lcm->good());
  SkeletonCollector c;
  ServerConfig config;
  lcm->subscribe(config.lcm.skeleton_channel, &SkeletonCollector::on, &c);
  ModelInfo info;
  info.id = "test";
  const BodySkeleton body = test_body();
  info.body = body;
  info.joint_names = body.dof_names();
  PoseOutput out;
  out.mean = Eigen::VectorXd::Zero(35);
  out.variance = Eigen::VectorXd::Zero(1);
  LcmLink link(lcm, config, info, out);
  link.publish_skeleton(42);
  while (lcm->handleTimeout(0) > 0) {
  }
  ASSERT_EQ(c.got.size(), 1u);
  EXPECT_EQ(c.got[0].utime, 42);
  const std::optional<BodySkeleton> back = body_from_message(c.got[0]);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->dof_names(), body.dof_names());
  EXPECT_EQ(back->num_segments(), body.num_segments());
}

}  // namespace
}  // namespace imupose::server
