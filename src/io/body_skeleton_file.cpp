#include "io/body_skeleton_file.hpp"

#include <cmath>
#include <system_error>

#include "imupose/motion/bvh.hpp"
#include "io/atomic_file.hpp"

namespace imupose::io {

BodySkeleton load_body_skeleton(const BodyModel& model, const std::filesystem::path& bvh) {
  BvhOptions options;
  options.length_scale = model.length_scale;
  const Motion m = load_bvh(bvh, options);
  try {
    return make_body_skeleton(model, m.skeleton);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(bvh.string() + ": " + e.what());
  }
}

std::filesystem::path default_body_skeleton_path(const std::string& name, const std::filesystem::path& dir) {
  return dir / (name + "_skeleton.bvh");
}

std::optional<BodySkeleton> default_body_skeleton(const std::string& name, const std::filesystem::path& dir) {
  if (name.empty()) return std::nullopt;
  const std::filesystem::path yaml = dir / (name + ".yaml");
  const std::filesystem::path bvh = default_body_skeleton_path(name, dir);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(yaml, ec) || !std::filesystem::is_regular_file(bvh, ec))
    return std::nullopt;
  return load_body_skeleton(load_body_model(yaml), bvh);
}

std::optional<BodySkeleton> model_body(const Model& model, const std::filesystem::path& dir) {
  if (model.body) return model.body;
  std::optional<BodySkeleton> fallback = default_body_skeleton(model.metadata.body_model, dir);
  if (!fallback) return std::nullopt;
  const bool fits = model.metadata.joint_names.empty() ? fallback->num_dofs() == model.output_dim()
                                                       : fallback->dof_names() == model.metadata.joint_names;
  return fits ? fallback : std::nullopt;
}

void write_body_bvh(const std::string& path, const BodySkeleton& body,
                    const Eigen::Ref<const Eigen::MatrixXd>& angles, double frame_time) {
  if (angles.cols() != body.num_dofs())
    throw InvalidArgument("write_body_bvh(" + path + "): " + std::to_string(angles.cols()) +
                          " angle columns; the body has " + std::to_string(body.num_dofs()) + " dofs");
  if (!(frame_time > 0.0) || !std::isfinite(frame_time))
    throw InvalidArgument("write_body_bvh(" + path + "): frame time must be > 0 seconds");
  write_file_atomic(path, write_bvh(body_motion(body, angles, frame_time), 15));
}

}  // namespace imupose::io
