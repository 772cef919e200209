// Body skeletons from BVH: the shipped CMU default skeleton (subject 07's bone lengths) and errors.
#include "io/body_skeleton_file.hpp"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace imupose::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kModels = fs::path(IMUPOSE_SOURCE_DIR) / "models/body";

TEST(BodySkeletonFile, ShippedCmuDefaultSkeleton) {
  const std::optional<BodySkeleton> b = default_body_skeleton("cmu_cgspeed", kModels);
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->body_model, "cmu_cgspeed");
  EXPECT_EQ(b->num_segments(), 31);
  EXPECT_EQ(b->num_dofs(), 35);
  EXPECT_EQ(b->dof_names(), load_body_model(kModels / "cmu_cgspeed.yaml").dof_names());
  // Thigh and shin of CMU subject 07 (07_01.bvh OFFSETs x 0.05644 m per unit).
  const auto& seg = b->segments;
  EXPECT_NEAR(seg[static_cast<std::size_t>(b->find_segment("LeftLeg"))].offset.norm(), 0.390826, 1e-6);
  EXPECT_NEAR(seg[static_cast<std::size_t>(b->find_segment("LeftFoot"))].offset.norm(), 0.417942, 1e-6);
  // The rest pose stands upright: the head is above the hips, the feet below (Z-up world).
  const std::vector<Eigen::Vector3d> p = body_joint_positions(*b, Eigen::VectorXd::Zero(35));
  EXPECT_NEAR(p[static_cast<std::size_t>(b->find_segment("Head"))].z(), 0.4134, 1e-3);
  EXPECT_LT(p[static_cast<std::size_t>(b->find_segment("LeftFoot"))].z(), -0.7);
}

TEST(BodySkeletonFile, AbsentDefaultsAreNullopt) {
  EXPECT_FALSE(default_body_skeleton("", kModels).has_value());
  EXPECT_FALSE(default_body_skeleton("no_such_model", kModels).has_value());
  // Bandai's skeleton is not shipped (CC BY-NC data).
  EXPECT_FALSE(default_body_skeleton("bandai_namco", kModels).has_value());
}

TEST(BodySkeletonFile, ASkeletonTheModelDoesNotFitIsNamed) {
  const fs::path tmp = fs::temp_directory_path() / "imupose_body_skeleton_file_test.bvh";
  {
    std::ofstream out(tmp);
    out << "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Yrotation Xrotation\n"
           " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n";
  }
  try {
    (void)load_body_skeleton(load_body_model(kModels / "cmu_cgspeed.yaml"), tmp);
    ADD_FAILURE() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr(tmp.string()));
    EXPECT_THAT(e.what(), HasSubstr("missing joints"));
  }
  fs::remove(tmp);
}

}  // namespace
}  // namespace imupose::io
