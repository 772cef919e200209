// What the viewer needs of a body to draw it: named points (joint origins and end sites) joined to
// their parents, their world positions for a vector of pose_t joint angles, and which angles rotate
// the segment that starts at each point (for the uncertainty colouring). The concrete model is built
// from the skeleton the daemon publishes; tests use their own.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace imupose::viewer {

class FigureModel {
 public:
  virtual ~FigureModel() = default;
  /// One name per point, parents before children.
  [[nodiscard]] virtual const std::vector<std::string>& point_names() const = 0;
  /// Index of each point's parent, -1 for a root.
  [[nodiscard]] virtual const std::vector<int>& point_parents() const = 0;
  /// Indices into pose_t.joint_angles of the angles that rotate the segments hanging from each point.
  [[nodiscard]] virtual const std::vector<std::vector<int>>& point_angles() const = 0;
  /// Number of joint angles compute() expects.
  [[nodiscard]] virtual int num_angles() const = 0;
  /// World positions (metres, right-handed, Z up) of every point; `points` is resized.
  virtual void compute(const std::vector<double>& angles, std::vector<Eigen::Vector3d>& points) const = 0;
};

/// First-order positional uncertainty of every point (metres): a small error δ in an angle of point
/// a's joint moves a descendant p by at most δ·|p − a|, so with independent angle errors of variance
/// v_d, σ²(p) = Σ_{a strict ancestor of p} Σ_{d ∈ angles(a)} v_d · |p − a|². `variance` is pose_t's:
/// one shared value, one per angle, or empty (then every σ is 0).
std::vector<double> point_position_sigma(const FigureModel& model, const std::vector<Eigen::Vector3d>& points,
                                         const std::vector<double>& variance);

}  // namespace imupose::viewer
