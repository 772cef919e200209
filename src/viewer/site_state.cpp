#include "viewer/site_state.hpp"

namespace imupose::viewer {

std::vector<SiteState> site_states(const SiteEvidence& e, std::int64_t now_us,
                                   std::int64_t stalled_after_us) {
  std::vector<SiteState> out(static_cast<std::size_t>(e.num_sites), SiteState::kMissing);
  if (e.pose_received_us == 0) return out;  // nothing received: nothing is known to work
  const bool stalled = now_us - e.pose_received_us > stalled_after_us;
  for (int s = 0; s < e.num_sites; ++s) {
    const auto k = static_cast<std::size_t>(s);
    const bool flagged = s < 31 && (e.pose_degraded_mask & (std::int32_t{1} << s)) != 0;
    const bool never = k < e.sample_utime.size() && e.sample_utime[k] == 0;
    const bool down = k < e.sensor_down.size() && e.sensor_down[k];
    if (never || down || (flagged && stalled)) {
      out[k] = SiteState::kMissing;
    } else {
      out[k] = flagged ? SiteState::kDegraded : SiteState::kOk;
    }
  }
  return out;
}

std::vector<std::string> split_sites(std::string_view sites) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= sites.size()) {
    const std::size_t comma = sites.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? sites.size() : comma;
    if (end > start) out.emplace_back(sites.substr(start, end - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace imupose::viewer
