// The person's body as a kinematic tree that the joint angles drive: what a viewer, a BVH exporter or
// a joint-position error needs to turn a pose's angle vector into joint positions.
//
// A BodySkeleton is measured once (from the person's training recordings, make_body_skeleton()) and
// travels with the model (model file section kind 5, models/README.md) and on the wire (skeleton_t).
// It holds
//  - segments: every joint of the BVH skeleton (parents first) with its OFFSET in metres in the
//    parent's frame, its REST rotation L0 (the body model's reference pose, identity where the body
//    model lists none) and its End Sites;
//  - joints: the body model's anatomical joints, each driving ONE segment with an Euler sequence,
//    and the dofs (angle-vector order, i.e. pose_t order) as components of those sequences.
//
// Angles -> segment rotations, the inverse of the extraction in body_model.hpp. There the anatomical
// rotation of a joint is A = W_p^-1 W_last with W_j = G_j G0_j^-1 (rotation of segment j away from
// its reference pose, in the reference pose's file-world axes) and p the parent of the joint's first
// skeleton joint. Here A = euler_to_quaternion(components, order) with the components the model does
// not carry (e.g. the pelvis heading) set to zero, and
//
//     W_j = W_parent * A      for the segment a joint drives (W_parent = identity for the root)
//     W_j = W_parent          for every other segment (it keeps its reference pose relative to its parent)
//     G_j = W_j * G0_j,   p_child = p_j + G_j * offset_child
//
// A body-model joint that spans several skeleton joints (CMU's Neck, Neck1, Head) is applied at its
// first one and the rest follow rigidly, which reproduces A between the parent and the last of them
// exactly (re-extracting the angles from such a pose gives them back). The root segment sits at the
// origin: the angles carry neither the root's translation nor its heading.
//
// Frames: lengths and rotations are in the BVH file's frame (up_axis says which of its axes is up);
// BodyKinematics reports positions and rotations in the right-handed Z-up world of kinematics.hpp
// (world_from_file(up_axis) applied at the root), like ForwardKinematics.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "imupose/motion/body_model.hpp"
#include "imupose/motion/bvh.hpp"
#include "imupose/motion/kinematics.hpp"

namespace imupose {

/// One rigid segment: a skeleton joint and the bones hanging from it.
struct BodySegment {
  std::string name;  ///< the skeleton joint's name, e.g. "LeftUpLeg"
  int parent = -1;   ///< index of the parent segment (smaller than this one's), -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< metres, from the parent's origin, parent frame
  Eigen::Quaterniond rest_rotation = Eigen::Quaterniond::Identity();  ///< local rotation L0, reference pose
  std::vector<Eigen::Vector3d> end_sites;  ///< End Site offsets (metres, this segment's frame)
};

/// An anatomical joint: one Euler sequence that rotates `segment` relative to its parent.
struct BodySkeletonJoint {
  std::string name;  ///< e.g. "left_knee"
  Chain chain = Chain::kTorso;
  int segment = 0;  ///< the segment it drives
  EulerOrder order;
  std::vector<BodyDof> dofs;  ///< 1..3 components of `order`, in angle-vector order
};

struct BodySkeleton {
  std::string body_model;       ///< name of the body model the joints come from, e.g. "cmu_cgspeed"
  UpAxis up_axis = UpAxis::kY;  ///< which axis of the segments' (file) frame points up
  std::vector<BodySegment> segments;
  std::vector<BodySkeletonJoint> joints;

