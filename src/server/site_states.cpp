#include "server/site_states.hpp"

#include <algorithm>

#include "imupose/status_t.hpp"

namespace imupose::server {

void current_site_states(const Runtime& r, std::int64_t now, std::vector<std::int8_t>& out) {
  const int sites = r.assembler.sites();
  const FrameAssembler::Settings& limits = r.assembler.settings();
  out.resize(static_cast<std::size_t>(sites));
  for (int s = 0; s < sites; ++s) {
    const auto k = static_cast<std::size_t>(s);
    const std::uint32_t bit = 1u << s;
    const std::int64_t arrival = r.assembler.arrival_us(s);
    const std::int64_t host_age = now - arrival;
    // The newest frame speaks for a site only while it holds the site's newest sample: one that
    // came after it (e.g. read with the master sample that triggered it) is judged by its age alone.
    const bool in_frame =
        k < r.frame.sample_utime.size() && r.frame.sample_utime[k] == r.assembler.sample_utime(s);
    std::int8_t state = imupose::status_t::SITE_OK;
    if (arrival == 0 || host_age > limits.hold_us || (in_frame && (r.frame.missing_mask & bit) != 0)) {
      state = imupose::status_t::SITE_MISSING;
    } else if (host_age > limits.degraded_us || (in_frame && (r.frame.degraded_mask & bit) != 0)) {
      state = imupose::status_t::SITE_DEGRADED;
    }
    out[k] = state;
  }
  for (const SourceSlot& slot : r.slots) {
    if (slot.status_state() == 1) continue;  // open
    for (int s : slot.sites())
      if (s >= 0 && s < sites) out[static_cast<std::size_t>(s)] = imupose::status_t::SITE_MISSING;
  }
}

}  // namespace imupose::server
