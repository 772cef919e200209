// Virtual orientation sensors: what a sensor strapped to a body segment would report, computed from
// the segment's global orientation (kinematics.hpp, Z-up world). Paper Section 2.1 / 3.5: sensors on
// the left/right forearm near the wrist and on the left/right shin; 3- and 2-sensor layouts.
//
// A sensor on segment j with mounting rotation M (sensor frame expressed in the segment frame) has the
// world orientation  R_world_sensor = G_j * M  and reports yaw/pitch/roll of it (orientation.hpp).
// Only the segment's orientation matters, so "near the wrist" is just the forearm segment.
//
// Default mounting: the sensor's x axis along the bone, pointing distally (segment origin -> child
// joint / End Site), as a strap-on board lies along the limb; M is the minimal rotation taking the
// segment's local x axis onto that direction (identity for skeletons whose bones run along local +x,
// like Bandai Namco's Maya rigs; a half turn about local z for bones along -x). A hanging limb then
// sits at pitch +90 deg, the singularity that the gravity features avoid (sensor_features.hpp). Any
// further rotation of the board about the bone (`extra`) only adds a constant to roll: the sensor
// frame is R*Rx(a) = Rz*Ry*Rx(roll + a).
//
// Anatomical mounting (used whenever a reference pose is given, as the dataset builder does with the
// body model's standing reference pose): x along the bone as above, and the board's z axis (out of
// the skin) pointing to the body side of the site (body left for left sites, right for right sites;
// the body's left is the direction from the right to the left shin joint in the reference pose); when
// the bone itself runs sideways (a T-pose arm) z points up instead, which is where a sideways z ends
// up when that arm is lowered. So the same strap position results on any skeleton (CMU's T-pose
// reference and Bandai's arms-down reference agree). Why this choice: a limb swinging in the
// sagittal plane through the vertical has its roll flip by 180 deg at the singularity whatever the
// mounting; with z lateral it flips between +90 and -90 deg, as far as possible from the +-180 deg
// wrap of the pitch_roll features. (Measured on the recordings: with the minimal-rotation mounting
// the CMU shins' rolls clustered at +-170 deg, right on the wrap.)
//
// Site -> joint: by default the first joint of the skeleton whose name matches a per-site list of
// common names (CMU cgspeed, Bandai Namco, Mixamo/Unreal/Unity style; see site_joint_candidates()).
// A caller can override it per site (SitePlacement below; the dataset builder takes them in its options).
#pragma once

#include "imupose/core/error.hpp"
#include "imupose/core/orientation.hpp"
#include "imupose/motion/body_model.hpp"
#include "imupose/motion/bvh.hpp"
#include "imupose/motion/kinematics.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace imupose {

/// The paper's four sensor sites.
enum class BodySite { kLeftWrist = 0, kRightWrist = 1, kLeftShin = 2, kRightShin = 3 };

inline constexpr std::array<BodySite, 4> kAllSites{BodySite::kLeftWrist, BodySite::kRightWrist,
                                                   BodySite::kLeftShin, BodySite::kRightShin};

/// "left_wrist", "right_wrist", "left_shin", "right_shin" (names used in feature names and logs).
[[nodiscard]] inline std::string_view site_name(BodySite site) noexcept {
  switch (site) {
    case BodySite::kLeftWrist:
      return "left_wrist";
    case BodySite::kRightWrist:
      return "right_wrist";
    case BodySite::kLeftShin:
      return "left_shin";
    case BodySite::kRightShin:
      return "right_shin";
  }
  return "unknown";
}

/// Inverse of site_name(); throws InvalidArgument listing the valid names.
[[nodiscard]] inline BodySite parse_site(std::string_view name) {
  for (BodySite s : kAllSites)
    if (site_name(s) == name) return s;
  throw InvalidArgument("unknown body site '" + std::string(name) +
                        "' (expected left_wrist, right_wrist, left_shin or right_shin)");
}

