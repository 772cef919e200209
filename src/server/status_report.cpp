#include "server/status_report.hpp"

#include <algorithm>
#include <string>

#include "server/site_states.hpp"

namespace imupose::server {

imupose::status_t StatusReport::compose(Runtime& r, const ServerStats& stats, std::int64_t now,
                                        std::int64_t start_time) {
  // A status sent early for a site change ends the rate window as well, so rates divide by the time
  // they were counted over.
  const std::int64_t window_us =
      composed_at_ == 0 ? kPeriodUs : std::max<std::int64_t>(1, now - composed_at_);
  const double dt = static_cast<double>(window_us) * 1e-6;
  composed_at_ = now;
  imupose::status_t st;
  st.utime = now;
  st.uptime_s = static_cast<double>(now - start_time) * 1e-6;
  st.model_id = r.est->info().id;
  st.config_path = r.cfg.path;
  st.num_sensors = static_cast<std::int32_t>(r.slots.size());
  for (SourceSlot& s : r.slots) {
    const sensors::SourceCounters c = s.source().counters();
    st.sensor_names.push_back(s.name());
    std::string sites;
    for (int i : s.sites()) sites += (sites.empty() ? "" : ",") + r.cfg.sites[static_cast<std::size_t>(i)];
    st.site_names.push_back(sites);
    st.sensor_state.push_back(s.status_state());
    st.bytes.push_back(static_cast<std::int64_t>(c.bytes));
    st.packets.push_back(static_cast<std::int64_t>(c.packets));
    st.corrupt_packets.push_back(static_cast<std::int64_t>(c.corrupt_packets));
    st.skipped_bytes.push_back(static_cast<std::int64_t>(c.skipped_bytes));
    st.read_errors.push_back(static_cast<std::int64_t>(c.read_errors));
    st.reconnects.push_back(static_cast<std::int64_t>(c.reconnects));
    st.packet_rate_hz.push_back(s.packet_rate_hz(dt));
    st.lost_packets.push_back(static_cast<std::int64_t>(c.lost_packets));
  }
  current_site_states(r, now, published_);
  st.num_sites = static_cast<std::int32_t>(published_.size());
  st.body_sites = r.cfg.sites;
  st.site_state = published_;
  st.frames_published = static_cast<std::int64_t>(stats.frames_published);
  st.frames_degraded = static_cast<std::int64_t>(stats.frames_degraded);
  st.frame_rate_hz = static_cast<double>(stats.frames_published - frames_at_status_) / dt;
  frames_at_status_ = stats.frames_published;
  st.calibrating = r.calibration.active() ? 1 : 0;
  st.calibrated = r.calibration.calibrated() ? 1 : 0;
  return st;
}

bool StatusReport::sites_changed(const Runtime& r, std::int64_t now) {
  if (composed_at_ == 0 || now - composed_at_ < kMinGapUs) return false;
  current_site_states(r, now, now_);
  return now_ != published_;
}

}  // namespace imupose::server
