// The figure of a published body: points are BodyKinematics' segment origins then End Sites, each
// angle attached to the segment its joint drives, and a skeleton_t without a body is a problem.
#include <gtest/gtest.h>

#include <random>

#include "imupose/motion/body_skeleton.hpp"
#include "server/body_message.hpp"
#include "support/synthetic_body.hpp"
#include "support/viewer_messages.hpp"
#include "viewer/skeleton_figure.hpp"

namespace {

using namespace imupose;

BodySkeleton synthetic_body() {
  Skeleton s = test_support::make_skeleton();
  s.add_end_site(s.joint_index("neck2"), {0, 0.15, 0});
  return make_body_skeleton(test_support::make_model(), s);
}

TEST(SkeletonFigure, PointsAreBodyKinematicsPositionsThenEndSites) {
  const BodySkeleton body = synthetic_body();
  const viewer::SkeletonFigure figure(body);
  ASSERT_EQ(figure.num_angles(), 35);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  std::vector<double> angles(35);
  for (double& a : angles) a = u(rng);
  std::vector<Eigen::Vector3d> points;
  figure.compute(angles, points);
  const BodyPose pose = BodyKinematics(body).compute(Eigen::Map<const Eigen::VectorXd>(angles.data(), 35));
  ASSERT_EQ(points.size(), pose.position.size() + 1);
  for (std::size_t i = 0; i < pose.position.size(); ++i) EXPECT_EQ(points[i], pose.position[i]) << i;
  EXPECT_EQ(points.back(), pose.end_site_position[0]);
  EXPECT_EQ(figure.point_names().back(), "neck2.end");
  EXPECT_EQ(figure.point_parents().back(), body.find_segment("neck2"));
  // every angle is attached once, to the segment its joint drives
  std::vector<int> seen(35, 0);
  for (std::size_t p = 0; p < figure.point_angles().size(); ++p) {
    for (int d : figure.point_angles()[p]) ++seen[static_cast<std::size_t>(d)];
  }
  EXPECT_EQ(seen, std::vector<int>(35, 1));
  const int knee = body.find_segment("l_knee");
  int first = 0;
  for (const BodySkeletonJoint& j : body.joints) {
    if (j.segment == knee) break;
    first += static_cast<int>(j.dofs.size());
  }
  ASSERT_FALSE(figure.point_angles()[static_cast<std::size_t>(knee)].empty());
  EXPECT_EQ(figure.point_angles()[static_cast<std::size_t>(knee)].front(), first);
}

TEST(SkeletonFigure, FromTheMessagePoseserverPublishes) {
  imupose::skeleton_t msg = viewer::test::skeleton_message(35);
  std::string problem;
  server::set_body(msg, std::nullopt);
  EXPECT_EQ(viewer::make_skeleton_figure(msg, problem), nullptr);
  EXPECT_NE(problem.find("carries no body skeleton"), std::string::npos);
  server::set_body(msg, synthetic_body());
  problem.clear();
  const auto figure = viewer::make_skeleton_figure(msg, problem);
  ASSERT_NE(figure, nullptr) << problem;
  EXPECT_EQ(figure->num_angles(), 35);
  msg.segment_parent[3] = 17;  // a child before its parent
  EXPECT_EQ(viewer::make_skeleton_figure(msg, problem), nullptr);
  EXPECT_NE(problem.find("cannot be drawn"), std::string::npos);
}

}  // namespace