/// Sensor layouts of paper Section 3.5: 4 = all sites; 3 = left wrist, right wrist, left shin;
/// 2 = left wrist, right shin. Throws InvalidArgument for other counts.
[[nodiscard]] inline std::vector<BodySite> sensor_layout(int sensors) {
  switch (sensors) {
    case 4:
      return {kAllSites.begin(), kAllSites.end()};
    case 3:
      return {BodySite::kLeftWrist, BodySite::kRightWrist, BodySite::kLeftShin};
    case 2:
      return {BodySite::kLeftWrist, BodySite::kRightShin};
    default:
      break;
  }
  throw InvalidArgument("sensor layout with " + std::to_string(sensors) + " sensors: expected 4, 3 or 2");
}

/// Throws InvalidArgument for an empty layout or a site listed twice: the feature vector would hold the
/// same sensor twice, and a model trained on it could never be fed by poseserver (which serves each
/// site by exactly one input).
inline void validate_layout(const std::vector<BodySite>& layout) {
  if (layout.empty()) throw InvalidArgument("sensor layout: no sites selected");
  for (std::size_t i = 0; i < layout.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (layout[i] == layout[j])
        throw InvalidArgument("sensor layout: site '" + std::string(site_name(layout[i])) +
                              "' is listed twice");
}

/// Names of the sites of a layout, in order.
[[nodiscard]] inline std::vector<std::string> site_names(const std::vector<BodySite>& layout) {
  std::vector<std::string> out;
  out.reserve(layout.size());
  for (BodySite s : layout) out.emplace_back(site_name(s));
  return out;
}

/// Joint names tried, in order, for a site (exact match first, then case-insensitive).
[[nodiscard]] inline std::vector<std::string_view> site_joint_candidates(BodySite site) {
  switch (site) {
    case BodySite::kLeftWrist:
      return {"LeftForeArm", "LowerArm_L", "LeftLowerArm", "lowerarm_l",
              "l_forearm",   "forearm_l",  "LeftElbow"};
    case BodySite::kRightWrist:
      return {"RightForeArm", "LowerArm_R", "RightLowerArm", "lowerarm_r",
              "r_forearm",    "forearm_r",  "RightElbow"};
    case BodySite::kLeftShin:
      return {"LeftLeg", "LowerLeg_L", "LeftLowerLeg", "LeftShin", "calf_l", "l_shin", "shin_l", "LeftKnee"};
    case BodySite::kRightShin:
      return {"RightLeg", "LowerLeg_R", "RightLowerLeg", "RightShin",
              "calf_r",   "r_shin",     "shin_r",        "RightKnee"};
  }
  return {};
}

namespace detail {
[[nodiscard]] inline bool iequals(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}
}  // namespace detail

/// Index of the skeleton joint carrying `site`'s sensor by the default name table, or -1.
[[nodiscard]] inline int find_site_joint(const Skeleton& skeleton, BodySite site) {
  const auto candidates = site_joint_candidates(site);
  for (std::string_view c : candidates) {
    const int j = skeleton.find_joint(c);
    if (j >= 0) return j;
  }
  for (std::string_view c : candidates)
    for (int j = 0; j < skeleton.num_joints(); ++j)
      if (detail::iequals(skeleton.joint(j).name, c)) return j;
  return -1;
}

/// Bone direction of joint `j` in its own frame: towards its first child with a non-zero offset,
/// else its first non-zero End Site. Throws InvalidArgument when the joint has neither (a sensor on
/// it would have no defined long axis).
[[nodiscard]] inline Eigen::Vector3d bone_direction(const Skeleton& skeleton, int j) {
  const Joint& joint = skeleton.joint(j);
  for (int c : joint.children) {
    const Eigen::Vector3d o = skeleton.joint(c).offset;
    if (o.norm() > 1e-9) return o.normalized();
  }
  for (const Eigen::Vector3d& e : joint.end_sites)
    if (e.norm() > 1e-9) return e.normalized();
  throw InvalidArgument("joint '" + joint.name +
                        "' has no child or End Site with a non-zero offset: "
                        "cannot orient a sensor along its bone");
}

/// Default mounting of a sensor on joint `j` (file comment): minimal rotation of local x onto the bone,
/// followed by `extra` (sensor frame relative to that default, e.g. a turn about the bone).
[[nodiscard]] inline Eigen::Quaterniond default_mounting(
    const Skeleton& skeleton, int j, const Eigen::Quaterniond& extra = Eigen::Quaterniond::Identity()) {
  const Eigen::Vector3d d = bone_direction(skeleton, j);
  Eigen::Quaterniond m;
  if (d.x() < -1.0 + 1e-12) {
    // Anti-parallel: FromTwoVectors' axis choice is arbitrary there; a half turn about z is the
    // mirror image of the +x case (keeps local z, flips y), as for Bandai's right-side bones.
    m = Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()));
  } else {
    m = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), d);
  }
  return (m * extra).normalized();
}

