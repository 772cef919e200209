#include "io/noise_yaml.hpp"

#include "imupose/core/error.hpp"
#include "io/yaml_reader.hpp"

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

namespace imupose::io {

NoiseParams load_noise_params(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error("noise file '" + path +
                "' does not exist (expected none, default, white:DEG or a YAML file)");
  const std::string label = "noise file " + path;
  const YamlNode root = YamlDocument::open_file(path, label).root();
  YamlReader r(label, YamlReader::Mode::kCollect);
  if (!root.is_map()) r.fail("(top level)", "found " + root.kind() + ", expected a map of keys");

  NoiseParams p;
  const YamlNode base = root["base"];
  if (!base.is_none()) {
    const std::string b = base.is_string() ? base.as_string() : std::string();
    if (b == "default") {
      p = NoiseParams::defaults();
    } else if (b != "none") {
      r.problem("base", "found " + base.kind() + ", expected 'none' or 'default'");
    }
  }
  constexpr double kDeg = kPi / 180.0;
  // Each key's range is checked in the file's own unit, so a problem names the key as written
  // (white_sd_deg: -3 is "-3 out of range 0 .. 180", not a radian value of another name).
  struct Field {
    double* value;
    double scale;
    double lo, hi;
  };
  const std::map<std::string, Field> fields{{"white_sd_deg", {&p.white_sd, kDeg, 0.0, 180.0}},
                                            {"bias_sd_deg", {&p.bias_sd, kDeg, 0.0, 180.0}},
                                            {"bias_tau_s", {&p.bias_tau, 1.0, 1e-3, 1e6}},
                                            {"yaw_walk_deg_per_sqrt_s", {&p.yaw_walk, kDeg, 0.0, 180.0}},
                                            {"quantum_deg", {&p.quantum, kDeg, 0.0, 90.0}},
                                            {"dropout_rate_hz", {&p.dropout_rate, 1.0, 0.0, 1000.0}},
                                            {"dropout_mean_s", {&p.dropout_mean_s, 1.0, 0.0, 3600.0}}};
  std::set<std::string> known{"base"};
  for (const auto& f : fields) known.insert(f.first);
  r.check_keys(root, "", known);
  // Over the keys present, so that a key without a value is a problem, not a default.
  for (const std::string& key : root.keys()) {
    const auto it = fields.find(key);
    if (it == fields.end()) continue;
    if (const auto v = r.number(root[key], key, YamlReader::Need::kRequired, it->second.lo, it->second.hi))
      *it->second.value = *v * it->second.scale;
  }
  r.throw_if_problems();
  try {
    p.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument("noise file " + path + ": " + e.what());
  }
  return p;
}

NoiseParams noise_from_spec(const std::string& spec) {
  if (auto preset = parse_noise_preset(spec)) return *preset;
  return load_noise_params(spec);
}

}  // namespace imupose::io
