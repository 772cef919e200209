// A recorded poseserver session (an lcm-logger file): the poses and the skeleton they belong to, for
// export (poseexport: BVH and CSV) and playback.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imupose/motion/body_skeleton.hpp"

namespace imupose::server {

struct SessionLog {
  std::string model_id;                     ///< of the skeleton_t messages
  std::vector<std::string> joint_names;     ///< angle order
  std::vector<std::string> activity_names;  ///< window_class indexes these
  std::optional<BodySkeleton> body;         ///< from the first skeleton_t that carries one
  std::vector<std::int64_t> utime;          ///< per pose
  std::vector<std::int64_t> seq;
  std::vector<int> window_class;
  Eigen::MatrixXd angles;  ///< poses x joints, radians

  /// Median time between consecutive poses (seconds), 0 with fewer than two poses.
  [[nodiscard]] double median_frame_time() const;
};

/// Reads the pose_t messages on `pose_channel` and the skeleton_t messages on `skeleton_channel` of an
/// LCM log file; other channels are ignored. Throws Error when the file cannot be opened, FormatError
/// "<path>: ..." when there is no skeleton_t, the skeleton's model changes within the log, a message
/// does not decode, or a pose's joint count differs from the skeleton's.
[[nodiscard]] SessionLog read_session_log(const std::string& path,
                                          const std::string& pose_channel = "IMUPOSE_POSE",
                                          const std::string& skeleton_channel = "IMUPOSE_SKELETON");

}  // namespace imupose::server
