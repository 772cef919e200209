// Forward kinematics of a BVH skeleton: local and global orientation and position of every joint.
//
// Frames and conventions:
//  - A joint's LOCAL rotation is the product of its rotation channels in file order
//    (channels "Zrotation Yrotation Xrotation" give L = Rz * Ry * Rx), its local TRANSLATION is its
//    OFFSET, with every axis that has a position channel replaced by that channel's value (the BVH
//    convention used by CMU's root and by Bandai Namco, whose non-root position channels equal the
//    OFFSET and whose Hips position channels carry the absolute translation).
//  - Global (file world): G_j = G_parent * L_j, p_j = p_parent + G_parent * t_j.
//  - The reported WORLD is right-handed and Z-up. A Y-up file (the default: both datasets and most
//    exporters are Y-up) is turned into it by a +90 deg rotation about X, (x, y, z) -> (x, -z, y),
//    which keeps handedness and maps file +Y (up) to world +Z. So global_rotation[j] maps vectors
//    from joint j's local frame into the Z-up world; a sensor mounted on segment j with mounting
//    rotation M has world orientation global_rotation[j] * M.
//  - Lengths are whatever Motion::length_scale made them (metres after BvhOptions::length_scale).
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "imupose/motion/bvh.hpp"

namespace imupose {

/// Which axis of the FILE points up.
enum class UpAxis { kY, kZ };

struct KinematicsOptions {
  UpAxis up_axis = UpAxis::kY;
};

/// Rotation taking file-world vectors to the right-handed Z-up world.
inline Eigen::Quaterniond world_from_file(UpAxis up) noexcept {
  if (up == UpAxis::kZ) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * kPi, Eigen::Vector3d::UnitX()));
}

/// Kinematic state of one frame, indexed by joint.
struct Pose {
  std::vector<Eigen::Quaterniond> local_rotation;   ///< relative to the parent joint's frame
  std::vector<Eigen::Quaterniond> global_rotation;  ///< joint frame -> Z-up world
  std::vector<Eigen::Vector3d> global_position;     ///< joint origin in the Z-up world
};

/// Local rotation of `joint` from a frame of channel values (radians): rotation channels composed
/// in file order.
inline Eigen::Quaterniond joint_local_rotation(const Joint& joint,
                                               const Eigen::Ref<const Eigen::VectorXd>& frame) noexcept {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int c = 0; c < joint.num_channels(); ++c) {
    const ChannelType t = joint.channels[static_cast<std::size_t>(c)];
    if (is_rotation(t)) q = q * axis_rotation(channel_axis(t), frame[joint.first_channel + c]);
  }
  return q;
}

/// Local translation of `joint`: OFFSET with position-channel axes replaced by the channel values.
inline Eigen::Vector3d joint_local_translation(const Joint& joint,
                                               const Eigen::Ref<const Eigen::VectorXd>& frame) noexcept {
  Eigen::Vector3d t = joint.offset;
  for (int c = 0; c < joint.num_channels(); ++c) {
    const ChannelType ch = joint.channels[static_cast<std::size_t>(c)];
    if (is_position(ch)) t[channel_axis(ch)] = frame[joint.first_channel + c];
  }
  return t;
}

class ForwardKinematics {
 public:
  explicit ForwardKinematics(Skeleton skeleton, const KinematicsOptions& options = {})
      : skeleton_(std::move(skeleton)),
        options_(options),
        world_from_file_(imupose::world_from_file(options.up_axis)) {}

  const Skeleton& skeleton() const noexcept { return skeleton_; }
  const KinematicsOptions& options() const noexcept { return options_; }
  const Eigen::Quaterniond& world_from_file() const noexcept { return world_from_file_; }

  /// A Pose sized for this skeleton (compute() into it allocates nothing).
  Pose make_pose() const {
    const auto n = static_cast<std::size_t>(skeleton_.num_joints());
    Pose p;
    p.local_rotation.assign(n, Eigen::Quaterniond::Identity());
    p.global_rotation.assign(n, Eigen::Quaterniond::Identity());
    p.global_position.assign(n, Eigen::Vector3d::Zero());
    return p;
  }

  /// Computes the pose of one frame of channel values into `pose` (which must come from
  /// make_pose()). Joints are stored parents-first, so one pass suffices.
  void compute(const Eigen::Ref<const Eigen::VectorXd>& frame, Pose& pose) const {
    if (frame.size() != skeleton_.num_channels()) {
      throw InvalidArgument("ForwardKinematics::compute: frame has " + std::to_string(frame.size()) +
                            " values; expected " + std::to_string(skeleton_.num_channels()));
    }
    if (static_cast<int>(pose.global_rotation.size()) != skeleton_.num_joints()) pose = make_pose();
    for (int j = 0; j < skeleton_.num_joints(); ++j) {
      const Joint& joint = skeleton_.joint(j);
      const auto uj = static_cast<std::size_t>(j);
      const Eigen::Quaterniond local = joint_local_rotation(joint, frame);
      const Eigen::Vector3d t = joint_local_translation(joint, frame);
      pose.local_rotation[uj] = local;
      if (joint.parent < 0) {
        pose.global_rotation[uj] = (world_from_file_ * local).normalized();
        pose.global_position[uj] = world_from_file_ * t;
      } else {
        const auto up = static_cast<std::size_t>(joint.parent);
        pose.global_rotation[uj] = (pose.global_rotation[up] * local).normalized();
        pose.global_position[uj] = pose.global_position[up] + pose.global_rotation[up] * t;
      }
    }
  }

  Pose compute(const Eigen::Ref<const Eigen::VectorXd>& frame) const {
    Pose p = make_pose();
    compute(frame, p);
    return p;
  }

  /// Pose of frame `f` of a motion with this skeleton.
  Pose compute(const Motion& motion, int f) const {
    if (f < 0 || f >= motion.num_frames()) {
      throw InvalidArgument("ForwardKinematics::compute: frame " + std::to_string(f) + " out of range 0.." +
                            std::to_string(motion.num_frames() - 1) + " of " + motion.source);
    }
    return compute(motion.frame(f));
  }

  /// Poses of every frame.
  std::vector<Pose> compute_all(const Motion& motion) const {
    std::vector<Pose> out(static_cast<std::size_t>(motion.num_frames()), make_pose());
    for (int f = 0; f < motion.num_frames(); ++f) compute(motion.frame(f), out[static_cast<std::size_t>(f)]);
    return out;
  }

  /// World position of End Site `site` of `joint`.
  Eigen::Vector3d end_site_position(const Pose& pose, int joint, int site = 0) const {
    const Joint& j = skeleton_.joint(joint);
    const auto idx = static_cast<std::size_t>(joint);
    return pose.global_position[idx] +
           pose.global_rotation[idx] * j.end_sites.at(static_cast<std::size_t>(site));
  }

 private:
  Skeleton skeleton_;
  KinematicsOptions options_;
  Eigen::Quaterniond world_from_file_;
};

}  // namespace imupose
