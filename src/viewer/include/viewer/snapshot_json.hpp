// The snapshot as the page and scripts get it (/api/pose.json, and each Server-Sent Event). Units:
// metres, seconds, degrees nowhere (the page converts what it shows). Layout in docs/poseview.md.
#pragma once

#include <string>

#include "viewer/view_model.hpp"

namespace imupose::viewer {

std::string snapshot_json(const Snapshot& s);

}  // namespace imupose::viewer
