// Messages for the viewer's tests: a skeleton_t, pose_t, sensor_frame_t and status_t of a small
// made-up body with four sites, and an lcm-logger file writer.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "imupose/pose_t.hpp"
#include "imupose/sensor_frame_t.hpp"
#include "imupose/skeleton_t.hpp"
#include "imupose/status_t.hpp"

namespace imupose::viewer::test {

inline const std::vector<std::string> kSites = {"left_wrist", "right_wrist", "left_shin", "right_shin"};

inline imupose::skeleton_t skeleton_message(int num_joints, const std::string& model_id = "test.imp:1234") {
  imupose::skeleton_t s{};
  s.utime = 1;
  s.model_id = model_id;
  s.num_joints = num_joints;
  for (int j = 0; j < num_joints; ++j) {
    s.joint_names.push_back("a" + std::to_string(j));
    s.joint_units.push_back("rad");
  }
  s.num_activities = 2;
  s.activity_names = {"walk", "run"};
  s.num_sites = static_cast<int>(kSites.size());
  s.site_names = kSites;
  s.representation = "gravity";
  return s;
}

inline imupose::pose_t pose_message(std::int64_t seq, const std::vector<double>& angles,
                                    double variance = 0.01, std::int32_t degraded = 0) {
  imupose::pose_t p{};
  p.utime = 1000 + seq;
  p.seq = seq;
  p.num_joints = static_cast<int>(angles.size());
  p.joint_angles = angles;
  p.num_variance = 1;
  p.variance = {variance};
  p.num_activities = 2;
  p.activity_weights = {0.75, 0.25};
  p.frame_class = 1;
  p.window_class = 0;
  p.status = degraded != 0 ? imupose::pose_t::STATUS_DEGRADED : 0;
  p.degraded_sites = degraded;
  p.latency_us = 42;
  return p;
}

inline imupose::sensor_frame_t sensor_frame_message(std::int64_t seq, std::int64_t utime) {
  imupose::sensor_frame_t f{};
  f.utime = utime;
  f.seq = seq;
  f.num_sites = static_cast<int>(kSites.size());
  f.site_names = kSites;
  f.yaw.assign(kSites.size(), 0.0);
  f.pitch.assign(kSites.size(), 0.0);
  f.roll.assign(kSites.size(), 0.0);
  f.sample_utime.assign(kSites.size(), utime);
  f.age_us.assign(kSites.size(), 0);
  f.degraded_sites = 0;
  return f;
}

/// A status_t of one open sensor that serves all of kSites, with these per-site states (SITE_*).
inline imupose::status_t status_message(const std::vector<std::int8_t>& site_state) {
  imupose::status_t st{};
  st.utime = 1;
  st.num_sensors = 1;
  st.sensor_names = {"rvc:/dev/ttyUSB0"};
  std::string sites;
  for (const std::string& site : kSites) sites += (sites.empty() ? "" : ",") + site;
  st.site_names = {sites};
  st.sensor_state = {1};
  st.bytes = st.packets = st.corrupt_packets = st.skipped_bytes = st.read_errors = st.reconnects = {0};
  st.packet_rate_hz = {100};
  st.lost_packets = {0};
  st.num_sites = static_cast<std::int32_t>(kSites.size());
  st.body_sites = kSites;
  st.site_state = site_state;
  return st;
}

template <typename Msg>
std::vector<std::uint8_t> encoded(const Msg& m) {
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

/// Appends events to an lcm-logger file.
class LogWriter {
 public:
  explicit LogWriter(const std::string& path) : log_(path, "w") {}
  template <typename Msg>
  void write(std::int64_t utime, const std::string& channel, const Msg& m) {
    std::vector<std::uint8_t> buf = encoded(m);
    lcm::LogEvent ev;
    ev.eventnum = n_++;
    ev.timestamp = utime;
    ev.channel = channel;
    ev.datalen = static_cast<std::int32_t>(buf.size());
    ev.data = buf.data();
    log_.writeEvent(&ev);
  }

 private:
  lcm::LogFile log_;
  std::int64_t n_ = 0;
};

}  // namespace imupose::viewer::test
