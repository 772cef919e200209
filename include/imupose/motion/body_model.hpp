// Body model: the 35 joint-angle degrees of freedom the estimator predicts (paper Fig. 2a: five
// kinematic chains, joints of 1-3 dof), mapped onto a skeleton. A body model is DATA (models/body/
// *.yaml, read by the io library, io/body_model_yaml.hpp); this header holds the types and the extraction.
//
// Anatomical joint rotation. Raw BVH channels are not comparable joint angles: joint frames differ
// between exporters (CMU cgspeed: world-aligned frames, zero pose = T-pose; Bandai Namco: Maya frames
// with bones along +-X, zero pose not a T-pose, so raw angles carry large constants and sit near
// gimbal lock, e.g. Spine Z-X-Y = (105, 85, -105) deg). So every anatomical joint is measured against
// a REFERENCE POSE of the skeleton (local rotations L0 given by the body model; default: all zero)
// and expressed in world axes of that reference:
//
//     W_j = G_j * G0_j^-1                    (segment j's rotation away from its reference, world axes)
//     A   = W_p^-1 * W_last                  (relative to the parent segment p of the joint's first
//         = G0_p * (G_p^-1 G_last) * G0_last^-1   skeleton joint; world instead of W_p for a root)
//
// where G are global rotations in the file's world and G0 those of the reference pose. An anatomical
// joint may span several skeleton joints (CMU's Neck, Neck1, Head -> one neck joint): A is then the
// rotation of the last one relative to the parent of the first. A is decomposed into the joint's
// Euler sequence (in file-world axes of the reference pose: with the shipped models X = body left,
// Y = up, Z = forward) and the dof picks components. For CMU (reference = zero pose, world-aligned
// frames) A is exactly the joint's local channel rotation. For a root joint decomposed with the up
// axis first, dropping component 0 removes the heading, which orientation sensors without yaw cannot
// observe.
//
// Continuity: frame 0 uses the principal Euler solution; every later frame takes, of the two Euler
// solutions (each shifted by 2*pi multiples), the one closest to the previous frame, i.e. the angle
// trajectories are unwrapped over time and do not flip at gimbal-lock crossings of the middle angle.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "imupose/motion/bvh.hpp"
#include "imupose/motion/kinematics.hpp"

namespace imupose {

/// The five kinematic chains of the paper's Fig. 2a.
enum class Chain { kTorso, kLeftArm, kRightArm, kLeftLeg, kRightLeg };
/// Fig. 6a reports errors for arms, legs and torso.
enum class ChainGroup { kTorso, kArms, kLegs };

constexpr ChainGroup chain_group(Chain c) noexcept {
  return c == Chain::kTorso                                ? ChainGroup::kTorso
         : (c == Chain::kLeftArm || c == Chain::kRightArm) ? ChainGroup::kArms
                                                           : ChainGroup::kLegs;
}

inline std::string_view chain_name(Chain c) noexcept {
  constexpr std::string_view kNames[] = {"torso", "left_arm", "right_arm", "left_leg", "right_leg"};
  return kNames[static_cast<int>(c)];
}
inline std::string_view chain_group_name(ChainGroup g) noexcept {
  constexpr std::string_view kNames[] = {"torso", "arms", "legs"};
  return kNames[static_cast<int>(g)];
}
inline std::optional<Chain> parse_chain(std::string_view s) noexcept {
  for (int i = 0; i < 5; ++i) {
    if (chain_name(static_cast<Chain>(i)) == s) return static_cast<Chain>(i);
  }
  return std::nullopt;
}

struct BodyDof {
  std::string name;   ///< e.g. "left_knee_flexion"
  int component = 0;  ///< 0..2: which angle of the joint's Euler sequence
};

struct BodyJoint {
  std::string name;  ///< anatomical name, e.g. "left_knee"
  Chain chain = Chain::kTorso;
  /// Skeleton joints, parent before child along one branch; the anatomical rotation is the rotation of
  /// the last relative to the parent of the first.
  std::vector<std::string> skeleton_joints;
  EulerOrder order;
  std::vector<BodyDof> dofs;  ///< 1..3
};

/// Local rotation of one skeleton joint in the reference pose.
struct ReferenceRotation {
  std::string joint;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

struct BodyModel {
  static constexpr int kNumDofs = 35;

  std::string name;
  std::string description;
  double length_scale = 1.0;  ///< metres per BVH unit of the skeleton this model maps
  UpAxis up_axis = UpAxis::kY;
  std::vector<BodyJoint> joints;
  std::vector<ReferenceRotation> reference_pose;  ///< joints not listed: identity

