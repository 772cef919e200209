#include "viewer/site_state.hpp"

#include "imupose/status_t.hpp"

namespace imupose::viewer {

namespace {

SiteState from_status(std::int8_t state) {
  switch (state) {
    case imupose::status_t::SITE_OK:
      return SiteState::kOk;
    case imupose::status_t::SITE_DEGRADED:
      return SiteState::kDegraded;
    default:
      return SiteState::kMissing;
  }
}

}  // namespace

std::vector<SiteState> site_states(const SiteEvidence& e, std::int64_t now_us,
                                   std::int64_t stalled_after_us) {
  std::vector<SiteState> out(static_cast<std::size_t>(e.num_sites), SiteState::kMissing);
  const bool pose_current = e.pose_received_us != 0 && now_us - e.pose_received_us <= stalled_after_us;
  const bool status_current = e.status_received_us != 0 && now_us - e.status_received_us <= kStatusSilenceUs;
  if (!pose_current && !status_current) return out;  // the daemon is quiet: nothing is known to work
  for (int s = 0; s < e.num_sites; ++s) {
    const auto k = static_cast<std::size_t>(s);
    if (k < e.sample_utime.size() && e.sample_utime[k] == 0) continue;  // never sampled: missing
    const bool in_status = e.status_received_us != 0 && k < e.status_state.size() && e.status_state[k] >= 0;
    const bool flagged = s < 31 && (e.pose_degraded_mask & (std::int32_t{1} << s)) != 0;
    if (pose_current && (!in_status || e.pose_received_us > e.status_received_us)) {
      if (flagged && in_status && e.status_state[k] == imupose::status_t::SITE_MISSING) continue;  // held
      out[k] = flagged ? SiteState::kDegraded : SiteState::kOk;
    } else if (in_status) {
      out[k] = from_status(e.status_state[k]);
    } else {
      out[k] = flagged ? SiteState::kDegraded : SiteState::kOk;
    }
  }
  return out;
}

}  // namespace imupose::viewer
