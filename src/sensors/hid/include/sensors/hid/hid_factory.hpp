// Registers the "hid" sensor type with poseserver's sensor factory (server/sensor_factory.hpp).
// Header-only on purpose: the HID libraries do not depend on the server library; the executable that
// links both (poseserver with imupose_hid, or its test variant with imupose_hid_fake) calls
// imupose::hid::register_hid_sensor_factory() once before loading the config.
//
// Config entry (docs/hid-hub-report.md, "Host configuration"):
//   - { type: hid, site: left_forearm, vid: 0x045e, pid: 0x0b12, serial: "A1", report_interval_ms: 10 }
//   - { type: hid, kind: hub, sites: [pelvis, left_forearm, right_forearm, head], vid: 0x1209, pid: 0x0001 }
#pragma once

#include <memory>
#include <vector>

#include "sensors/hid/hid_source.hpp"
#include "server/sensor_factory.hpp"

namespace imupose::hid {

inline void register_hid_sensor_factory() {
  server::register_sensor_factory(
      "hid",
      [](const server::SensorConfig& s, const std::vector<int>& site_indices, const server::ServerConfig&,
         const Clock& clock) -> std::unique_ptr<SensorSource> {
        HidSourceConfig c = hid_config_from_params(s.params, site_indices, s.config_path + ": " + s.key);
        c.clock = &clock;
        try {
          return std::make_unique<HidSource>(std::move(c));
        } catch (const InvalidArgument& e) {
          throw FormatError(s.config_path + ": " + s.key + ": " + e.what());
        }
      });
}

}  // namespace imupose::hid
