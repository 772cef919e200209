// Body model YAML: the shipped models load with 35 dofs; malformed files give FormatErrors naming
// the file and every bad key; auto-detection by joint names.
#include "io/body_model_yaml.hpp"

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace imupose::io {
namespace {

using ::testing::HasSubstr;

const std::string kModels = std::string(IMUPOSE_SOURCE_DIR) + "/models/body";

// A minimal valid model text: 5 chains, 35 dofs (torso 11 = 2 + 3 * 3, limbs 6 each).
std::string valid_yaml() {
  std::string y =
      "name: tiny\nlength_scale: 0.01\nup_axis: Y\n"
      "reference_pose:\n"
      "  - { joint: root, wxyz: [0.7071067811865476, 0, 0.7071067811865476, 0] }\n"
      "  - { joint: s1, order: ZXY, degrees: [90, 0, 0] }\n"
      "joints:\n"
      "  - { name: pelvis, chain: torso, skeleton: root, order: YXZ, dofs: [ { name: p1, component: 1 }, { "
      "name: p2, component: 2 } ] }\n";
  for (const char* j : {"s1", "s2", "s3"}) {
    y += std::string("  - { name: ") + j + ", chain: torso, skeleton: [" + j +
         "], order: XZY, dofs: [ { name: " + j + "a, component: 0 }, { name: " + j +
         "b, component: 1 }, { name: " + j + "c, component: 2 } ] }\n";
  }
  for (const char* c : {"left_arm", "right_arm", "left_leg", "right_leg"}) {
    for (int k = 0; k < 2; ++k) {
      const std::string n = std::string(c) + std::to_string(k);
      y += "  - { name: " + n + ", chain: " + c + ", skeleton: [" + n +
           "], order: XZY, dofs: [ { name: " + n + "a, component: 0 }, { name: " + n +
           "b, component: 1 }, { name: " + n + "c, component: 2 } ] }\n";
    }
  }
  return y;
}

void expect_format_error(const std::string& text, const std::vector<std::string>& parts) {
  try {
    (void)parse_body_model(text, "bad.yaml");
    ADD_FAILURE() << "no FormatError";
  } catch (const FormatError& e) {
    for (const std::string& p : parts) EXPECT_THAT(e.what(), HasSubstr(p));
  }
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

TEST(BodyModelYaml, ShippedModelsHave35Dofs) {
  for (const char* name : {"cmu_cgspeed", "bandai_namco"}) {
    const BodyModel m = load_body_model(kModels + "/" + name + ".yaml");
    EXPECT_EQ(m.name, name);
    EXPECT_EQ(m.num_dofs(), 35) << name;
    EXPECT_TRUE(m.problems().empty()) << name;
    int torso = 0;
    for (Chain c : m.dof_chains()) torso += c == Chain::kTorso;
    EXPECT_EQ(torso, 11);
    EXPECT_EQ(m.up_axis, UpAxis::kY);
  }
  EXPECT_DOUBLE_EQ(load_body_model(kModels + "/cmu_cgspeed.yaml").length_scale, 0.05644);
  const BodyModel b = load_body_model(kModels + "/bandai_namco.yaml");
  EXPECT_DOUBLE_EQ(b.length_scale, 0.01);
  EXPECT_EQ(b.reference_pose.size(), 22u);
  EXPECT_EQ(b.joints[3].skeleton_joints, (std::vector<std::string>{"Neck", "Head"}));
}

TEST(BodyModelYaml, ParsesBothReferenceForms) {
  const BodyModel m = parse_body_model(valid_yaml(), "tiny.yaml");
  EXPECT_EQ(m.num_dofs(), 35);
  ASSERT_EQ(m.reference_pose.size(), 2u);
  const Eigen::Quaterniond y90(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()));
  const Eigen::Quaterniond z90(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(m.reference_pose[0].rotation.angularDistance(y90), 0.0, 1e-12);
  EXPECT_NEAR(m.reference_pose[1].rotation.angularDistance(z90), 0.0, 1e-12);
  EXPECT_EQ(m.joints[0].skeleton_joints, (std::vector<std::string>{"root"}));  // scalar form
  EXPECT_EQ(m.joints[0].order, parse_euler_order("YXZ"));
}

TEST(BodyModelYaml, ErrorsNameFileAndKeys) {
  expect_format_error(replace(valid_yaml(), "chain: left_arm", "chain: tail"),
                      {"bad.yaml", "joints[4].chain", "'tail'"});
  expect_format_error(replace(valid_yaml(), "name: s1b, component: 1", "name: s1b, component: 3"),
                      {"bad.yaml", "joints[1].dofs[1].component", "expected 0, 1 or 2"});
  expect_format_error(replace(valid_yaml(), "name: tiny\n", ""),
                      {"body model bad.yaml", "name: missing (expected a string)"});
  expect_format_error(replace(valid_yaml(), "order: XZY", "order: XXY"), {"joints[1].order"});
  expect_format_error(replace(valid_yaml(), "length_scale: 0.01", "length_scale: metres"),
                      {"length_scale: found the string 'metres', expected a number"});
  expect_format_error(
      replace(valid_yaml(), "wxyz: [0.7071067811865476, 0, 0.7071067811865476, 0]", "wxyz: [1, 2]"),
      {"reference_pose[0].wxyz: found a sequence of 2 items, expected a sequence of 4 numbers"});
  // Several problems are all reported at once.
  expect_format_error(
      replace(replace(valid_yaml(), "chain: left_arm", "chain: tail"), "up_axis: Y", "up_axis: W"),
      {"2 problem(s)", "joints[4].chain: 'tail', expected torso", "up_axis: 'W', expected Y or Z"});
  // Unknown keys anywhere, with a suggestion for a typo.
  expect_format_error(replace(valid_yaml(), "up_axis: Y", "up_axsi: Y"),
                      {"up_axsi: unknown key (did you mean 'up_axis'?"});
  expect_format_error(replace(valid_yaml(), "name: s1b, component: 1", "name: s1b, compnent: 1"),
                      {"joints[1].dofs[1].compnent: unknown key (did you mean 'component'?"});
  expect_format_error(replace(valid_yaml(), "chain: left_arm, skeleton", "chain: left_arm, skeletn"),
                      {"joints[4].skeletn: unknown key (did you mean 'skeleton'?"});
  expect_format_error(replace(valid_yaml(), "{ joint: s1, order", "{ joint: s1, ordre"),
                      {"reference_pose[1].ordre: unknown key (did you mean 'order'?"});
  // Structural: 34 dofs.
  expect_format_error(replace(valid_yaml(), ", { name: p2, component: 2 }", ""), {"bad.yaml", "has 34 dofs"});
  // Not YAML at all.
  expect_format_error("joints: [ { name: a,\n", {"bad.yaml: not a valid YAML file"});
  EXPECT_THROW((void)load_body_model(kModels + "/does_not_exist.yaml"), Error);
}

Skeleton named_skeleton(const std::vector<std::string>& names) {
  Skeleton s;
  for (std::size_t i = 0; i < names.size(); ++i) {
    Joint j;
    j.name = names[i];
    j.parent = i == 0 ? -1 : 0;
    j.channels = {ChannelType::kZrotation, ChannelType::kYrotation, ChannelType::kXrotation};
    s.add_joint(j);
  }
  return s;
}

TEST(BodyModelYaml, DetectsTheModelByJointNames) {
  const BodyModel cmu = load_body_model(kModels + "/cmu_cgspeed.yaml");
  const BodyModel bandai = load_body_model(kModels + "/bandai_namco.yaml");
  std::vector<std::string> problems;
  const auto a = detect_body_model(named_skeleton(cmu.skeleton_joint_names()), kModels, &problems);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->model.name, "cmu_cgspeed");
  EXPECT_TRUE(problems.empty());
  const auto b = detect_body_model(named_skeleton(bandai.skeleton_joint_names()), kModels);
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->model.name, "bandai_namco");
  EXPECT_FALSE(detect_body_model(named_skeleton({"root", "tail"}), kModels).has_value());
}

// Sets or unsets an environment variable for one test and restores it afterwards.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = std::string(old);
    if (value) {
      ::setenv(name, value, 1);
    } else {
      ::unsetenv(name);
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_.c_str(), old_->c_str(), 1);
    } else {
      ::unsetenv(name_.c_str());
    }
  }

 private:
  std::string name_;
  std::optional<std::string> old_;
};

