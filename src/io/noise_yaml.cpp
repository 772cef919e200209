#include "io/noise_yaml.hpp"

#include "imupose/core/error.hpp"

#include <opencv2/core.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <vector>

namespace imupose::io {

NoiseParams load_noise_params(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error("noise file '" + path +
                "' does not exist (expected none, default, white:DEG or a YAML file)");
  cv::FileStorage storage;
  try {
    storage.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw FormatError("noise file " + path + ": not valid YAML: " + e.what());
  }
  if (!storage.isOpened()) throw FormatError("noise file " + path + ": cannot be parsed as YAML");
  const cv::FileNode root = storage.root();
  if (!root.isMap()) throw FormatError("noise file " + path + ": top level must be a mapping");

  NoiseParams p;
  std::vector<std::string> errors;
  const cv::FileNode base = root["base"];
  if (!base.empty() && !base.isNone()) {
    const std::string b = base.isString() ? static_cast<std::string>(base) : std::string();
    if (b == "default") {
      p = NoiseParams::defaults();
    } else if (b != "none") {
      errors.push_back("key 'base' must be 'none' or 'default'");
    }
  }
  constexpr double kDeg = kPi / 180.0;
  struct Field {
    double* value;
    double scale;
  };
  const std::map<std::string, Field> fields{
      {"white_sd_deg", {&p.white_sd, kDeg}},       {"bias_sd_deg", {&p.bias_sd, kDeg}},
      {"bias_tau_s", {&p.bias_tau, 1.0}},          {"yaw_walk_deg_per_sqrt_s", {&p.yaw_walk, kDeg}},
      {"quantum_deg", {&p.quantum, kDeg}},         {"dropout_rate_hz", {&p.dropout_rate, 1.0}},
      {"dropout_mean_s", {&p.dropout_mean_s, 1.0}}};
  for (const std::string& key : root.keys()) {
    if (key == "base") continue;
    const auto it = fields.find(key);
    if (it == fields.end()) {
      std::string known;
      for (const auto& f : fields) known += (known.empty() ? "" : ", ") + f.first;
      errors.push_back("unknown key '" + key + "' (known: base, " + known + ")");
      continue;
    }
    const cv::FileNode n = root[key];
    if (!n.isReal() && !n.isInt()) {
      errors.push_back("key '" + key + "' must be a number");
      continue;
    }
    *it->second.value = static_cast<double>(n) * it->second.scale;
  }
  if (!errors.empty()) {
    std::string msg = "noise file " + path + ": " + std::to_string(errors.size()) + " problem(s):";
    for (const auto& e : errors) msg += "\n  - " + e;
    throw FormatError(msg);
  }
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
