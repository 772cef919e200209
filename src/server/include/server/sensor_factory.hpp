// Builds SensorSource objects from config entries, by type. Built in: rvc_tty, rvc_serial, replay,
// lcm_log. Other modules add types (e.g. the HID input registers "hid") before the config is loaded.
// Factories validate their params and construct without opening any device (so --check-config can run
// them); they throw FormatError naming "<config file>: sensors[i].<key>".
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sensors/clock.hpp"
#include "sensors/sensor_source.hpp"
#include "server/config.hpp"

namespace imupose::server {

/// `site_indices[k]` is the global site index of sensor.sites[k] (what SiteSample::site must carry).
using SensorFactory = std::function<std::unique_ptr<SensorSource>(
    const SensorConfig& sensor, const std::vector<int>& site_indices, const ServerConfig& config,
    const Clock& clock)>;

/// Registers (or replaces) the factory of a sensor type.
void register_sensor_factory(const std::string& type, SensorFactory factory);
/// The registered type names, sorted.
std::vector<std::string> sensor_types();
/// Builds one source; unknown type → FormatError naming sensors[i].type and the known types.
std::unique_ptr<SensorSource> make_sensor_source(const SensorConfig& sensor, const ServerConfig& config,
                                                 const Clock& clock);

}  // namespace imupose::server
