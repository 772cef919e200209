#include "io/body_skeleton_file.hpp"

#include <system_error>

#include "imupose/motion/bvh.hpp"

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

}  // namespace imupose::io
