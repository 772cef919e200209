#include "server/builtin_source_factories.hpp"

#include <utility>

#include "imupose/core/error.hpp"
#include "sensors/replay_source.hpp"
#include "sensors/rvc_source.hpp"
#include "sensors/serial_port_stream.hpp"
#include "sensors/tty_stream.hpp"

namespace imupose::server {

namespace {

using sensors::SensorSource;
using sensors::SourceSpec;

void allow_keys(const SourceSpec& s, std::initializer_list<const char*> keys) {
  for (const auto& kv : s.params) {
    bool ok = false;
    for (const char* k : keys) ok = ok || kv.first == k;
    if (!ok) {
      std::string list;
      for (const char* k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
      s.fail(kv.first, "unknown key for type '" + s.type + "' (expected: type, site, " + list + ")");
    }
  }
}

void one_site(const SourceSpec& s) {
  if (s.sites.size() != 1) s.fail("sites", "type '" + s.type + "' serves exactly one site (use 'site:')");
}

/// The entry's site names at their global indices (other indices empty): what the log loaders map by.
std::vector<std::string> site_names_by_index(const SourceSpec& s) {
  std::vector<std::string> names(s.site_count);
  for (std::size_t k = 0; k < s.sites.size(); ++k)
    names[static_cast<std::size_t>(s.site_indices[k])] = s.sites[k];
  return names;
}

std::unique_ptr<SensorSource> make_rvc_tty(const SourceSpec& s, const sensors::Clock& clock) {
  allow_keys(s, {"path", "baud"});
  one_site(s);
  if (s.get("path").empty()) s.fail("path", "missing (expected the tty, pty or FIFO path)");
  const int baud = s.get_int("baud", 115200, 1200, 4000000);
  try {
    return std::make_unique<sensors::RvcSource>(std::make_unique<sensors::TtyStream>(s.get("path"), baud),
                                                s.site_indices[0], clock);
  } catch (const DeviceError& e) {
    s.fail("baud", e.what());
  }
}

std::unique_ptr<SensorSource> make_rvc_serial(const SourceSpec& s, const sensors::Clock& clock) {
  allow_keys(s, {"port", "usb_serial", "baud"});
  one_site(s);
  sensors::SerialPortStream::Selector sel{s.get("port"), s.get("usb_serial")};
  if (sel.port.empty() && sel.usb_serial.empty()) s.fail("port", "missing (give 'port' or 'usb_serial')");
  if (!sel.port.empty() && !sel.usb_serial.empty())
    s.fail("usb_serial", "give either 'port' or 'usb_serial', not both");
  const int baud = s.get_int("baud", 115200, 1200, 4000000);
  return std::make_unique<sensors::RvcSource>(std::make_unique<sensors::SerialPortStream>(sel, baud),
                                              s.site_indices[0], clock);
}

/// speed (0 .. 1000, 0 = as fast as possible) and loop (0/1) of replay and lcm_log; speed 0 and loop 1
/// together would replay forever without ever idling.
std::pair<double, bool> replay_timing(const SourceSpec& s) {
  const double speed = s.get_double("speed", 1.0, 0.0, 1000.0);
  const int loop = s.get_int("loop", 0, 0, 1);
  if (loop == 1 && speed == 0.0)
    s.fail("loop", "loop: 1 needs speed > 0 (at speed 0 a looping replay would never idle)");
  return {speed, loop == 1};
}

std::unique_ptr<SensorSource> make_replay(const SourceSpec& s, const sensors::Clock& clock) {
  allow_keys(s, {"path", "speed", "loop"});
  if (s.get("path").empty()) s.fail("path", "missing (expected the sensor log CSV)");
  const auto [speed, loop] = replay_timing(s);
  // The log names sites; keep those this entry serves, mapped to their global index.
  std::vector<sensors::ReplayRecord> rec;
  try {
    rec = sensors::load_sensor_log_csv(s.get("path"), site_names_by_index(s));
  } catch (const Error& e) {
    s.fail("path", e.what());
  }
  return std::make_unique<sensors::ReplaySource>("replay:" + s.get("path"), std::move(rec), speed, loop,
                                                 clock);
}

std::unique_ptr<SensorSource> make_lcm_log(const SourceSpec& s, const sensors::Clock& clock) {
  allow_keys(s, {"path", "channel", "speed", "loop"});
  if (s.get("path").empty()) s.fail("path", "missing (expected an LCM log file)");
  const auto [speed, loop] = replay_timing(s);
  std::vector<sensors::ReplayRecord> rec;
  try {
    rec = sensors::load_sensor_frames_lcm_log(s.get("path"), s.get("channel", "IMUPOSE_SENSORS"),
                                              site_names_by_index(s));
  } catch (const Error& e) {
    s.fail("path", e.what());
  }
  return std::make_unique<sensors::ReplaySource>("lcm_log:" + s.get("path"), std::move(rec), speed, loop,
                                                 clock);
}

}  // namespace

sensors::SourceFactories builtin_source_factories() {
  return {{"rvc_tty", make_rvc_tty},
          {"rvc_serial", make_rvc_serial},
          {"replay", make_replay},
          {"lcm_log", make_lcm_log}};
}

}  // namespace imupose::server
