// How far an LCM provider URL carries the poses. Poses of a patient are health data and LCM has
// neither authentication nor encryption, so a config that sends them past this host is worth a warning
// (poseserver --check-config, and at start-up): udpm:// with ttl >= 1 reaches every machine on the
// local network segment (ttl 1) or beyond, for anyone who joins the multicast group.
#pragma once

#include <string>

namespace imupose::server {

/// The multicast TTL of a `udpm://` URL (`?ttl=N`, LCM's default 0 when absent); -1 for every other
/// provider (memq://, file://: nothing leaves the process or the file system) and for a TTL that is not
/// a number.
int lcm_multicast_ttl(const std::string& url);

/// A one-line warning when `url` sends poses beyond this host (ttl >= 1), else empty.
std::string lcm_reach_warning(const std::string& url);

}  // namespace imupose::server
