// BVH motion capture files: skeleton (hierarchy, OFFSETs, channels, End Sites) and motion (frames of
// channel values, frame time).
//
// Units inside imupose are SI: rotation channels are stored in RADIANS (BVH files hold degrees) and
// lengths (OFFSETs, End Sites, position channels) are multiplied by BvhOptions::length_scale, the
// number of metres per BVH unit. A BVH file has no unit field, so the scale comes from the caller,
// usually the body model (CMU cgspeed: 0.05644 m, Bandai Namco: 0.01 m); with the default 1.0 lengths
// stay in file units. Motion::length_scale records what was applied.
//
// The reader accepts any number of channels per joint in any order (3 rotations, 6 = 3 positions + 3
// rotations, or others), several End Sites, CRLF or LF line ends, tabs or spaces, joint names with
// spaces. Malformed input throws FormatError "<source>:<line>: <what>; expected <what>".
#pragma once

#include <cstdint>
#include <filesystem>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "imupose/core/error.hpp"

namespace imupose {

enum class ChannelType : std::uint8_t {
  kXposition,
  kYposition,
  kZposition,
  kXrotation,
  kYrotation,
  kZrotation
};

constexpr bool is_rotation(ChannelType c) noexcept {
  return c >= ChannelType::kXrotation;
}
constexpr bool is_position(ChannelType c) noexcept {
  return c <= ChannelType::kZposition;
}
/// 0 = X, 1 = Y, 2 = Z.
constexpr int channel_axis(ChannelType c) noexcept {
  return static_cast<int>(c) % 3;
}

inline std::string_view channel_name(ChannelType c) noexcept {
  constexpr std::string_view kNames[] = {"Xposition", "Yposition", "Zposition",
                                         "Xrotation", "Yrotation", "Zrotation"};
  return kNames[static_cast<int>(c)];
}

/// One joint (BVH ROOT or JOINT). Joints are stored parents-first (index order = file order).
struct Joint {
  std::string name;
  int parent = -1;                                   ///< index of the parent joint, -1 for a root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< OFFSET from the parent (scaled)
  std::vector<ChannelType> channels;                 ///< in file order
  int first_channel = 0;                             ///< column of channels[0] in Motion::frames
  std::vector<int> children;
  std::vector<Eigen::Vector3d> end_sites;  ///< End Site OFFSETs (scaled), usually 0 or 1

  int num_channels() const noexcept { return static_cast<int>(channels.size()); }
  bool has_position_channels() const noexcept {
    for (ChannelType c : channels) {
      if (is_position(c)) return true;
    }
    return false;
  }
};

/// A joint hierarchy. Built by the BVH reader or by hand with add_joint() (tests, synthetic bodies).
class Skeleton {
 public:
  /// Appends a joint; `joint.parent` must be -1 or an existing index. Sets first_channel and the
  /// parent's children list. Returns the new joint's index. Throws InvalidArgument on a bad parent or
  /// a duplicate name.
  int add_joint(Joint joint) {
    const int index = num_joints();
    if (joint.parent < -1 || joint.parent >= index) {
      throw InvalidArgument("Skeleton::add_joint('" + joint.name + "'): parent index " +
                            std::to_string(joint.parent) + " out of range; expected -1.." +
                            std::to_string(index - 1));
    }
    if (find_joint(joint.name) >= 0) {
      throw InvalidArgument("Skeleton::add_joint: duplicate joint name '" + joint.name + "'");
    }
    joint.first_channel = num_channels_;
    joint.children.clear();
    num_channels_ += joint.num_channels();
    if (joint.parent >= 0) joints_[static_cast<std::size_t>(joint.parent)].children.push_back(index);
    joints_.push_back(std::move(joint));
    return index;
  }

  /// Adds an End Site OFFSET to joint `index`.
  void add_end_site(int index, const Eigen::Vector3d& offset) {
    joints_.at(static_cast<std::size_t>(index)).end_sites.push_back(offset);
  }

