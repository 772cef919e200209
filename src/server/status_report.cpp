#include "server/status_report.hpp"

#include <algorithm>
#include <string>

#include "server/site_states.hpp"

namespace imupose::server {

const imupose::status_t& StatusReport::compose(Runtime& r, const ServerStats& stats, std::int64_t now,
                                               std::int64_t start_time) {
  // A status sent early for a site change ends the rate window as well, so rates divide by the time
  // they were counted over.
  const std::int64_t window_us =
      composed_at_ == 0 ? kPeriodUs : std::max<std::int64_t>(1, now - composed_at_);
  const double dt = static_cast<double>(window_us) * 1e-6;
  composed_at_ = now;
  // Filled in place: after the first status of a runtime every vector and string already has its
  // size, so a status round on the loop thread allocates nothing.
  imupose::status_t& st = status_;
  const std::size_t n = r.slots.size();
  st.utime = now;
  st.uptime_s = static_cast<double>(now - start_time) * 1e-6;
  st.model_id = r.est->info().id;
  st.config_path = r.cfg.path;
  st.num_sensors = static_cast<std::int32_t>(n);
  st.sensor_names.resize(n);
  st.site_names.resize(n);
  st.sensor_state.resize(n);
  st.bytes.resize(n);
  st.packets.resize(n);
  st.corrupt_packets.resize(n);
  st.skipped_bytes.resize(n);
  st.read_errors.resize(n);
  st.reconnects.resize(n);
  st.packet_rate_hz.resize(n);
  st.lost_packets.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    SourceSlot& s = r.slots[k];
    const sensors::SourceCounters c = s.source().counters();
    st.sensor_names[k] = s.name();
    std::string& sites = st.site_names[k];
    sites.clear();
    for (int i : s.sites()) {
      if (!sites.empty()) sites += ',';
      sites += r.cfg.sites[static_cast<std::size_t>(i)];
    }
    st.sensor_state[k] = s.status_state();
    st.bytes[k] = static_cast<std::int64_t>(c.bytes);
    st.packets[k] = static_cast<std::int64_t>(c.packets);
    st.corrupt_packets[k] = static_cast<std::int64_t>(c.corrupt_packets);
    st.skipped_bytes[k] = static_cast<std::int64_t>(c.skipped_bytes);
    st.read_errors[k] = static_cast<std::int64_t>(c.read_errors);
    st.reconnects[k] = static_cast<std::int64_t>(c.reconnects);
    st.packet_rate_hz[k] = s.packet_rate_hz(dt);
    st.lost_packets[k] = static_cast<std::int64_t>(c.lost_packets);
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