  [[nodiscard]] int num_segments() const noexcept { return static_cast<int>(segments.size()); }
  [[nodiscard]] int num_dofs() const noexcept {
    int n = 0;
    for (const BodySkeletonJoint& j : joints) n += static_cast<int>(j.dofs.size());
    return n;
  }
  /// The angle-vector names (joints in order, their dofs in order).
  [[nodiscard]] std::vector<std::string> dof_names() const {
    std::vector<std::string> out;
    for (const BodySkeletonJoint& j : joints) {
      for (const BodyDof& d : j.dofs) out.push_back(d.name);
    }
    return out;
  }
  /// Index of the segment called `name`, or -1.
  [[nodiscard]] int find_segment(const std::string& name) const noexcept {
    for (std::size_t i = 0; i < segments.size(); ++i) {
      if (segments[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }

  /// Structural checks; returns the problems (empty = valid): at least one segment, exactly one root
  /// (segment 0), parents before children, unique non-empty names, finite offsets, unit rest
  /// rotations; per joint a valid order, a segment in range that no other joint drives, 1..3 dofs with
  /// distinct components 0..2; unique dof names.
  [[nodiscard]] std::vector<std::string> problems() const {
    std::vector<std::string> out;
    if (segments.empty()) out.push_back("no segments");
    for (std::size_t i = 0; i < segments.size(); ++i) {
      const BodySegment& s = segments[i];
      const std::string where = "segment " + std::to_string(i) + " '" + s.name + "'";
      if (s.name.empty()) out.push_back("segment " + std::to_string(i) + " has an empty name");
      if (i == 0 && s.parent != -1) out.push_back(where + ": the first segment must be the root (parent -1)");
      if (i > 0 && (s.parent < 0 || s.parent >= static_cast<int>(i)))
        out.push_back(where + ": parent " + std::to_string(s.parent) + " out of range; expected 0.." +
                      std::to_string(i - 1));
      if (!s.offset.allFinite()) out.push_back(where + ": offset is not finite");
      for (const Eigen::Vector3d& e : s.end_sites) {
        if (!e.allFinite()) out.push_back(where + ": an end site is not finite");
      }
      if (!s.rest_rotation.coeffs().allFinite() || std::abs(s.rest_rotation.norm() - 1.0) > 1e-6)
        out.push_back(where + ": rest rotation is not a unit quaternion");
      for (std::size_t k = 0; k < i; ++k) {
        if (segments[k].name == s.name) out.push_back(where + ": name used twice");
      }
    }
    std::vector<std::string> names;
    for (std::size_t j = 0; j < joints.size(); ++j) {
      const BodySkeletonJoint& bj = joints[j];
      const std::string where = "joint " + std::to_string(j) + " '" + bj.name + "'";
      if (!bj.order.valid()) out.push_back(where + ": invalid Euler order");
      if (bj.segment < 0 || bj.segment >= num_segments())
        out.push_back(where + ": segment " + std::to_string(bj.segment) + " out of range");
      for (std::size_t k = 0; k < j; ++k) {
        if (joints[k].segment == bj.segment)
          out.push_back(where + ": drives the same segment as joint " + std::to_string(k));
      }
      if (bj.dofs.empty() || bj.dofs.size() > 3)
        out.push_back(where + ": " + std::to_string(bj.dofs.size()) + " dofs; expected 1..3");
      for (std::size_t a = 0; a < bj.dofs.size(); ++a) {
        const int c = bj.dofs[a].component;
        if (c < 0 || c > 2) out.push_back(where + ": component " + std::to_string(c) + "; expected 0..2");
        for (std::size_t b = 0; b < a; ++b) {
          if (bj.dofs[b].component == c) out.push_back(where + ": component " + std::to_string(c) + " twice");
        }
        for (const std::string& n : names) {
          if (n == bj.dofs[a].name) out.push_back("dof name '" + n + "' used twice");
        }
        names.push_back(bj.dofs[a].name);
      }
    }
    return out;
  }
  /// Throws InvalidArgument listing problems() when there are any.
  void validate() const {
    const std::vector<std::string> p = problems();
    if (p.empty()) return;
    std::string msg = "body skeleton '" + body_model + "':";
    for (const std::string& s : p) msg += " " + s + ";";
    throw InvalidArgument(msg);
  }
};

/// Measures the body skeleton of `skeleton` (lengths in metres, i.e. read with the body model's
/// length_scale) as `model` maps it. Throws InvalidArgument when the model does not fit the skeleton
/// (as JointAngleExtractor does).
inline BodySkeleton make_body_skeleton(const BodyModel& model, const Skeleton& skeleton) {
  const JointAngleExtractor check(model, skeleton);  // validates the model and the fit
  (void)check;
  BodySkeleton out;
  out.body_model = model.name;
  out.up_axis = model.up_axis;
  for (const Joint& j : skeleton.joints()) {
    BodySegment s;
    s.name = j.name;
    s.parent = j.parent;
    s.offset = j.offset;
    s.end_sites = j.end_sites;
    out.segments.push_back(std::move(s));
  }
  for (const ReferenceRotation& r : model.reference_pose) {
    out.segments[static_cast<std::size_t>(skeleton.joint_index(r.joint))].rest_rotation =
        r.rotation.normalized();
  }
  for (const BodyJoint& bj : model.joints) {
    out.joints.push_back(
        {bj.name, bj.chain, skeleton.joint_index(bj.skeleton_joints.front()), bj.order, bj.dofs});
  }
  return out;
}

/// The mean of bodies of one topology (the same segment names and parents, the same joints): offsets
/// and end sites averaged, everything else from the first. For a performer measured on several
/// takes. Throws InvalidArgument when `bodies` is empty or the topologies differ.
inline BodySkeleton mean_body_skeleton(const std::vector<BodySkeleton>& bodies) {
  if (bodies.empty()) throw InvalidArgument("mean_body_skeleton: no bodies");
  BodySkeleton out = bodies.front();
  for (std::size_t b = 1; b < bodies.size(); ++b) {
    const BodySkeleton& o = bodies[b];
    bool same = o.segments.size() == out.segments.size() && o.dof_names() == out.dof_names() &&
                o.joints.size() == out.joints.size();
    for (std::size_t i = 0; same && i < o.segments.size(); ++i) {
      same = o.segments[i].name == out.segments[i].name && o.segments[i].parent == out.segments[i].parent &&
             o.segments[i].end_sites.size() == out.segments[i].end_sites.size();
    }
    for (std::size_t k = 0; same && k < o.joints.size(); ++k)
      same = o.joints[k].segment == out.joints[k].segment;
    if (!same)
      throw InvalidArgument("mean_body_skeleton: body " + std::to_string(b) + " ('" + o.body_model +
                            "') has another topology than body 0 ('" + out.body_model + "')");
    for (std::size_t i = 0; i < o.segments.size(); ++i) {
      out.segments[i].offset += o.segments[i].offset;
      for (std::size_t e = 0; e < o.segments[i].end_sites.size(); ++e)
        out.segments[i].end_sites[e] += o.segments[i].end_sites[e];
    }
  }
  const double n = static_cast<double>(bodies.size());
  for (BodySegment& s : out.segments) {
    s.offset /= n;
    for (Eigen::Vector3d& e : s.end_sites) e /= n;
  }
  return out;
}

/// The body model a BodySkeleton carries (each joint on its one segment, the rest pose as reference),
/// so JointAngleExtractor reads angles from motions of to_bvh_skeleton().
inline BodyModel body_model_of(const BodySkeleton& body) {
  BodyModel m;
  m.name = body.body_model;
  m.up_axis = body.up_axis;
  for (const BodySkeletonJoint& j : body.joints) {
    m.joints.push_back(
        {j.name, j.chain, {body.segments.at(static_cast<std::size_t>(j.segment)).name}, j.order, j.dofs});
  }
  for (const BodySegment& s : body.segments) {
    if (!s.rest_rotation.coeffs().isApprox(Eigen::Quaterniond::Identity().coeffs(), 0.0))
      m.reference_pose.push_back({s.name, s.rest_rotation});
  }
  return m;
}

/// Kinematic state of a BodySkeleton for one angle vector, indexed by segment (Z-up world).
struct BodyPose {
  std::vector<Eigen::Quaterniond> local_rotation;  ///< L_j: segment frame -> parent frame (root: file world)
  std::vector<Eigen::Quaterniond> rotation;        ///< G_j: segment frame -> Z-up world
  std::vector<Eigen::Vector3d> position;           ///< segment origin (joint centre), metres, root at 0
  std::vector<Eigen::Vector3d> end_site_position;  ///< End Sites, segments in order, each segment's in order
};

/// Joint positions and segment orientations from a pose's angle vector (see the file comment).
class BodyKinematics {
 public:
  /// Validates `body` (InvalidArgument listing its problems).
  explicit BodyKinematics(BodySkeleton body) : body_(std::move(body)) {
    body_.validate();
    const auto n = static_cast<std::size_t>(body_.num_segments());
    rest_global_.resize(n);
    driven_by_.assign(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
      const BodySegment& s = body_.segments[i];
      rest_global_[i] =
          s.parent < 0 ? s.rest_rotation.normalized()
                       : (rest_global_[static_cast<std::size_t>(s.parent)] * s.rest_rotation).normalized();
      num_end_sites_ += static_cast<int>(s.end_sites.size());
    }
    int first = 0;
    for (std::size_t k = 0; k < body_.joints.size(); ++k) {
      driven_by_[static_cast<std::size_t>(body_.joints[k].segment)] = static_cast<int>(k);
      joint_first_dof_.push_back(first);
      first += static_cast<int>(body_.joints[k].dofs.size());
    }
    world_from_file_ = world_from_file(body_.up_axis);
  }

  [[nodiscard]] const BodySkeleton& body() const noexcept { return body_; }
  [[nodiscard]] int num_dofs() const noexcept { return body_.num_dofs(); }

  [[nodiscard]] BodyPose make_pose() const {
    const auto n = static_cast<std::size_t>(body_.num_segments());
    BodyPose p;
    p.local_rotation.assign(n, Eigen::Quaterniond::Identity());
    p.rotation.assign(n, Eigen::Quaterniond::Identity());
    p.position.assign(n, Eigen::Vector3d::Zero());
    p.end_site_position.assign(static_cast<std::size_t>(num_end_sites_), Eigen::Vector3d::Zero());
    return p;
  }

  /// Anatomical rotation A of joint `k` from `angles` (num_dofs() values, radians).
  [[nodiscard]] Eigen::Quaterniond joint_rotation(const Eigen::Ref<const Eigen::VectorXd>& angles,
                                                  int k) const noexcept {
    const BodySkeletonJoint& j = body_.joints[static_cast<std::size_t>(k)];
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    Eigen::Index d = joint_first_dof_[static_cast<std::size_t>(k)];
    for (const BodyDof& dof : j.dofs) e[dof.component] = angles[d++];
    return euler_to_quaternion(e, j.order);
  }

  /// Computes `pose` (from make_pose(); allocates nothing) for one angle vector.
  void compute(const Eigen::Ref<const Eigen::VectorXd>& angles, BodyPose& pose) const {
    if (angles.size() != num_dofs()) {
      throw InvalidArgument("BodyKinematics::compute: " + std::to_string(angles.size()) +
                            " angles; the body skeleton has " + std::to_string(num_dofs()) + " dofs");
    }
    if (pose.rotation.size() != rest_global_.size() ||
        pose.end_site_position.size() != static_cast<std::size_t>(num_end_sites_))
      pose = make_pose();
    // W_j (file-world axes) is only needed while walking down the tree; keep it in local_rotation's
    // slot until L_j is known: L_j = G_parent^-1 G_j.
    std::size_t site = 0;
    for (std::size_t i = 0; i < rest_global_.size(); ++i) {
      const BodySegment& s = body_.segments[i];
      const int k = driven_by_[i];
      Eigen::Quaterniond w_parent = Eigen::Quaterniond::Identity();
      Eigen::Quaterniond g_parent_file = Eigen::Quaterniond::Identity();
      if (s.parent >= 0) {
        const auto p = static_cast<std::size_t>(s.parent);
        g_parent_file = world_from_file_.conjugate() * pose.rotation[p];
        w_parent = g_parent_file * rest_global_[p].conjugate();
      }
      const Eigen::Quaterniond w = k >= 0 ? w_parent * joint_rotation(angles, k) : w_parent;
      const Eigen::Quaterniond g_file = (w * rest_global_[i]).normalized();
      pose.local_rotation[i] = (g_parent_file.conjugate() * g_file).normalized();
      pose.rotation[i] = (world_from_file_ * g_file).normalized();
      if (s.parent < 0) {
        pose.position[i] = Eigen::Vector3d::Zero();
      } else {
        const auto p = static_cast<std::size_t>(s.parent);
        pose.position[i] = pose.position[p] + pose.rotation[p] * s.offset;
      }
      for (const Eigen::Vector3d& e : s.end_sites)
        pose.end_site_position[site++] = pose.position[i] + pose.rotation[i] * e;
    }
  }

  [[nodiscard]] BodyPose compute(const Eigen::Ref<const Eigen::VectorXd>& angles) const {
    BodyPose p = make_pose();
    compute(angles, p);
    return p;
  }

 private:
  BodySkeleton body_;
  std::vector<Eigen::Quaterniond> rest_global_;  ///< G0_j in the file frame
  std::vector<int> driven_by_;                   ///< per segment: the joint driving it, or -1
  std::vector<int> joint_first_dof_;
  Eigen::Quaterniond world_from_file_ = Eigen::Quaterniond::Identity();
  int num_end_sites_ = 0;
};

/// Segment origins (metres, Z-up world, root at the origin) for one angle vector.
inline std::vector<Eigen::Vector3d> body_joint_positions(const BodySkeleton& body,
                                                         const Eigen::Ref<const Eigen::VectorXd>& angles) {
  return BodyKinematics(body).compute(angles).position;
}

/// The BVH skeleton of a body: one joint per segment with its offset and end sites, the root with
/// 6 channels (Xposition Yposition Zposition Zrotation Xrotation Yrotation), every other joint with
/// 3 rotations (Zrotation Xrotation Yrotation). Lengths in metres (Motion::length_scale 1).
inline Skeleton to_bvh_skeleton(const BodySkeleton& body) {
  Skeleton s;
  for (const BodySegment& seg : body.segments) {
    Joint j;
    j.name = seg.name;
    j.parent = seg.parent;
    j.offset = seg.offset;
    if (seg.parent < 0)
      j.channels = {ChannelType::kXposition, ChannelType::kYposition, ChannelType::kZposition};
    j.channels.insert(j.channels.end(),
                      {ChannelType::kZrotation, ChannelType::kXrotation, ChannelType::kYrotation});
    const int index = s.add_joint(std::move(j));
    for (const Eigen::Vector3d& e : seg.end_sites) s.add_end_site(index, e);
  }
  return s;
}

/// A Motion of to_bvh_skeleton(body) from angle vectors (rows of `angles`, frames x num_dofs(),
/// radians): per frame the local rotations of BodyKinematics as Z-X-Y channels (continuous over
/// time), the root translation its OFFSET. ForwardKinematics of the result puts every joint where
/// BodyKinematics does, and JointAngleExtractor(body_model_of(body), ...) reads `angles` back.
inline Motion body_motion(const BodySkeleton& body, const Eigen::Ref<const Eigen::MatrixXd>& angles,
                          double frame_time) {
  const BodyKinematics kin(body);
  Motion m;
  m.skeleton = to_bvh_skeleton(body);
  m.frame_time = frame_time;
  m.length_scale = 1.0;
  m.frames.setZero(angles.rows(), m.skeleton.num_channels());
  BodyPose pose = kin.make_pose();
  const EulerOrder zxy{{2, 0, 1}};
  std::vector<Eigen::Vector3d> previous(static_cast<std::size_t>(body.num_segments()),
                                        Eigen::Vector3d::Zero());
  for (Eigen::Index f = 0; f < angles.rows(); ++f) {
    kin.compute(angles.row(f).transpose(), pose);
    for (int j = 0; j < m.skeleton.num_joints(); ++j) {
      const Joint& joint = m.skeleton.joint(j);
      const auto uj = static_cast<std::size_t>(j);
      int c = joint.first_channel;
      if (joint.parent < 0) {
        for (int a = 0; a < 3; ++a) m.frames(f, c++) = joint.offset[a];
      }
      const Eigen::Vector3d e = f == 0 ? quaternion_to_euler(pose.local_rotation[uj], zxy)
                                       : euler_closest_to(pose.local_rotation[uj], zxy, previous[uj]);
      previous[uj] = e;
      for (int a = 0; a < 3; ++a) m.frames(f, c++) = e[a];
    }
  }
  return m;
}

}  // namespace imupose
