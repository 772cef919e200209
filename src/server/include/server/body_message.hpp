// The person's body (imupose::BodySkeleton) in imupose.skeleton_t and back, so poseserver can publish
// the tree the angles drive and subscribers (poseview, poseexport) can rebuild it.
#pragma once

#include <optional>

#include "imupose/motion/body_skeleton.hpp"
#include "imupose/skeleton_t.hpp"

namespace imupose::server {

/// Fills the body fields of `msg` from `body`; with nullopt all body counts are 0 (no skeleton).
void set_body(imupose::skeleton_t& msg, const std::optional<BodySkeleton>& body);

/// The body a skeleton_t carries: nullopt when it carries none (num_segments == 0). Throws FormatError
/// "skeleton_t: <what>" when the counts or indices are inconsistent or the body is invalid.
[[nodiscard]] std::optional<BodySkeleton> body_from_message(const imupose::skeleton_t& msg);

}  // namespace imupose::server