  int num_dofs() const noexcept {
    int n = 0;
    for (const BodyJoint& j : joints) n += static_cast<int>(j.dofs.size());
    return n;
  }
  std::vector<std::string> dof_names() const {
    std::vector<std::string> out;
    for (const BodyJoint& j : joints) {
      for (const BodyDof& d : j.dofs) out.push_back(d.name);
    }
    return out;
  }
  std::vector<Chain> dof_chains() const {
    std::vector<Chain> out;
    for (const BodyJoint& j : joints) out.insert(out.end(), j.dofs.size(), j.chain);
    return out;
  }
  /// Every skeleton joint name the model refers to (joints and reference pose), without duplicates.
  std::vector<std::string> skeleton_joint_names() const {
    std::vector<std::string> out;
    auto add = [&out](const std::string& n) {
      for (const std::string& o : out) {
        if (o == n) return;
      }
      out.push_back(n);
    };
    for (const BodyJoint& j : joints) {
      for (const std::string& s : j.skeleton_joints) add(s);
    }
    for (const ReferenceRotation& r : reference_pose) add(r.joint);
    return out;
  }
  /// Skeleton joints named by the model but absent from `skeleton`.
  std::vector<std::string> missing_joints(const Skeleton& skeleton) const {
    std::vector<std::string> out;
    for (const std::string& n : skeleton_joint_names()) {
      if (skeleton.find_joint(n) < 0) out.push_back(n);
    }
    return out;
  }
  bool fits(const Skeleton& skeleton) const { return missing_joints(skeleton).empty(); }

  /// Structural checks: exactly kNumDofs dofs, 1-3 per joint, components 0..2 and distinct, unique
  /// names, every chain present, valid Euler orders. Returns the problems (empty = valid).
  std::vector<std::string> problems() const {
    std::vector<std::string> out;
    if (num_dofs() != kNumDofs) {
      out.push_back("has " + std::to_string(num_dofs()) + " dofs; expected exactly " +
                    std::to_string(kNumDofs));
    }
    bool chain_seen[5] = {false, false, false, false, false};
    std::vector<std::string> names;
    for (const BodyJoint& j : joints) {
      chain_seen[static_cast<int>(j.chain)] = true;
      if (j.skeleton_joints.empty()) out.push_back("joint '" + j.name + "' names no skeleton joint");
      if (!j.order.valid()) out.push_back("joint '" + j.name + "' has an invalid Euler order");
      if (j.dofs.empty() || j.dofs.size() > 3) {
        out.push_back("joint '" + j.name + "' has " + std::to_string(j.dofs.size()) + " dofs; expected 1..3");
      }
      for (std::size_t a = 0; a < j.dofs.size(); ++a) {
        if (j.dofs[a].component < 0 || j.dofs[a].component > 2) {
          out.push_back("dof '" + j.dofs[a].name + "' component " + std::to_string(j.dofs[a].component) +
                        "; expected 0, 1 or 2");
        }
        for (std::size_t b = 0; b < a; ++b) {
          if (j.dofs[b].component == j.dofs[a].component) {
            out.push_back("joint '" + j.name + "' uses component " + std::to_string(j.dofs[a].component) +
                          " twice");
          }
        }
        names.push_back(j.dofs[a].name);
      }
    }
    for (std::size_t a = 0; a < names.size(); ++a) {
      for (std::size_t b = 0; b < a; ++b) {
        if (names[a] == names[b]) out.push_back("dof name '" + names[a] + "' used twice");
      }
    }
    for (int c = 0; c < 5; ++c) {
      if (!chain_seen[c])
        out.push_back("no joint in chain '" + std::string(chain_name(static_cast<Chain>(c))) + "'");
    }
    if (!(length_scale > 0.0)) out.push_back("length_scale must be > 0");
    return out;
  }
};

/// Extracts the body model's joint angles from motions of one skeleton.
class JointAngleExtractor {
 public:
  /// Resolves the model's joint names in `skeleton`; throws InvalidArgument listing every missing
  /// joint and every joint list that is not a parent-to-child branch.
  JointAngleExtractor(const BodyModel& model, const Skeleton& skeleton) : skeleton_(skeleton) {
    const std::vector<std::string> problems = model.problems();
    if (!problems.empty()) {
      std::string msg = "body model '" + model.name + "':";
      for (const std::string& p : problems) msg += " " + p + ";";
      throw InvalidArgument(msg);
    }
    const std::vector<std::string> missing = model.missing_joints(skeleton);
    if (!missing.empty()) {
      std::string msg = "body model '" + model.name + "' does not fit skeleton: missing joints";
      for (const std::string& m : missing) msg += " '" + m + "'";
      throw InvalidArgument(msg);
    }
    // Reference pose: global rotations G0 from the reference local rotations (parents first).
    std::vector<Eigen::Quaterniond> local(static_cast<std::size_t>(skeleton.num_joints()),
                                          Eigen::Quaterniond::Identity());
    for (const ReferenceRotation& r : model.reference_pose) {
      local[static_cast<std::size_t>(skeleton.joint_index(r.joint))] = r.rotation.normalized();
    }
    reference_global_.resize(local.size());
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      const int p = skeleton.joint(j).parent;
      const auto uj = static_cast<std::size_t>(j);
      reference_global_[uj] =
          p < 0 ? local[uj] : (reference_global_[static_cast<std::size_t>(p)] * local[uj]).normalized();
    }
    for (const BodyJoint& bj : model.joints) {
      Resolved r;
      r.first = skeleton.joint_index(bj.skeleton_joints.front());
      r.last = skeleton.joint_index(bj.skeleton_joints.back());
      for (std::size_t k = 1; k < bj.skeleton_joints.size(); ++k) {
        const int child = skeleton.joint_index(bj.skeleton_joints[k]);
        const int parent = skeleton.joint_index(bj.skeleton_joints[k - 1]);
        if (skeleton.joint(child).parent != parent) {
          throw InvalidArgument("body model '" + model.name + "', joint '" + bj.name + "': skeleton joint '" +
                                bj.skeleton_joints[k] + "' is not a child of '" + bj.skeleton_joints[k - 1] +
                                "'");
        }
      }
      r.parent = skeleton.joint(r.first).parent;
      r.order = bj.order;
      for (const BodyDof& d : bj.dofs) {
        r.components.push_back(d.component);
        ++num_dofs_;
      }
      joints_.push_back(std::move(r));
    }
    dof_chains_ = model.dof_chains();
    dof_names_ = model.dof_names();
  }

