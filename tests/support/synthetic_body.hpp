// A small CMU-like synthetic body for the motion tests: a 19-joint skeleton with world-aligned joint
// frames (zero pose = rest pose), a 35-dof body model over it (one joint spanning two skeleton joints),
// and smooth random motions.
#pragma once

#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imupose/motion/body_model.hpp"

namespace imupose::test_support {

inline constexpr double kDeg = kPi / 180.0;
inline const std::vector<ChannelType> kZyx = {ChannelType::kZrotation, ChannelType::kYrotation,
                                              ChannelType::kXrotation};

// pelvis (root, 6 ch) -> spine1 -> spine2 -> {neck1 -> neck2, l_sho -> l_elb -> l_wri, r_sho -> r_elb ->
// r_wri}; pelvis -> l_hip -> l_knee -> l_ank; pelvis -> r_hip -> r_knee -> r_ank. CMU-like: world-aligned
// frames.
inline Skeleton make_skeleton() {
  Skeleton s;
  auto add = [&s](const std::string& name, const std::string& parent, Eigen::Vector3d offset) {
    Joint j;
    j.name = name;
    j.parent = parent.empty() ? -1 : s.joint_index(parent);
    j.offset = offset;
    j.channels = kZyx;
    if (parent.empty()) {
      j.channels.insert(j.channels.begin(),
                        {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition});
    }
    s.add_joint(j);
  };
  add("pelvis", "", {0, 0, 0});
  add("spine1", "pelvis", {0, 0.1, 0});
  add("spine2", "spine1", {0, 0.2, 0});
  add("neck1", "spine2", {0, 0.2, 0});
  add("neck2", "neck1", {0, 0.1, 0});
  for (const char* side : {"l", "r"}) {
    const double x = std::string(side) == "l" ? 1 : -1;
    add(std::string(side) + "_sho", "spine2", {x * 0.15, 0.2, 0});
    add(std::string(side) + "_elb", std::string(side) + "_sho", {x * 0.3, 0, 0});
    add(std::string(side) + "_wri", std::string(side) + "_elb", {x * 0.25, 0, 0});
    add(std::string(side) + "_hip", "pelvis", {x * 0.1, -0.05, 0});
    add(std::string(side) + "_knee", std::string(side) + "_hip", {0, -0.45, 0});
    add(std::string(side) + "_ank", std::string(side) + "_knee", {0, -0.42, 0});
  }
  return s;
}

inline BodyJoint bj(const std::string& name, Chain chain, std::vector<std::string> skel, const char* order,
                    std::vector<int> comps) {
  BodyJoint j;
  j.name = name;
  j.chain = chain;
  j.skeleton_joints = std::move(skel);
  j.order = parse_euler_order(order);
  for (int c : comps) j.dofs.push_back({name + "_" + std::to_string(c), c});
  return j;
}

inline BodyModel make_model() {
  BodyModel m;
  m.name = "test";
  m.joints.push_back(bj("pelvis", Chain::kTorso, {"pelvis"}, "YXZ", {1, 2}));
  m.joints.push_back(bj("lower_spine", Chain::kTorso, {"spine1"}, "ZYX", {0, 1, 2}));
  m.joints.push_back(bj("upper_spine", Chain::kTorso, {"spine2"}, "ZYX", {0, 1, 2}));
  m.joints.push_back(bj("neck", Chain::kTorso, {"neck1", "neck2"}, "ZYX", {0, 1, 2}));
  for (const char* side : {"l", "r"}) {
    const std::string s = side;
    const Chain arm = s == "l" ? Chain::kLeftArm : Chain::kRightArm;
    const Chain leg = s == "l" ? Chain::kLeftLeg : Chain::kRightLeg;
    m.joints.push_back(bj(s + "_shoulder", arm, {s + "_sho"}, "ZYX", {0, 1, 2}));
    m.joints.push_back(bj(s + "_elbow", arm, {s + "_elb"}, "ZYX", {0, 1}));
    m.joints.push_back(bj(s + "_wrist", arm, {s + "_wri"}, "ZYX", {2}));
    m.joints.push_back(bj(s + "_hip", leg, {s + "_hip"}, "ZYX", {0, 1, 2}));
    m.joints.push_back(bj(s + "_knee", leg, {s + "_knee"}, "ZYX", {2}));
    m.joints.push_back(bj(s + "_ankle", leg, {s + "_ank"}, "ZYX", {1, 2}));
  }
  return m;
}

inline Motion random_motion(const Skeleton& s, int frames, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-40 * kDeg, 40 * kDeg);
  Motion m;
  m.skeleton = s;
  m.frame_time = 1.0 / 30;
  m.frames.resize(frames, s.num_channels());
  Eigen::VectorXd base(s.num_channels());
  Eigen::VectorXd rate(s.num_channels());
  for (Eigen::Index c = 0; c < base.size(); ++c) {
    base[c] = u(rng);
    rate[c] = 0.1 * u(rng);
  }
  for (int f = 0; f < frames; ++f) m.frames.row(f) = (base + f * rate).transpose();
  return m;
}

}  // namespace imupose::test_support
