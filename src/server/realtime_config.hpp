// Reads the `realtime` map of poseserver's config (server/realtime.hpp); private to the server library.
#pragma once

#include <string>

#include "io/yaml_reader.hpp"
#include "server/realtime.hpp"

namespace imupose::server {

/// `realtime: { policy: fifo|rr|other, priority: 1..99, lock_memory: 0|1, huge_pages: 0|1 }`; absent:
/// nothing changes.
/// fifo/rr need a priority; other takes none (or 0). Throws FormatError "<file>: realtime.<key>: ...".
RealtimeConfig parse_realtime_config(const io::YamlNode& node, io::YamlReader& r);

}  // namespace imupose::server
