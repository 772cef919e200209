#include "viewer/skeleton_figure.hpp"

#include "imupose/core/error.hpp"
#include "server/body_message.hpp"

namespace imupose::viewer {

SkeletonFigure::SkeletonFigure(BodySkeleton body) : kinematics_(std::move(body)) {
  const BodySkeleton& b = kinematics_.body();
  for (const BodySegment& s : b.segments) {
    names_.push_back(s.name);
    parents_.push_back(s.parent);
  }
  // End Sites follow the segments, in BodyPose::end_site_position's order.
  for (std::size_t i = 0; i < b.segments.size(); ++i) {
    for (std::size_t e = 0; e < b.segments[i].end_sites.size(); ++e) {
      names_.push_back(b.segments[i].name +
                       (b.segments[i].end_sites.size() > 1 ? ".end" + std::to_string(e) : ".end"));
      parents_.push_back(static_cast<int>(i));
    }
  }
  angles_.assign(names_.size(), {});
  int dof = 0;
  for (const BodySkeletonJoint& j : b.joints) {
    for (std::size_t d = 0; d < j.dofs.size(); ++d)
      angles_[static_cast<std::size_t>(j.segment)].push_back(dof++);
  }
}

void SkeletonFigure::compute(const std::vector<double>& angles, std::vector<Eigen::Vector3d>& points) const {
  const Eigen::Map<const Eigen::VectorXd> a(angles.data(), static_cast<Eigen::Index>(angles.size()));
  const BodyPose pose = kinematics_.compute(a);
  points = pose.position;
  points.insert(points.end(), pose.end_site_position.begin(), pose.end_site_position.end());
}

std::shared_ptr<const FigureModel> make_skeleton_figure(const imupose::skeleton_t& msg,
                                                        std::string& problem) {
  try {
    std::optional<BodySkeleton> body = server::body_from_message(msg);
    if (!body) {
      problem = "the model '" + msg.model_id + "' carries no body skeleton: nothing to draw (re-train it)";
      return nullptr;
    }
    return std::make_shared<SkeletonFigure>(std::move(*body));
  } catch (const Error& e) {
    problem = std::string("the skeleton message cannot be drawn: ") + e.what();
    return nullptr;
  }
}

}  // namespace imupose::viewer
