// Writing a file so that readers never see a half-written one: the content goes to a temporary file
// next to the target, which is renamed over it only when complete (rename is atomic on POSIX).
#pragma once

#include <string>

namespace imupose::io {

/// Writes `content` to `path` atomically. Throws Error naming the path and the reason (cannot open,
/// write failed, rename failed); the temporary file is removed on failure.
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace imupose::io
