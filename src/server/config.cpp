#include "server/config.hpp"

#include <opencv2/core.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"

namespace imupose::server {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& key, const std::string& what) {
  throw FormatError(path + ": " + key + ": " + what);
}

std::string node_kind(const cv::FileNode& n) {
  if (n.isNone()) return "nothing";
  if (n.isMap()) return "a map";
  if (n.isSeq()) return "a sequence";
  if (n.isString()) return "the string '" + static_cast<std::string>(n) + "'";
  if (n.isInt()) return "the integer " + std::to_string(static_cast<int>(n));
  if (n.isReal()) return "the number " + std::to_string(static_cast<double>(n));
  return "an unknown node";
}

std::string scalar_text(const cv::FileNode& n) {
  if (n.isString()) return static_cast<std::string>(n);
  if (n.isInt()) return std::to_string(static_cast<int>(n));
  if (n.isReal()) {
    std::ostringstream os;
    os.precision(17);
    os << static_cast<double>(n);
    return os.str();
  }
  return {};
}

struct Reader {
  std::string path;

  std::string string(const cv::FileNode& parent, const std::string& name, const std::string& key,
                     const std::string& fallback, bool required = false) const {
    const cv::FileNode n = parent[name];
    if (n.isNone()) {
      if (required) fail(path, key, "missing (expected a string)");
      return fallback;
    }
    if (!n.isString()) fail(path, key, "found " + node_kind(n) + ", expected a string");
    return static_cast<std::string>(n);
  }

  double number(const cv::FileNode& parent, const std::string& name, const std::string& key, double fallback,
                double lo, double hi) const {
    const cv::FileNode n = parent[name];
    if (n.isNone()) return fallback;
    if (!n.isInt() && !n.isReal()) fail(path, key, "found " + node_kind(n) + ", expected a number");
    const double v = n.isInt() ? static_cast<double>(static_cast<int>(n)) : static_cast<double>(n);
    if (!std::isfinite(v) || v < lo || v > hi) {
      std::ostringstream os;
      os << "value " << v << " out of range, expected " << lo << " .. " << hi;
      fail(path, key, os.str());
    }
    return v;
  }

  bool boolean(const cv::FileNode& parent, const std::string& name, const std::string& key,
               bool fallback) const {
    const cv::FileNode n = parent[name];
    if (n.isNone()) return fallback;
    if (n.isInt()) {
      const int v = static_cast<int>(n);
      if (v == 0 || v == 1) return v == 1;
    }
    if (n.isString()) {
      const std::string s = static_cast<std::string>(n);
      if (s == "true" || s == "yes" || s == "on") return true;
      if (s == "false" || s == "no" || s == "off") return false;
    }
    fail(path, key, "found " + node_kind(n) + ", expected true/false (or 1/0)");
  }

  std::vector<std::string> strings(const cv::FileNode& n, const std::string& key) const {
    if (!n.isSeq()) fail(path, key, "found " + node_kind(n) + ", expected a sequence of strings");
    std::vector<std::string> out;
    int i = 0;
    for (const auto& e : n) {
      if (!e.isString())
        fail(path, key + "[" + std::to_string(i) + "]", "found " + node_kind(e) + ", expected a string");
      out.push_back(static_cast<std::string>(e));
      ++i;
    }
    return out;
  }

  void check_keys(const cv::FileNode& map, const std::string& key,
                  const std::set<std::string>& allowed) const {
    for (const auto& name : map.keys())
      if (allowed.count(name) == 0) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(path, key.empty() ? name : key + "." + name, "unknown key (expected one of: " + list + ")");
      }
  }
};