  int num_joints() const noexcept { return static_cast<int>(joints_.size()); }
  int num_channels() const noexcept { return num_channels_; }
  const std::vector<Joint>& joints() const noexcept { return joints_; }
  const Joint& joint(int index) const { return joints_.at(static_cast<std::size_t>(index)); }

  /// Index of the joint called `name` (exact, case-sensitive), or -1.
  int find_joint(std::string_view name) const noexcept {
    for (std::size_t i = 0; i < joints_.size(); ++i) {
      if (joints_[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }
  /// Like find_joint() but throws InvalidArgument naming the joint when absent.
  int joint_index(std::string_view name) const {
    const int i = find_joint(name);
    if (i < 0) throw InvalidArgument("skeleton has no joint named '" + std::string(name) + "'");
    return i;
  }

  /// Multiplies every length (OFFSETs, End Sites) by `factor`.
  void scale_lengths(double factor) noexcept {
    for (Joint& j : joints_) {
      j.offset *= factor;
      for (Eigen::Vector3d& e : j.end_sites) e *= factor;
    }
  }

 private:
  std::vector<Joint> joints_;
  int num_channels_ = 0;
};

/// A skeleton plus frames of channel values.
struct Motion {
  using Frames = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  Skeleton skeleton;
  /// frames x skeleton.num_channels(); rotation channels in radians, position channels scaled.
  Frames frames;
  double frame_time = 0.0;    ///< seconds per frame
  double length_scale = 1.0;  ///< metres per file unit already applied to all lengths (1: file units)
  std::string source;         ///< file name (for messages)

  int num_frames() const noexcept { return static_cast<int>(frames.rows()); }
  double frame_rate() const noexcept { return frame_time > 0.0 ? 1.0 / frame_time : 0.0; }
  double duration() const noexcept { return num_frames() * frame_time; }
  /// Channel values of frame f as a contiguous column vector (no copy).
  Eigen::Map<const Eigen::VectorXd> frame(int f) const noexcept {
    return Eigen::Map<const Eigen::VectorXd>(frames.data() + static_cast<Eigen::Index>(f) * frames.cols(),
                                             frames.cols());
  }
};

/// Multiplies every length of a motion (skeleton and position channels) by `factor` and records it in
/// Motion::length_scale (so scale_lengths(m, 0.01) turns a centimetre file into metres).
inline void scale_lengths(Motion& motion, double factor) {
  if (!(factor > 0.0))
    throw InvalidArgument("scale_lengths: factor must be > 0, got " + std::to_string(factor));
  motion.skeleton.scale_lengths(factor);
  for (const Joint& j : motion.skeleton.joints()) {
    for (int c = 0; c < j.num_channels(); ++c) {
      if (is_position(j.channels[static_cast<std::size_t>(c)]))
        motion.frames.col(j.first_channel + c) *= factor;
    }
  }
  motion.length_scale *= factor;
}

struct BvhOptions {
  double length_scale = 1.0;  ///< metres per BVH unit (CMU cgspeed 0.05644, Bandai 0.01); 1 = keep
};

/// Parses BVH text. `source` names the input in error messages.
Motion read_bvh(std::string_view text, const std::string& source = "<bvh>", const BvhOptions& options = {});
/// Reads a whole stream, then parses it.
Motion read_bvh(std::istream& in, const std::string& source = "<stream>", const BvhOptions& options = {});
/// Loads a BVH file. Throws Error when it cannot be read, FormatError when malformed.
Motion load_bvh(const std::filesystem::path& path, const BvhOptions& options = {});

/// Writes a motion as BVH text (degrees, lengths divided by motion.length_scale back to file units),
/// so read_bvh(write_bvh(m)) reproduces m up to the printed precision (`digits` significant digits).
std::string write_bvh(const Motion& motion, int digits = 9);

}  // namespace imupose

#include "imupose/motion/detail/bvh_impl.hpp"
