// The LCM provider URL of `lcm.url`, checked the way liblcm 1.3.1 will read it, so that --check-config
// rejects what would only fail at start-up (`bogus://x`) without creating an LCM instance: a udpm://
// instance joins its multicast group, which --check-config must not do in the machine's namespace.
#pragma once

#include <string>

namespace imupose::server {

/// "" when `url` is a well-formed LCM URL: provider udpm, mpudpm, memq, file or tcpq; udpm's network a
/// multicast IPv4 address 224.0.0.0 .. 239.255.255.255 and a port 1 .. 65535, its options ttl (0 .. 255)
/// and recv_buf_size (1 .. 2^31-1); file:// a path with mode r, w or a; tcpq:// host:port. Else what is
/// wrong, for a message "lcm.url: <what>".
[[nodiscard]] std::string lcm_url_problem(const std::string& url);

}  // namespace imupose::server