TEST(BodyModelYaml, DefaultDirOrderIsEnvSourceTreeInstalled) {
  namespace fs = std::filesystem;
  const fs::path tmp = fs::temp_directory_path() / ("imupose_body_dir_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  {
    const ScopedEnv env("IMUPOSE_BODY_MODEL_DIR", tmp.c_str());
    const auto dirs = body_model_dir_candidates();
    ASSERT_GE(dirs.size(), 3U);
    EXPECT_EQ(dirs[0], tmp);
    EXPECT_EQ(default_body_model_dir(), tmp);
  }
  {
    // An explicit value wins even when it names no folder: a typo must not silently pick others.
    const ScopedEnv env("IMUPOSE_BODY_MODEL_DIR", (tmp / "missing").c_str());
    EXPECT_EQ(default_body_model_dir(), tmp / "missing");
  }
  {
    // Unset or empty: the source tree (it exists in this build tree), then the installed path.
    const ScopedEnv env("IMUPOSE_BODY_MODEL_DIR", "");
    const auto dirs = body_model_dir_candidates();
    ASSERT_GE(dirs.size(), 2U);
    EXPECT_TRUE(fs::equivalent(dirs[0], kModels)) << dirs[0];
    EXPECT_TRUE(dirs[1].is_absolute()) << dirs[1];
    EXPECT_EQ(dirs[1].filename(), "body");
    EXPECT_EQ(dirs[1].parent_path().filename(), "imupose");
    EXPECT_TRUE(fs::equivalent(default_body_model_dir(), kModels));
  }
  {
    const ScopedEnv env("IMUPOSE_BODY_MODEL_DIR", nullptr);
    EXPECT_TRUE(fs::equivalent(default_body_model_dir(), kModels));
  }
  fs::remove_all(tmp);
}

}  // namespace
}  // namespace imupose::io
