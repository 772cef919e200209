#include "server/sensor_factory.hpp"

#include <map>
#include <mutex>

#include "imupose/core/error.hpp"
#include "sensors/replay_source.hpp"
#include "sensors/rvc_source.hpp"
#include "sensors/serial_port_stream.hpp"
#include "sensors/tty_stream.hpp"

namespace imupose::server {

namespace {

[[noreturn]] void fail(const SensorConfig& s, const std::string& key, const std::string& what) {
  throw FormatError(s.config_path + ": " + s.key + (key.empty() ? "" : "." + key) + ": " + what);
}

void allow_keys(const SensorConfig& s, std::initializer_list<const char*> keys) {
  for (const auto& kv : s.params) {
    bool ok = false;
    for (const char* k : keys) ok = ok || kv.first == k;
    if (!ok) {
      std::string list;
      for (const char* k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
      fail(s, kv.first, "unknown key for type '" + s.type + "' (expected: type, site, " + list + ")");
    }
  }
}

void one_site(const SensorConfig& s) {
  if (s.sites.size() != 1) fail(s, "sites", "type '" + s.type + "' serves exactly one site (use 'site:')");
}

std::unique_ptr<SensorSource> make_rvc_tty(const SensorConfig& s, const std::vector<int>& idx,
                                           const ServerConfig&, const Clock& clock) {
  allow_keys(s, {"path", "baud"});
  one_site(s);
  if (s.get("path").empty()) fail(s, "path", "missing (expected the tty, pty or FIFO path)");
  const int baud = s.get_int("baud", 115200, 1200, 4000000);
  try {
    return std::make_unique<RvcSource>(std::make_unique<TtyStream>(s.get("path"), baud), idx[0], clock);
  } catch (const DeviceError& e) {
    fail(s, "baud", e.what());
  }
}

std::unique_ptr<SensorSource> make_rvc_serial(const SensorConfig& s, const std::vector<int>& idx,
                                              const ServerConfig&, const Clock& clock) {
  allow_keys(s, {"port", "usb_serial", "baud"});
  one_site(s);
  SerialPortStream::Selector sel{s.get("port"), s.get("usb_serial")};
  if (sel.port.empty() && sel.usb_serial.empty()) fail(s, "port", "missing (give 'port' or 'usb_serial')");
  if (!sel.port.empty() && !sel.usb_serial.empty())
    fail(s, "usb_serial", "give either 'port' or 'usb_serial', not both");
  const int baud = s.get_int("baud", 115200, 1200, 4000000);
  return std::make_unique<RvcSource>(std::make_unique<SerialPortStream>(sel, baud), idx[0], clock);
}

std::unique_ptr<SensorSource> make_replay(const SensorConfig& s, const std::vector<int>& idx,
                                          const ServerConfig& c, const Clock& clock) {
  allow_keys(s, {"path", "speed", "loop"});
  if (s.get("path").empty()) fail(s, "path", "missing (expected the sensor log CSV)");
  const double speed = s.get_double("speed", 1.0, 0.0, 1000.0);
  const int loop = s.get_int("loop", 0, 0, 1);
  // The log names sites; keep those this entry serves, mapped to their global index.
  std::vector<std::string> names(c.sites.size());
  for (std::size_t k = 0; k < s.sites.size(); ++k) names[static_cast<std::size_t>(idx[k])] = s.sites[k];
  std::vector<ReplayRecord> rec;
  try {
    rec = load_sensor_log_csv(s.get("path"), names);
  } catch (const Error& e) {
    fail(s, "path", e.what());
  }
  return std::make_unique<ReplaySource>("replay:" + s.get("path"), std::move(rec), speed, loop == 1, clock);
}

std::unique_ptr<SensorSource> make_lcm_log(const SensorConfig& s, const std::vector<int>& idx,
                                           const ServerConfig& c, const Clock& clock) {
  allow_keys(s, {"path", "channel", "speed", "loop"});
  if (s.get("path").empty()) fail(s, "path", "missing (expected an LCM log file)");
  const double speed = s.get_double("speed", 1.0, 0.0, 1000.0);
  const int loop = s.get_int("loop", 0, 0, 1);
  std::vector<std::string> names(c.sites.size());
  for (std::size_t k = 0; k < s.sites.size(); ++k) names[static_cast<std::size_t>(idx[k])] = s.sites[k];
  std::vector<ReplayRecord> rec;
  try {
    rec = load_sensor_frames_lcm_log(s.get("path"), s.get("channel", "IMUPOSE_SENSORS"), names);
  } catch (const Error& e) {
    fail(s, "path", e.what());
  }
  return std::make_unique<ReplaySource>("lcm_log:" + s.get("path"), std::move(rec), speed, loop == 1, clock);
}

struct Registry {
  std::mutex mu;
  std::map<std::string, SensorFactory> factories{{"rvc_tty", make_rvc_tty},
                                                 {"rvc_serial", make_rvc_serial},
                                                 {"replay", make_replay},
                                                 {"lcm_log", make_lcm_log}};
};
Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void register_sensor_factory(const std::string& type, SensorFactory factory) {
  auto& r = registry();
  std::lock_guard<std::mutex> lock(r.mu);
  r.factories[type] = std::move(factory);
}

std::vector<std::string> sensor_types() {
  auto& r = registry();
  std::lock_guard<std::mutex> lock(r.mu);
  std::vector<std::string> out;
  for (const auto& kv : r.factories) out.push_back(kv.first);
  return out;
}

std::unique_ptr<SensorSource> make_sensor_source(const SensorConfig& sensor, const ServerConfig& config,
                                                 const Clock& clock) {
  SensorFactory f;
  {
    auto& r = registry();
    std::lock_guard<std::mutex> lock(r.mu);
    const auto it = r.factories.find(sensor.type);
    if (it != r.factories.end()) f = it->second;
  }
  if (!f) {
    std::string list;
    for (const auto& t : sensor_types()) list += (list.empty() ? "" : ", ") + t;
    fail(sensor, "type", "unknown sensor type '" + sensor.type + "' (known: " + list + ")");
  }
  std::vector<int> idx;
  for (const auto& s : sensor.sites) idx.push_back(config.site_index(s));
  return f(sensor, idx, config, clock);
}

}  // namespace imupose::server
