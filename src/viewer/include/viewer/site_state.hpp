// Each sensor site's state as the viewer shows it: ok, degraded (the daemon flagged the site in the
// newest pose: its sample is older than timeouts.degraded_ms and held) or missing (never sampled, its
// sensor closed or lost, or the pose stream stopped while the site was degraded: poseserver
// suspends poses once a site is older than timeouts.hold_ms, so after that only the last frame before
// the stop says which site went away).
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

struct SiteEvidence {
  int num_sites = 0;
  /// The newest pose: its degraded_sites mask and when it was received (µs; 0: no pose yet).
  std::int32_t pose_degraded_mask = 0;
  std::int64_t pose_received_us = 0;
  /// The newest sensor frame's per-site sample times (0: never sampled), empty when none arrived.
  std::vector<std::int64_t> sample_utime;
  /// Per site: its sensor reported closed or lost in the newest status_t.
  std::vector<bool> sensor_down;
};

/// `now_us` on the same clock as the receive times; `stalled_after_us`: how long without a pose
/// counts as a stopped stream.
std::vector<SiteState> site_states(const SiteEvidence& e, std::int64_t now_us, std::int64_t stalled_after_us);

/// Sites of a status_t sensor entry ("left_wrist" or "left_wrist,right_wrist"), as the daemon names them.
std::vector<std::string> split_sites(std::string_view sites);

}  // namespace imupose::viewer