  int num_dofs() const noexcept { return num_dofs_; }
  const std::vector<std::string>& dof_names() const noexcept { return dof_names_; }
  const std::vector<Chain>& dof_chains() const noexcept { return dof_chains_; }
  int num_joints() const noexcept { return static_cast<int>(joints_.size()); }

  /// Anatomical rotation A of body-model joint `k` (see file comment) in file-world axes, from a Pose
  /// computed by a ForwardKinematics whose world_from_file() is `world_from_file`.
  Eigen::Quaterniond anatomical_rotation(const Pose& pose, int k,
                                         const Eigen::Quaterniond& world_from_file) const {
    const Resolved& r = joints_[static_cast<std::size_t>(k)];
    const auto last = static_cast<std::size_t>(r.last);
    // World-frame conversions cancel in G_p^-1 G_last; only a root needs the file world explicitly.
    Eigen::Quaterniond rel;
    Eigen::Quaterniond ref_parent = Eigen::Quaterniond::Identity();
    if (r.parent >= 0) {
      const auto p = static_cast<std::size_t>(r.parent);
      rel = pose.global_rotation[p].conjugate() * pose.global_rotation[last];
      ref_parent = reference_global_[p];
    } else {
      rel = world_from_file.conjugate() * pose.global_rotation[last];
    }
    return (ref_parent * rel * reference_global_[last].conjugate()).normalized();
  }

  /// Joint angles (radians) of one frame into `out` (size num_dofs()). `track` carries the full Euler
  /// triples of the previous frame (one per body-model joint): when it holds them, the solution
  /// closest to them is taken (continuity over time); when it is null or empty, the principal
  /// solution. It is updated in place, so pass the same (initially empty) vector frame after frame.
  void extract_frame(const Pose& pose, const Eigen::Quaterniond& world_from_file,
                     Eigen::Ref<Eigen::VectorXd> out, std::vector<Eigen::Vector3d>* track = nullptr) const {
    if (out.size() != num_dofs_)
      throw InvalidArgument("JointAngleExtractor::extract_frame: output size mismatch");
    const bool have_previous = track && track->size() == joints_.size();
    if (track && !have_previous) track->assign(joints_.size(), Eigen::Vector3d::Zero());
    Eigen::Index d = 0;
    for (std::size_t k = 0; k < joints_.size(); ++k) {
      const Resolved& r = joints_[k];
      const Eigen::Quaterniond a = anatomical_rotation(pose, static_cast<int>(k), world_from_file);
      Eigen::Vector3d e;
      e = have_previous ? euler_closest_to(a, r.order, (*track)[k]) : quaternion_to_euler(a, r.order);
      if (track) (*track)[k] = e;
      for (int c : r.components) out[d++] = e[c];
    }
  }

