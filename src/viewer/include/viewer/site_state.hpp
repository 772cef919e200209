// Each sensor site's state as the viewer shows it, from what poseserver says: status_t.site_state
// (ok / degraded / missing per site, once a second and at once on a change) and the newest pose's
// degraded_sites, whichever is newer. A site the status calls missing stays missing while poses still
// flag it (poseserver holds a lost sensor's last value up to timeouts.hold_ms): only a pose that no
// longer flags it, or a newer status, brings it back. Missing too: a site never sampled, and every
// site once the daemon has gone quiet (no pose for the stall time and no status for kStatusSilenceUs).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace imupose::viewer {

enum class SiteState { kOk, kDegraded, kMissing };

inline std::string_view site_state_name(SiteState s) noexcept {
  switch (s) {
    case SiteState::kOk:
      return "ok";
    case SiteState::kDegraded:
      return "degraded";
    case SiteState::kMissing:
      return "missing";
  }
  return "missing";
}

/// No status for this long (2.5 status periods) and no pose: nothing current is known of any site.
inline constexpr std::int64_t kStatusSilenceUs = 2'500'000;

struct SiteEvidence {
  int num_sites = 0;
  /// The newest pose: its degraded_sites mask and when it was received (µs; 0: no pose yet).
  std::int32_t pose_degraded_mask = 0;
  std::int64_t pose_received_us = 0;
  /// The newest sensor frame's per-site sample times (0: never sampled), empty when none arrived.
  std::vector<std::int64_t> sample_utime;
  /// The newest status_t: per site its site_state (status_t::SITE_*; -1 when the status does not
  /// name the site) and when it was received (µs; 0: no status yet).
  std::vector<std::int8_t> status_state;
  std::int64_t status_received_us = 0;
};

/// `now_us` on the same clock as the receive times; `stalled_after_us`: how long without a pose
/// counts as a stopped stream.
std::vector<SiteState> site_states(const SiteEvidence& e, std::int64_t now_us, std::int64_t stalled_after_us);

}  // namespace imupose::viewer
