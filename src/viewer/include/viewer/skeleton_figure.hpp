// The figure of the person's body that poseserver publishes in skeleton_t: its segments' origins and
// End Sites as points, positioned from the pose's angles by the header library's BodyKinematics
// (imupose/motion/body_skeleton.hpp), the same kinematics the training side measured the body with.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "imupose/motion/body_skeleton.hpp"
#include "imupose/skeleton_t.hpp"
#include "viewer/figure_model.hpp"

namespace imupose::viewer {

class SkeletonFigure final : public FigureModel {
 public:
  /// Validates `body` (InvalidArgument).
  explicit SkeletonFigure(BodySkeleton body);

  [[nodiscard]] const std::vector<std::string>& point_names() const override { return names_; }
  [[nodiscard]] const std::vector<int>& point_parents() const override { return parents_; }
  [[nodiscard]] const std::vector<std::vector<int>>& point_angles() const override { return angles_; }
  [[nodiscard]] int num_angles() const override { return kinematics_.num_dofs(); }
  void compute(const std::vector<double>& angles, std::vector<Eigen::Vector3d>& points) const override;

 private:
  BodyKinematics kinematics_;
  std::vector<std::string> names_;
  std::vector<int> parents_;
  std::vector<std::vector<int>> angles_;
};

/// The figure of a skeleton_t's body; null with `problem` set when it carries none or an invalid one.
std::shared_ptr<const FigureModel> make_skeleton_figure(const imupose::skeleton_t& msg, std::string& problem);

}  // namespace imupose::viewer
