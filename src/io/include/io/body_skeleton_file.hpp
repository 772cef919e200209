// Body skeletons from BVH files: the person's skeleton measured on a recording, and the shipped
// default skeleton of a body model (models/body/<name>_skeleton.bvh) for models that carry none
// (e.g. trained from sensor CSV without mocap of the wearer).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "imupose/model/model.hpp"
#include "imupose/motion/body_skeleton.hpp"
#include "io/body_model_yaml.hpp"

namespace imupose::io {

/// The body skeleton of `bvh`'s hierarchy as `model` maps it (lengths scaled by the model's
/// length_scale). Throws Error when the file cannot be read, FormatError when it is malformed,
/// InvalidArgument when the model does not fit it.
[[nodiscard]] BodySkeleton load_body_skeleton(const BodyModel& model, const std::filesystem::path& bvh);

/// Path of the default skeleton of body model `name` in `dir`: <dir>/<name>_skeleton.bvh.
[[nodiscard]] std::filesystem::path default_body_skeleton_path(const std::string& name,
                                                               const std::filesystem::path& dir);

/// The shipped default skeleton of body model `name`: <dir>/<name>_skeleton.bvh measured with
/// <dir>/<name>.yaml; nullopt when `name` is empty or either file is absent. Throws like
/// load_body_skeleton() when they exist but do not load.
[[nodiscard]] std::optional<BodySkeleton> default_body_skeleton(
    const std::string& name, const std::filesystem::path& dir = default_body_model_dir());

/// The body a model's outputs drive: its own (Model::body), else the shipped default skeleton of its
/// metadata's body model when that has exactly the model's outputs (same dof names, or the same
/// number when the model names none); nullopt otherwise.
[[nodiscard]] std::optional<BodySkeleton> model_body(
    const Model& model, const std::filesystem::path& dir = default_body_model_dir());

/// Writes angle vectors (rows of `angles`, radians, body.num_dofs() columns) as a BVH file of `body`
/// (body_motion(): the body's skeleton, Z-X-Y rotation channels, `frame_time` seconds per frame),
/// atomically, with 15 significant digits (angles exact to ~1e-12 rad when read back).
void write_body_bvh(const std::string& path, const BodySkeleton& body,
                    const Eigen::Ref<const Eigen::MatrixXd>& angles, double frame_time);

}  // namespace imupose::io
