// The daemon's imupose.status_t, once a second and at once when a site's state changes (at most every
// kMinGapUs): per source its state, counters and packet rate since the previous status; each body
// site's state (site_states.hpp); frame counters and the frame rate; calibration state.
#pragma once

#include <cstdint>
#include <vector>

#include "imupose/status_t.hpp"
#include "server/runtime.hpp"
#include "server/server.hpp"

namespace imupose::server {

class StatusReport {
 public:
  static constexpr std::int64_t kPeriodUs = 1000000;
  /// A site that flickers between two states sends no more than ten statuses a second.
  static constexpr std::int64_t kMinGapUs = 100000;

  /// The status at `now` (rates over the time since the previous call; `start_time`: for uptime),
  /// valid until the next call. Allocation-free once a status of the same runtime was composed.
  const imupose::status_t& compose(Runtime& runtime, const ServerStats& stats, std::int64_t now,
                                   std::int64_t start_time);

  /// True when the sites' states at `now` differ from those of the last composed status and that
  /// status is at least kMinGapUs old. Allocation-free after the first call.
  bool sites_changed(const Runtime& runtime, std::int64_t now);

 private:
  std::uint64_t frames_at_status_ = 0;
  std::int64_t composed_at_ = 0;        ///< host time of the previous status (0: none yet)
  std::vector<std::int8_t> published_;  ///< site states of the previous status
  std::vector<std::int8_t> now_;        ///< scratch for sites_changed()
  imupose::status_t status_;            ///< the message compose() fills in place
};

}  // namespace imupose::server
