// The daemon's once-a-second imupose.status_t: per source its state, counters and packet rate over the
// last period; frame counters and the frame rate; calibration state.
#pragma once

#include <cstdint>

#include "imupose/status_t.hpp"
#include "server/runtime.hpp"
#include "server/server.hpp"

namespace imupose::server {

class StatusReport {
 public:
  static constexpr std::int64_t kPeriodUs = 1000000;

  /// The status at `now` (rates over the period since the previous call; `start_time`: for uptime).
  imupose::status_t compose(Runtime& runtime, const ServerStats& stats, std::int64_t now,
                            std::int64_t start_time);

 private:
  std::uint64_t frames_at_status_ = 0;
};

}  // namespace imupose::server