  /// Joint angles of every frame (frames x num_dofs(), radians), continuous over time.
  Eigen::MatrixXd extract(const Motion& motion) const {
    if (motion.skeleton.num_channels() != skeleton_.num_channels() ||
        motion.skeleton.num_joints() != skeleton_.num_joints()) {
      throw InvalidArgument("JointAngleExtractor::extract(" + motion.source +
                            "): motion skeleton differs from the extractor's");
    }
    const ForwardKinematics fk(motion.skeleton, KinematicsOptions{UpAxis::kZ});  // file world
    Pose pose = fk.make_pose();
    Eigen::MatrixXd out(motion.num_frames(), num_dofs_);
    std::vector<Eigen::Vector3d> track;
    Eigen::VectorXd row(num_dofs_);
    for (int f = 0; f < motion.num_frames(); ++f) {
      fk.compute(motion.frame(f), pose);
      extract_frame(pose, fk.world_from_file(), row, &track);
      out.row(f) = row.transpose();
    }
    return out;
  }

 private:
  struct Resolved {
    int first = 0;
    int last = 0;
    int parent = -1;
    EulerOrder order;
    std::vector<int> components;
  };
  Skeleton skeleton_;
  std::vector<Eigen::Quaterniond> reference_global_;
  std::vector<Resolved> joints_;
  std::vector<Chain> dof_chains_;
  std::vector<std::string> dof_names_;
  int num_dofs_ = 0;
};

/// Derives a reference pose from a neutral take: the mean local rotation of every joint over frames
/// [first, first + count), with the skeleton root's heading turned (about the file's up axis) so that
/// the vector from `right_joint` to `left_joint` (e.g. the hip joints) points along file +X; in a
/// right-handed Y-up file the body then faces +Z, like the CMU cgspeed rest pose (X left, Y up,
/// Z forward). Quaternion mean: sign-aligned sum, normalised (accurate for the small spread of a
/// neutral take). Joints without rotation channels are omitted.
inline std::vector<ReferenceRotation> estimate_reference_pose(const Motion& m, int first, int count,
                                                              const std::string& left_joint,
                                                              const std::string& right_joint,
                                                              UpAxis up_axis = UpAxis::kY) {
  if (first < 0 || count <= 0 || first + count > m.num_frames()) {
    throw InvalidArgument("estimate_reference_pose(" + m.source + "): frame range out of bounds");
  }
  const Skeleton& s = m.skeleton;
  const auto n = static_cast<std::size_t>(s.num_joints());
  std::vector<Eigen::Vector4d> sum(n, Eigen::Vector4d::Zero());
  std::vector<Eigen::Quaterniond> mean(n, Eigen::Quaterniond::Identity());
  for (int f = first; f < first + count; ++f) {
    for (std::size_t j = 0; j < n; ++j) {
      Eigen::Vector4d q = joint_local_rotation(s.joint(static_cast<int>(j)), m.frame(f)).coeffs();
      if (f > first && q.dot(sum[j]) < 0.0) q = -q;
      sum[j] += q;
    }
  }
  for (std::size_t j = 0; j < n; ++j) {
    if (sum[j].norm() > 0.0) mean[j] = Eigen::Quaterniond(sum[j].normalized());
  }
  // Positions of the mean pose (OFFSETs only) to find the lateral direction.
  std::vector<Eigen::Quaterniond> g(n);
  std::vector<Eigen::Vector3d> p(n);
  for (std::size_t j = 0; j < n; ++j) {
    const Joint& joint = s.joint(static_cast<int>(j));
    if (joint.parent < 0) {
      g[j] = mean[j];
      p[j] = Eigen::Vector3d::Zero();
    } else {
      const auto pj = static_cast<std::size_t>(joint.parent);
      g[j] = g[pj] * mean[j];
      p[j] = p[pj] + g[pj] * joint.offset;
    }
  }
  const Eigen::Vector3d up = up_axis == UpAxis::kY ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  Eigen::Vector3d lateral = p[static_cast<std::size_t>(s.joint_index(left_joint))] -
                            p[static_cast<std::size_t>(s.joint_index(right_joint))];
  lateral -= lateral.dot(up) * up;
  if (lateral.norm() < 1e-12) {
    throw InvalidArgument("estimate_reference_pose: '" + left_joint + "' and '" + right_joint +
                          "' coincide in the horizontal plane");
  }
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  const double angle = std::atan2(lateral.cross(x).dot(up), lateral.dot(x));
  const Eigen::Quaterniond heading(Eigen::AngleAxisd(angle, up));
  std::vector<ReferenceRotation> out;
  for (std::size_t j = 0; j < n; ++j) {
    const Joint& joint = s.joint(static_cast<int>(j));
    bool rotates = false;
    for (ChannelType c : joint.channels) rotates = rotates || is_rotation(c);
    if (!rotates && joint.parent >= 0) continue;
    out.push_back({joint.name, joint.parent < 0 ? (heading * mean[j]).normalized() : mean[j]});
  }
  return out;
}

/// Convenience: joint angles of a motion (frames x 35, radians).
inline Eigen::MatrixXd extract_joint_angles(const BodyModel& model, const Motion& motion) {
  return JointAngleExtractor(model, motion.skeleton).extract(motion);
}

}  // namespace imupose