/// Pose (global rotations and positions, Z-up world) of a skeleton whose joints have the given local
/// rotations (joints not listed: identity) and their OFFSETs as translations, e.g. a body model's
/// reference pose. Throws InvalidArgument naming a listed joint the skeleton does not have.
[[nodiscard]] inline Pose reference_pose(const Skeleton& skeleton,
                                         const std::vector<ReferenceRotation>& rotations, UpAxis up_axis) {
  const auto n = static_cast<std::size_t>(skeleton.num_joints());
  std::vector<Eigen::Quaterniond> local(n, Eigen::Quaterniond::Identity());
  for (const ReferenceRotation& r : rotations)
    local[static_cast<std::size_t>(skeleton.joint_index(r.joint))] = r.rotation;
  const Eigen::Quaterniond world = world_from_file(up_axis);
  Pose p;
  p.local_rotation = local;
  p.global_rotation.resize(n);
  p.global_position.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const Joint& joint = skeleton.joint(static_cast<int>(j));
    if (joint.parent < 0) {
      p.global_rotation[j] = (world * local[j]).normalized();
      p.global_position[j] = world * joint.offset;
    } else {
      const auto q = static_cast<std::size_t>(joint.parent);
      p.global_rotation[j] = (p.global_rotation[q] * local[j]).normalized();
      p.global_position[j] = p.global_position[q] + p.global_rotation[q] * joint.offset;
    }
  }
  return p;
}

/// The body's left (unit, horizontal in the Z-up world) in a pose: from the right to the left shin
/// joint, else from the right to the left wrist joint. Throws InvalidArgument when neither pair exists
/// or the pair is vertically aligned.
[[nodiscard]] inline Eigen::Vector3d body_left_direction(const Skeleton& skeleton, const Pose& pose) {
  const std::pair<BodySite, BodySite> pairs[] = {{BodySite::kLeftShin, BodySite::kRightShin},
                                                 {BodySite::kLeftWrist, BodySite::kRightWrist}};
  for (const auto& [l, r] : pairs) {
    const int jl = find_site_joint(skeleton, l), jr = find_site_joint(skeleton, r);
    if (jl < 0 || jr < 0) continue;
    Eigen::Vector3d d = pose.global_position[static_cast<std::size_t>(jl)] -
                        pose.global_position[static_cast<std::size_t>(jr)];
    d.z() = 0.0;
    if (d.norm() > 1e-9) return d.normalized();
  }
  throw InvalidArgument(
      "cannot tell the body's left from the skeleton: no left/right shin or wrist joints apart");
}

/// Anatomical mounting of a sensor at `site` on joint `j` (file comment) given a reference pose and the
/// body's left direction in it, followed by `extra`.
[[nodiscard]] inline Eigen::Quaterniond anatomical_mounting(
    const Skeleton& skeleton, const Pose& reference, int j, BodySite site, const Eigen::Vector3d& left,
    const Eigen::Quaterniond& extra = Eigen::Quaterniond::Identity()) {
  const Eigen::Quaterniond g = reference.global_rotation[static_cast<std::size_t>(j)];
  const Eigen::Vector3d x = (g * bone_direction(skeleton, j)).normalized();
  const bool left_side = site == BodySite::kLeftWrist || site == BodySite::kLeftShin;
  const Eigen::Vector3d outward = left_side ? left : Eigen::Vector3d(-left);
  Eigen::Vector3d z = outward - outward.dot(x) * x;
  if (z.norm() < 0.5) {  // bone within 30 deg of the lateral axis: z up instead
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    z = up - up.dot(x) * x;
  }
  z.normalize();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return (g.conjugate() * Eigen::Quaterniond(r) * extra).normalized();
}

