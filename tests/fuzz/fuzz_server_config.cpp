// Fuzz target for poseserver's YAML config reader (the tools' one YAML reader under it): any text
// either gives a config that satisfies the documented invariants (sites unique, each served by
// exactly one sensor, ranges held) or throws an imupose::Error with a short one-event message,
// never a crash, another exception type, or the parser library's own text without context.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "imupose/core/error.hpp"
#include "server/config.hpp"
#include "server/lcm_url.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  imupose::server::ServerConfig c;
  try {
    c = imupose::server::parse_server_config(text, "/fuzz/server.yaml");
  } catch (const imupose::Error& e) {
    const std::string msg = e.what();
    if (msg.rfind("/fuzz/server.yaml: ", 0) != 0) std::abort();  // every message names the file
    if (msg.find("OpenCV") != std::string::npos || msg.find("in function") != std::string::npos) std::abort();
    return 0;
  }
  if (c.sites.empty() || c.sites.size() > 31 || c.sensors.empty()) std::abort();
  std::vector<int> served(c.sites.size(), 0);
  for (const auto& s : c.sensors)
    for (int i : s.site_indices) {
      if (i < 0 || i >= static_cast<int>(c.sites.size())) std::abort();
      ++served[static_cast<std::size_t>(i)];
    }
  for (int n : served)
    if (n != 1) std::abort();
  if (!(c.output.rate_hz >= 1.0 && c.output.rate_hz <= 2000.0)) std::abort();
  if (c.timeouts.hold_us < c.timeouts.degraded_us ||
      c.timeouts.reconnect_max_us < c.timeouts.reconnect_min_us)
    std::abort();
  if (!imupose::server::lcm_url_problem(c.lcm.url).empty()) std::abort();
  if (c.model_path.empty()) std::abort();
  return 0;
}
