#include "server/config.hpp"

#include <cmath>
#include <set>
#include <tuple>

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "io/yaml_reader.hpp"
#include "realtime_config.hpp"
#include "server/lcm_url.hpp"

namespace imupose::server {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& key, const std::string& what) {
  throw FormatError(path + ": " + key + ": " + what);
}

using io::YamlNode;
using io::YamlReader;
using Need = YamlReader::Need;

// A sensor's own keys, as flat text parameters: nested maps become dotted names, sequences of
// scalars comma-separated text.
void flatten(const YamlNode& n, const std::string& prefix, YamlReader& r, const std::string& key,
             std::map<std::string, std::string>& out) {
  for (const auto& name : n.keys()) {
    const YamlNode c = n[name];
    const std::string full = prefix.empty() ? name : prefix + "." + name;
    if (c.is_map()) {
      flatten(c, full, r, key, out);
    } else if (c.is_seq()) {
      std::string joined;
      for (const YamlNode& e : c.elements()) {
        if (e.is_map() || e.is_seq()) r.fail(key + "." + full, "nested sequences are not supported here");
        joined += (joined.empty() ? "" : ",") + e.scalar_text();
      }
      out[full] = joined;
    } else {
      out[full] = c.scalar_text();
    }
  }
}

std::int64_t ms_to_us(double ms) {
  return static_cast<std::int64_t>(std::llround(ms * 1000.0));
}

}  // namespace

int ServerConfig::site_index(const std::string& name) const {
  for (std::size_t i = 0; i < sites.size(); ++i)
    if (sites[i] == name) return static_cast<int>(i);
  return -1;
}

std::string resolve_relative(const std::string& config_path, const std::string& p) {
  if (p.empty() || p.front() == '/' || p.find("://") != std::string::npos) return p;
  const auto slash = config_path.rfind('/');
  if (slash == std::string::npos) return p;
  return config_path.substr(0, slash + 1) + p;
}