void flatten(const cv::FileNode& n, const std::string& prefix, const std::string& path,
             const std::string& key, std::map<std::string, std::string>& out) {
  for (const auto& name : n.keys()) {
    const cv::FileNode c = n[name];
    const std::string full = prefix.empty() ? name : prefix + "." + name;
    if (c.isMap()) {
      flatten(c, full, path, key, out);
    } else if (c.isSeq()) {
      std::string joined;
      for (const auto& e : c) {
        if (e.isMap() || e.isSeq()) fail(path, key + "." + full, "nested sequences are not supported here");
        joined += (joined.empty() ? "" : ",") + scalar_text(e);
      }
      out[full] = joined;
    } else {
      out[full] = scalar_text(c);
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
  cv::FileStorage fs;
  try {
    // FileStorage wants the YAML directive; accept files without it.
    const std::string text = yaml.rfind("%YAML", 0) == 0 ? yaml : "%YAML:1.0\n---\n" + yaml;
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw FormatError(path + ": not a valid YAML file: " + e.msg);
  }
  if (!fs.isOpened()) throw FormatError(path + ": not a valid YAML file");
  const Reader r{path};
  const cv::FileNode root = fs.root();
  if (!root.isMap()) fail(path, "(top level)", "expected a map of keys");
  r.check_keys(
      root, "",
      {"model", "sites", "sensors", "output", "lcm", "timeouts", "calibration", "latency", "log_level"});

  ServerConfig c;
  c.path = path;
  c.model_path = resolve_relative(path, r.string(root, "model", "model", "", true));
  if (c.model_path.empty()) fail(path, "model", "empty path");
  c.log_level = r.string(root, "log_level", "log_level", "info");
  if (std::set<std::string>{"trace", "debug", "info", "warn", "error", "critical", "off"}.count(
          c.log_level) == 0)
    fail(path, "log_level",
         "'" + c.log_level + "', expected trace, debug, info, warn, error, critical or off");

  if (root["sites"].isNone()) fail(path, "sites", "missing (expected the body sites in model input order)");
  c.sites = r.strings(root["sites"], "sites");
  if (c.sites.empty()) fail(path, "sites", "empty, expected at least one site");
  if (c.sites.size() > 31) fail(path, "sites", "more than 31 sites (status bit masks are 32-bit)");
  for (std::size_t i = 0; i < c.sites.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (c.sites[i] == c.sites[j])
        fail(path, "sites[" + std::to_string(i) + "]", "duplicate site '" + c.sites[i] + "'");

  const cv::FileNode sensors = root["sensors"];
  if (sensors.isNone()) fail(path, "sensors", "missing (expected a sequence of sensor inputs)");
  if (!sensors.isSeq()) fail(path, "sensors", "found " + node_kind(sensors) + ", expected a sequence");
  std::vector<int> served(c.sites.size(), -1);
  int i = 0;
  for (const auto& s : sensors) {
    const std::string key = "sensors[" + std::to_string(i) + "]";
    if (!s.isMap()) fail(path, key, "found " + node_kind(s) + ", expected a map with 'type' and 'site'");
    sensors::SourceSpec sc;
    sc.origin = path + ": " + key;
    sc.site_count = c.sites.size();
    sc.type = r.string(s, "type", key + ".type", "", true);
    if (!s["site"].isNone() && !s["sites"].isNone())
      fail(path, key, "give either 'site' or 'sites', not both");
    if (!s["site"].isNone()) {
      sc.sites.push_back(r.string(s, "site", key + ".site", ""));
    } else if (!s["sites"].isNone()) {
      sc.sites = r.strings(s["sites"], key + ".sites");
    } else {
      fail(path, key + ".site", "missing (expected the body site this sensor is worn on)");
    }
    for (std::size_t k = 0; k < sc.sites.size(); ++k) {
      const std::string skey = s["site"].isNone() ? key + ".sites[" + std::to_string(k) + "]" : key + ".site";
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
      const cv::FileNode v = s[name];
      if (v.isMap()) {
        std::map<std::string, std::string> sub;
        flatten(v, name, path, key, sub);
        sc.params.insert(sub.begin(), sub.end());
      } else if (v.isSeq()) {
        std::string joined;
        for (const auto& e : v) joined += (joined.empty() ? "" : ",") + scalar_text(e);
        sc.params[name] = joined;
      } else {
        sc.params[name] = scalar_text(v);
      }
    }
    // Paths of file-based inputs are relative to the config file.
    for (const char* p : {"path", "file", "log"})
      if (sc.has(p) && (sc.type == "replay" || sc.type == "lcm_log"))
        sc.params[p] = resolve_relative(path, sc.params[p]);
    c.sensors.push_back(std::move(sc));
    ++i;
  }
  if (c.sensors.empty()) fail(path, "sensors", "empty, expected at least one sensor input");
  for (std::size_t k = 0; k < served.size(); ++k)
    if (served[k] < 0)
      fail(path, "sites[" + std::to_string(k) + "]", "site '" + c.sites[k] + "' is served by no sensor");

  const cv::FileNode out = root["output"];
  if (!out.isNone()) {
    if (!out.isMap()) fail(path, "output", "found " + node_kind(out) + ", expected a map");
    r.check_keys(out, "output", {"trigger", "rate_hz", "master_site", "variance"});
    c.output.variance = r.boolean(out, "variance", "output.variance", true);
    const std::string trig = r.string(out, "trigger", "output.trigger", "rate");
    if (trig == "rate") {
      c.output.trigger = TriggerMode::kRate;
    } else if (trig == "master") {
      c.output.trigger = TriggerMode::kMaster;
    } else {
      fail(path, "output.trigger", "'" + trig + "', expected 'rate' or 'master'");
    }
    c.output.rate_hz = r.number(out, "rate_hz", "output.rate_hz", 100.0, 1.0, 2000.0);
    c.output.master_site = r.string(out, "master_site", "output.master_site", "");
  }
  if (c.output.trigger == TriggerMode::kMaster) {
    if (c.output.master_site.empty())
      fail(path, "output.master_site", "missing (required with trigger: master)");
    if (c.site_index(c.output.master_site) < 0)
      fail(path, "output.master_site", "unknown site '" + c.output.master_site + "' (not in 'sites')");
  }

  const cv::FileNode lcm = root["lcm"];
  if (!lcm.isNone()) {
    if (!lcm.isMap()) fail(path, "lcm", "found " + node_kind(lcm) + ", expected a map");
    r.check_keys(
        lcm, "lcm",
        {"url", "pose_channel", "sensor_channel", "status_channel", "skeleton_channel", "calibrate_channel"});
    c.lcm.url = r.string(lcm, "url", "lcm.url", c.lcm.url);
    c.lcm.pose_channel = r.string(lcm, "pose_channel", "lcm.pose_channel", c.lcm.pose_channel);
    c.lcm.sensor_channel = r.string(lcm, "sensor_channel", "lcm.sensor_channel", c.lcm.sensor_channel);
    c.lcm.status_channel = r.string(lcm, "status_channel", "lcm.status_channel", c.lcm.status_channel);
    c.lcm.skeleton_channel =
        r.string(lcm, "skeleton_channel", "lcm.skeleton_channel", c.lcm.skeleton_channel);
    c.lcm.calibrate_channel =
        r.string(lcm, "calibrate_channel", "lcm.calibrate_channel", c.lcm.calibrate_channel);
    if (c.lcm.pose_channel.empty()) fail(path, "lcm.pose_channel", "empty, expected a channel name");
  }

  const cv::FileNode lat = root["latency"];
  if (!lat.isNone()) {
    if (!lat.isMap()) fail(path, "latency", "found " + node_kind(lat) + ", expected a map");
    r.check_keys(lat, "latency", {"cpu_dma_latency_us"});
    const double us =
        r.number(lat, "cpu_dma_latency_us", "latency.cpu_dma_latency_us", -1.0, -1.0, 2000000.0);
    if (us != std::floor(us)) fail(path, "latency.cpu_dma_latency_us", "not a whole number of microseconds");
    c.latency.cpu_dma_latency_us = static_cast<int>(us);
  }

  const cv::FileNode to = root["timeouts"];
  if (!to.isNone()) {
    if (!to.isMap()) fail(path, "timeouts", "found " + node_kind(to) + ", expected a map");
    r.check_keys(to, "timeouts", {"degraded_ms", "hold_ms", "reconnect_min_ms", "reconnect_max_ms"});
    c.timeouts.degraded_us =
        ms_to_us(r.number(to, "degraded_ms", "timeouts.degraded_ms", 50.0, 1.0, 60000.0));
    c.timeouts.hold_us = ms_to_us(r.number(to, "hold_ms", "timeouts.hold_ms", 500.0, 1.0, 600000.0));
    c.timeouts.reconnect_min_us =
        ms_to_us(r.number(to, "reconnect_min_ms", "timeouts.reconnect_min_ms", 100.0, 1.0, 60000.0));
    c.timeouts.reconnect_max_us =
        ms_to_us(r.number(to, "reconnect_max_ms", "timeouts.reconnect_max_ms", 5000.0, 1.0, 600000.0));
  }
  if (c.timeouts.hold_us < c.timeouts.degraded_us)
    fail(path, "timeouts.hold_ms",
         "shorter than timeouts.degraded_ms (a value is held only after it is degraded)");
  if (c.timeouts.reconnect_max_us < c.timeouts.reconnect_min_us)
    fail(path, "timeouts.reconnect_max_ms", "shorter than timeouts.reconnect_min_ms");

  const cv::FileNode cal = root["calibration"];
  if (!cal.isNone()) {
    if (!cal.isMap()) fail(path, "calibration", "found " + node_kind(cal) + ", expected a map");
    r.check_keys(cal, "calibration", {"on_start", "duration_s", "file", "reference"});
    c.calibration.on_start = r.boolean(cal, "on_start", "calibration.on_start", false);
    c.calibration.duration_s = r.number(cal, "duration_s", "calibration.duration_s", 3.0, 0.1, 600.0);
    c.calibration.file = resolve_relative(path, r.string(cal, "file", "calibration.file", ""));
    const cv::FileNode ref = cal["reference"];
    if (!ref.isNone()) {
      if (!ref.isMap())
        fail(path, "calibration.reference",
             "found " + node_kind(ref) + ", expected a map site: [yaw, pitch, roll] (degrees)");
      for (const auto& site : ref.keys()) {
        const std::string key = "calibration.reference." + site;
        if (c.site_index(site) < 0) fail(path, key, "unknown site '" + site + "' (not in 'sites')");
        const cv::FileNode v = ref[site];
        if (!v.isSeq() || v.size() != 3)
          fail(path, key, "found " + node_kind(v) + ", expected [yaw, pitch, roll] in degrees");
        std::vector<double> ypr;
        for (const auto& e : v) {
          if (!e.isInt() && !e.isReal())
            fail(path, key, "found " + node_kind(e) + ", expected a number (degrees)");
          const double deg = e.isInt() ? static_cast<double>(static_cast<int>(e)) : static_cast<double>(e);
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
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path + ": cannot open the config file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_server_config(ss.str(), path);
}

}  // namespace imupose::server
