// Each body site's state as poseserver publishes it in status_t.site_state, so that a viewer need not
// infer it: ok; degraded when the site's newest sample is older than timeouts.degraded_ms (its value
// is held); missing when it was never sampled, is older than timeouts.hold_ms (frames are suspended)
// or its sensor is closed, has ended or is lost. The age is taken on two clocks and the worse wins:
// the newest assembled frame's (the clock of the samples, as in the poses' degraded_sites) while that
// frame holds the site's newest sample, and the host time since the sample arrived, which still ages
// a site when no frame is taken any more (a master site that went silent).
#pragma once

#include <cstdint>
#include <vector>

#include "server/runtime.hpp"

namespace imupose::server {

/// Fills `out` with one status_t SITE_* value per configured site at host time `now`. Allocates only
/// when the number of sites changed (a reload).
void current_site_states(const Runtime& r, std::int64_t now, std::vector<std::int8_t>& out);

}  // namespace imupose::server