ServerConfig parse_server_config(const std::string& yaml, const std::string& path) {
  const YamlNode root = io::YamlDocument::parse_text(yaml, path).root();
  YamlReader r(path);
  if (!root.is_map()) fail(path, "(top level)", "expected a map of keys");
  r.check_keys(root, "",
               {"model", "sites", "sensors", "output", "lcm", "timeouts", "calibration", "latency",
                "realtime", "log_level", "on_replay_end"});

  ServerConfig c;
  c.path = path;
  c.model_path = resolve_relative(path, r.string(root["model"], "model", Need::kRequired).value_or(""));
  if (c.model_path.empty()) fail(path, "model", "empty path");
  c.log_level = r.string(root["log_level"], "log_level").value_or("info");
  if (std::set<std::string>{"trace", "debug", "info", "warn", "error", "critical", "off"}.count(
          c.log_level) == 0)
    fail(path, "log_level",
         "'" + c.log_level + "', expected trace, debug, info, warn, error, critical or off");

  const std::string on_end = r.string(root["on_replay_end"], "on_replay_end").value_or("exit");
  if (on_end != "exit" && on_end != "keep_running")
    fail(path, "on_replay_end", "found " + root["on_replay_end"].kind() + ", expected exit or keep_running");
  c.exit_when_replays_end = on_end == "exit";

  if (root["sites"].is_none()) fail(path, "sites", "missing (expected the body sites in model input order)");
  c.sites = r.strings(root["sites"], "sites").value_or(std::vector<std::string>{});
  if (c.sites.empty()) fail(path, "sites", "empty, expected at least one site");
  if (c.sites.size() > 31) fail(path, "sites", "more than 31 sites (status bit masks are 32-bit)");
  for (std::size_t i = 0; i < c.sites.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (c.sites[i] == c.sites[j])
        fail(path, "sites[" + std::to_string(i) + "]", "duplicate site '" + c.sites[i] + "'");

  const YamlNode sensors = root["sensors"];
  if (sensors.is_none()) fail(path, "sensors", "missing (expected a sequence of sensor inputs)");
  r.sequence(sensors, "sensors");
  std::vector<int> served(c.sites.size(), -1);
  int i = 0;
  for (const YamlNode& s : sensors.elements()) {
    const std::string key = "sensors[" + std::to_string(i) + "]";
    if (!s.is_map()) fail(path, key, "found " + s.kind() + ", expected a map with 'type' and 'site'");
    sensors::SourceSpec sc;
    sc.origin = path + ": " + key;
    sc.site_count = c.sites.size();
    sc.type = r.string(s["type"], key + ".type", Need::kRequired).value_or("");
    if (!s["site"].is_none() && !s["sites"].is_none())
      fail(path, key, "give either 'site' or 'sites', not both");
    if (!s["site"].is_none()) {
      sc.sites.push_back(r.string(s["site"], key + ".site").value_or(""));
    } else if (!s["sites"].is_none()) {
      sc.sites = r.strings(s["sites"], key + ".sites").value_or(std::vector<std::string>{});
    } else {
      fail(path, key + ".site", "missing (expected the body site this sensor is worn on)");
    }
    for (std::size_t k = 0; k < sc.sites.size(); ++k) {
      const std::string skey =
          s["site"].is_none() ? key + ".sites[" + std::to_string(k) + "]" : key + ".site";
      const int idx = c.site_index(sc.sites[k]);
      if (idx < 0) fail(path, skey, "unknown site '" + sc.sites[k] + "' (not in 'sites')");
      if (served[static_cast<std::size_t>(idx)] >= 0)
        fail(path, skey,
             "site '" + sc.sites[k] + "' is already served by sensors[" +
                 std::to_string(served[static_cast<std::size_t>(idx)]) + "]");
      served[static_cast<std::size_t>(idx)] = i;
      sc.site_indices.push_back(idx);
    }
    for (const auto& name : s.keys()) {
      if (name == "type" || name == "site" || name == "sites") continue;
      const YamlNode v = s[name];
      if (v.is_map()) {
        std::map<std::string, std::string> sub;
        flatten(v, name, r, key, sub);
        sc.params.insert(sub.begin(), sub.end());
      } else if (v.is_seq()) {
        std::string joined;
        for (const YamlNode& e : v.elements()) joined += (joined.empty() ? "" : ",") + e.scalar_text();
        sc.params[name] = joined;
      } else {
        sc.params[name] = v.scalar_text();
      }
    }
    // Paths of file-based inputs and of plain ttys (a pty or FIFO next to the config) are relative to
    // the config file, whatever the daemon's working directory.
    for (const char* p : {"path", "file", "log"})
      if (sc.has(p) && (sc.type == "replay" || sc.type == "lcm_log" || sc.type == "rvc_tty"))
        sc.params[p] = resolve_relative(path, sc.params[p]);
    c.sensors.push_back(std::move(sc));
    ++i;
  }
  if (c.sensors.empty()) fail(path, "sensors", "empty, expected at least one sensor input");
  for (std::size_t k = 0; k < served.size(); ++k)
    if (served[k] < 0)
      fail(path, "sites[" + std::to_string(k) + "]", "site '" + c.sites[k] + "' is served by no sensor");

  const YamlNode out = root["output"];
  if (r.map(out, "output")) {
    r.check_keys(out, "output",
                 {"trigger", "rate_hz", "master_site", "variance", "joint_variance", "low_confidence_sigma"});
    c.output.variance = r.boolean(out["variance"], "output.variance").value_or(true);
    c.output.joint_variance = r.boolean(out["joint_variance"], "output.joint_variance").value_or(true);
    // Radians of RMS sigma; above pi an angle's sigma says nothing any more.
    c.output.low_confidence_sigma =
        r.number(out["low_confidence_sigma"], "output.low_confidence_sigma", Need::kOptional, 0.0, kPi);
    const std::string trig = r.string(out["trigger"], "output.trigger").value_or("rate");
    if (trig == "rate") {
      c.output.trigger = TriggerMode::kRate;
    } else if (trig == "master") {
      c.output.trigger = TriggerMode::kMaster;
    } else {
      fail(path, "output.trigger", "'" + trig + "', expected 'rate' or 'master'");
    }
    c.output.rate_hz =
        r.number(out["rate_hz"], "output.rate_hz", Need::kOptional, 1.0, 2000.0).value_or(100.0);
    c.output.master_site = r.string(out["master_site"], "output.master_site").value_or("");
  }
  if (c.output.trigger == TriggerMode::kMaster) {
    if (c.output.master_site.empty())
      fail(path, "output.master_site", "missing (required with trigger: master)");
    if (c.site_index(c.output.master_site) < 0)
      fail(path, "output.master_site", "unknown site '" + c.output.master_site + "' (not in 'sites')");
  }

  const YamlNode lcm = root["lcm"];
  if (r.map(lcm, "lcm")) {
    r.check_keys(
        lcm, "lcm",
        {"url", "pose_channel", "sensor_channel", "status_channel", "skeleton_channel", "calibrate_channel"});
    const auto text = [&](const char* name, std::string& value) {
      value = r.string(lcm[name], std::string("lcm.") + name).value_or(value);
    };
    text("url", c.lcm.url);
    text("pose_channel", c.lcm.pose_channel);
    text("sensor_channel", c.lcm.sensor_channel);
    text("status_channel", c.lcm.status_channel);
    text("skeleton_channel", c.lcm.skeleton_channel);
    text("calibrate_channel", c.lcm.calibrate_channel);
    if (const std::string problem = lcm_url_problem(c.lcm.url); !problem.empty())
      fail(path, "lcm.url", problem);
    // liblcm refuses longer channel names (LCM_MAX_CHANNEL_NAME_LENGTH) at publish time, silently.
    constexpr std::size_t kMaxChannel = 63;
    for (const auto& [name, value, may_be_empty] :
         {std::tuple<const char*, const std::string&, bool>{"pose_channel", c.lcm.pose_channel, false},
          {"sensor_channel", c.lcm.sensor_channel, true},
          {"status_channel", c.lcm.status_channel, false},
          {"skeleton_channel", c.lcm.skeleton_channel, false},
          {"calibrate_channel", c.lcm.calibrate_channel, true}}) {
      const std::string key = std::string("lcm.") + name;
      if (value.empty() && !may_be_empty) fail(path, key, "empty, expected a channel name");
      if (value.size() > kMaxChannel)
        fail(path, key, std::to_string(value.size()) + " characters, expected 1 .. 63");
    }
  }

  const YamlNode lat = root["latency"];
  if (r.map(lat, "latency")) {
    r.check_keys(lat, "latency", {"cpu_dma_latency_us"});
    const double us =
        r.number(lat["cpu_dma_latency_us"], "latency.cpu_dma_latency_us", Need::kOptional, -1.0, 2000000.0)
            .value_or(-1.0);
    if (us != std::floor(us)) fail(path, "latency.cpu_dma_latency_us", "not a whole number of microseconds");
    c.latency.cpu_dma_latency_us = static_cast<int>(us);
  }

  c.realtime = parse_realtime_config(root["realtime"], r);

  const YamlNode to = root["timeouts"];
  if (r.map(to, "timeouts")) {
    r.check_keys(to, "timeouts", {"degraded_ms", "hold_ms", "reconnect_min_ms", "reconnect_max_ms"});
    const auto ms = [&](const char* name, double fallback, double hi) {
      return ms_to_us(
          r.number(to[name], std::string("timeouts.") + name, Need::kOptional, 1.0, hi).value_or(fallback));
    };
    c.timeouts.degraded_us = ms("degraded_ms", 50.0, 60000.0);
    c.timeouts.hold_us = ms("hold_ms", 500.0, 600000.0);
    c.timeouts.reconnect_min_us = ms("reconnect_min_ms", 100.0, 60000.0);
    c.timeouts.reconnect_max_us = ms("reconnect_max_ms", 5000.0, 600000.0);
  }
  if (c.timeouts.hold_us < c.timeouts.degraded_us)
    fail(path, "timeouts.hold_ms",
         "shorter than timeouts.degraded_ms (a value is held only after it is degraded)");
  if (c.timeouts.reconnect_max_us < c.timeouts.reconnect_min_us)
    fail(path, "timeouts.reconnect_max_ms", "shorter than timeouts.reconnect_min_ms");

  const YamlNode cal = root["calibration"];
  if (r.map(cal, "calibration")) {
    r.check_keys(cal, "calibration", {"on_start", "duration_s", "file", "reference"});
    c.calibration.on_start = r.boolean(cal["on_start"], "calibration.on_start").value_or(false);
    c.calibration.duration_s =
        r.number(cal["duration_s"], "calibration.duration_s", Need::kOptional, 0.1, 600.0).value_or(3.0);
    c.calibration.file = resolve_relative(path, r.string(cal["file"], "calibration.file").value_or(""));
    const YamlNode ref = cal["reference"];
    if (!ref.is_none()) {
      if (!ref.is_map())
        fail(path, "calibration.reference",
             "found " + ref.kind() + ", expected a map site: [yaw, pitch, roll] (degrees)");
      for (const auto& site : ref.keys()) {
        const std::string key = "calibration.reference." + site;
        if (c.site_index(site) < 0) fail(path, key, "unknown site '" + site + "' (not in 'sites')");
        const YamlNode v = ref[site];
        if (!v.is_seq() || v.size() != 3)
          fail(path, key, "found " + v.kind() + ", expected [yaw, pitch, roll] in degrees");
        std::vector<double> ypr;
        for (const YamlNode& e : v.elements()) {
          if (!e.is_number()) fail(path, key, "found " + e.kind() + ", expected a number (degrees)");
          const double deg = e.as_double();
          if (!std::isfinite(deg) || std::abs(deg) > 360.0)
            fail(path, key, "angle out of range, expected -360 .. 360 degrees");
          ypr.push_back(deg * kPi / 180.0);
        }
        c.calibration.reference_ypr[site] = ypr;
      }
    }
  }
  return c;
}

ServerConfig load_server_config(const std::string& path) {
  return parse_server_config(io::read_yaml_text(path, path), path);
}

}  // namespace imupose::server
