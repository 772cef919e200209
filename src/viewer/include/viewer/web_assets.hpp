// The page poseview serves: the committed files of src/viewer/web/, compiled into the library
// (cmake/ImuposeEmbedFiles.cmake), so the binary serves exactly these and nothing of the file system.
#pragma once

#include <string_view>
#include <vector>

namespace imupose::viewer {

struct EmbeddedFile {
  std::string_view path;  ///< relative to the web folder, e.g. "poseview.js"
  std::string_view content_type;
  std::string_view body;
};

/// Every committed page asset.
const std::vector<EmbeddedFile>& web_assets();

/// The asset at exactly `path` (no normalisation: "a/../b" is not "b"), or null.
inline const EmbeddedFile* find_web_asset(std::string_view path) {
  for (const EmbeddedFile& f : web_assets()) {
    if (f.path == path) return &f;
  }
  return nullptr;
}

}  // namespace imupose::viewer