/// One virtual sensor: a site, the joint (segment) it is strapped to and its mounting.
struct VirtualSensor {
  BodySite site = BodySite::kLeftWrist;
  int joint = -1;
  Eigen::Quaterniond mounting = Eigen::Quaterniond::Identity();  ///< sensor frame in the segment frame

  /// Sensor orientation (sensor -> Z-up world) given the segment's global orientation.
  [[nodiscard]] Eigen::Quaterniond orientation(const Eigen::Quaterniond& segment_global) const noexcept {
    return (segment_global * mounting).normalized();
  }
  [[nodiscard]] Eigen::Vector3d ypr(const Eigen::Quaterniond& segment_global) const noexcept {
    return quaternion_to_ypr(orientation(segment_global));
  }
  /// From a forward-kinematics pose (joint must be valid for it).
  [[nodiscard]] Eigen::Vector3d ypr(const Pose& pose) const noexcept {
    return ypr(pose.global_rotation[static_cast<std::size_t>(joint)]);
  }
};

/// Placement of one site: explicit joint name (empty: default table) and extra mounting rotation.
struct SitePlacement {
  BodySite site = BodySite::kLeftWrist;
  std::string joint;  ///< empty = find_site_joint()
  Eigen::Quaterniond extra = Eigen::Quaterniond::Identity();
};

/// Virtual sensors for a layout on a skeleton. `placements` may override the joint or mounting of some
/// sites (others use the defaults). With a `reference` pose the mounting is anatomical_mounting(),
/// else default_mounting(). Throws InvalidArgument naming the site when a site cannot be placed, and
/// for a layout validate_layout() refuses.
[[nodiscard]] inline std::vector<VirtualSensor> make_virtual_sensors(
    const Skeleton& skeleton, const std::vector<BodySite>& layout,
    const std::vector<SitePlacement>& placements = {}, const Pose* reference = nullptr) {
  validate_layout(layout);
  Eigen::Vector3d left = Eigen::Vector3d::UnitX();
  if (reference != nullptr) left = body_left_direction(skeleton, *reference);
  std::vector<VirtualSensor> out;
  out.reserve(layout.size());
  for (BodySite site : layout) {
    const SitePlacement* placement = nullptr;
    for (const SitePlacement& p : placements)
      if (p.site == site) placement = &p;
    int j = -1;
    if (placement != nullptr && !placement->joint.empty()) {
      j = skeleton.find_joint(placement->joint);
      if (j < 0)
        throw InvalidArgument("sensor site " + std::string(site_name(site)) + ": joint '" + placement->joint +
                              "' is not in the skeleton");
    } else {
      j = find_site_joint(skeleton, site);
      if (j < 0) {
        std::string names;
        for (std::string_view c : site_joint_candidates(site))
          names += (names.empty() ? "" : ", ") + std::string(c);
        throw InvalidArgument("sensor site " + std::string(site_name(site)) +
                              ": no joint of the skeleton matches the default names (" + names +
                              "); name the joint in the body model / sensor-site file");
      }
    }
    VirtualSensor s;
    s.site = site;
    s.joint = j;
    const Eigen::Quaterniond extra = placement != nullptr ? placement->extra : Eigen::Quaterniond::Identity();
    s.mounting = reference != nullptr ? anatomical_mounting(skeleton, *reference, j, site, left, extra)
                                      : default_mounting(skeleton, j, extra);
    out.push_back(s);
  }
  return out;
}

/// Yaw/pitch/roll of every sensor over a sequence of poses: one frames x 3 matrix per sensor.
[[nodiscard]] inline std::vector<Eigen::MatrixX3d> sensor_tracks(const std::vector<VirtualSensor>& sensors,
                                                                 const std::vector<Pose>& poses) {
  std::vector<Eigen::MatrixX3d> out(sensors.size(),
                                    Eigen::MatrixX3d(static_cast<Eigen::Index>(poses.size()), 3));
  for (std::size_t f = 0; f < poses.size(); ++f)
    for (std::size_t s = 0; s < sensors.size(); ++s)
      out[s].row(static_cast<Eigen::Index>(f)) = sensors[s].ypr(poses[f]).transpose();
  return out;
}

}  // namespace imupose
