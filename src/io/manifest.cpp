#include "io/manifest.hpp"

#include "imupose/core/error.hpp"
#include "io/yaml_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

namespace imupose::io {
namespace fs = std::filesystem;
namespace {

std::string join_lines(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += "\n  - " + s;
  return out;
}

std::string resolve(const std::string& base, const std::string& p) {
  if (p.empty()) return {};
  const fs::path path(p);
  if (path.is_absolute() || base.empty()) return path.lexically_normal().string();
  return (fs::path(base) / path).lexically_normal().string();
}

// A key every entry needs, as non-empty text (an unquoted id such as `actor: 7` is taken as text).
std::string required_text(YamlReader& r, const YamlNode& entry, const std::string& entry_key,
                          const char* name) {
  const std::string key = entry_key + "." + name;
  const std::string value = r.text(entry[name], key, YamlReader::Need::kRequired).value_or("");
  if (value.empty() && entry[name].is_string()) r.problem(key, "empty, expected a non-empty string");
  return value;
}

bool readable(const std::string& path, std::string& why) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    why = "does not exist";
    return false;
  }
  if (fs::is_directory(path, ec)) {
    why = "is a directory";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    why = std::string("cannot be opened: ") + std::strerror(errno);
    return false;
  }
  return true;
}

}  // namespace

std::vector<std::string> Manifest::actors() const {
  std::vector<std::string> out;
  for (const auto& e : entries)
    if (std::find(out.begin(), out.end(), e.actor) == out.end()) out.push_back(e.actor);
  return out;
}

std::vector<std::string> Manifest::entry_activities() const {
  std::vector<std::string> out;
  for (const auto& e : entries)
    if (std::find(out.begin(), out.end(), e.activity) == out.end()) out.push_back(e.activity);
  return out;
}

std::vector<ManifestEntry> Manifest::select(const std::string& actor,
                                            const std::vector<std::string>& acts) const {
  std::vector<ManifestEntry> out;
  for (const auto& e : entries) {
    if (!actor.empty() && e.actor != actor) continue;
    if (!acts.empty() && std::find(acts.begin(), acts.end(), e.activity) == acts.end()) continue;
    out.push_back(e);
  }
  return out;
}

int bvh_declared_frames(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open: " + std::strerror(errno));
  std::string line;
  int line_no = 0;
  bool hierarchy = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string w;
    if (!(words >> w)) continue;
    if (line_no <= 5 && w == "HIERARCHY") hierarchy = true;
    if (w == "Frames:") {
      if (!hierarchy) break;
      long long n = -1;
      std::string rest;
      if (!(words >> n) || (words >> rest) || n < 0 || n > 100000000)
        throw FormatError(path + ":" + std::to_string(line_no) + ": expected 'Frames: <count>'");
      return static_cast<int>(n);
    }
  }
  throw FormatError(path + ": not a BVH file (no HIERARCHY header and Frames: line)");
}

Manifest parse_manifest(const std::string& path, const std::string& data_root_override) {
  {
    std::string why;
    if (!readable(path, why)) throw Error("manifest " + path + " " + why);
  }
  const std::string label = "manifest " + path;
  const YamlNode root = YamlDocument::open_file(path, label).root();
  YamlReader r(label, YamlReader::Mode::kCollect);
  if (!root.is_map())
    r.fail("(top level)", "found " + root.kind() + ", expected a map with an 'entries' list");
  r.check_keys(root, "", {"name", "data_root", "body_model_dir", "min_frames", "activities", "entries"});
  Manifest m;
  m.path = path;
  const std::string dir = fs::path(path).parent_path().string();
  m.name = r.text(root["name"], "name").value_or("");
  const std::string data_root = r.text(root["data_root"], "data_root").value_or(".");
  m.data_root = data_root_override.empty() ? resolve(dir, data_root)
                                           : fs::path(data_root_override).lexically_normal().string();
  if (const auto body_dir = r.text(root["body_model_dir"], "body_model_dir"))
    m.body_model_dir = resolve(dir, *body_dir);
  m.min_frames = r.integer(root["min_frames"], "min_frames").value_or(m.min_frames);
  if (const auto acts = r.strings(root["activities"], "activities")) m.activities = *acts;
  const YamlNode entries = root["entries"];
  if (r.sequence(entries, "entries", YamlReader::Need::kRequired)) {
    int index = 0;
    for (const YamlNode& node : entries.elements()) {
      const std::string key = "entries[" + std::to_string(index) + "]";
      if (!node.is_map()) {
        r.problem(key, "found " + node.kind() + ", expected a map (file, actor, activity, skeleton, ...)");
        ++index;
        continue;
      }
      r.check_keys(node, key,
                   {"file", "actor", "activity", "skeleton", "body_model", "sensor_log", "sequence",
                    "first_frame", "last_frame"});
      ManifestEntry e;
      e.index = index;
      e.file = required_text(r, node, key, "file");
      e.actor = required_text(r, node, key, "actor");
      e.activity = required_text(r, node, key, "activity");
      // `body_model` is an alias of `skeleton`.
      std::optional<std::string> skeleton = r.text(node["skeleton"], key + ".skeleton");
      if (!skeleton) skeleton = r.text(node["body_model"], key + ".body_model");
      e.skeleton = skeleton.value_or("");
      if (e.skeleton.empty())
        r.problem(key + ".skeleton", "missing or empty (expected a body-model name or YAML path)");
      e.sensor_log = r.text(node["sensor_log"], key + ".sensor_log").value_or("");
      e.sequence = r.text(node["sequence"], key + ".sequence").value_or("");
      e.first_frame = r.integer(node["first_frame"], key + ".first_frame").value_or(e.first_frame);
      e.last_frame = r.integer(node["last_frame"], key + ".last_frame").value_or(e.last_frame);
      e.path = resolve(m.data_root, e.file);
      if (!e.sensor_log.empty()) e.sensor_log_path = resolve(m.data_root, e.sensor_log);
      if (e.sequence.empty()) e.sequence = fs::path(e.file).stem().string();
      m.entries.push_back(std::move(e));
      ++index;
    }
  }
  r.throw_if_problems();
  return m;
}

std::vector<std::string> validate_manifest(Manifest& m, const ManifestOptions& options) {
  std::vector<std::string> problems;
  std::vector<std::string> allowed = m.activities;
  allowed.insert(allowed.end(), options.known_activities.begin(), options.known_activities.end());
  const int min_frames = options.min_frames >= 0 ? options.min_frames
                         : m.min_frames >= 0     ? m.min_frames
                                                 : ManifestOptions::kDefaultMinFrames;
  const std::string dir = fs::path(m.path).parent_path().string();
  std::vector<std::string> sequences;
  for (ManifestEntry& e : m.entries) {
    const std::string where = "entries[" + std::to_string(e.index) + "] (" + e.file + ")";
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), e.activity) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      problems.push_back(where + ": unknown activity '" + e.activity + "' (known: " + list + ")");
    }
    // Skeleton / body model.
    const bool is_path = e.skeleton.find('/') != std::string::npos ||
                         (e.skeleton.size() > 5 && e.skeleton.substr(e.skeleton.size() - 5) == ".yaml");
    e.body_model_path.clear();
    if (is_path) {
      const std::string p = resolve(dir, e.skeleton);
      std::string why;
      if (!options.check_files || readable(p, why)) {
        e.body_model_path = p;
      } else {
        problems.push_back(where + ": body model file '" + p + "' " + why);
      }
    } else if (!m.body_model_dir.empty()) {
      const std::string p = resolve(m.body_model_dir, e.skeleton + ".yaml");
      std::string why;
      if (!options.check_files || readable(p, why)) {
        e.body_model_path = p;
      } else {
        problems.push_back(where + ": unknown skeleton '" + e.skeleton + "' (no " + p + ")");
      }
    } else {
      problems.push_back(where + ": skeleton '" + e.skeleton +
                         "' is a name but the manifest has no body_model_dir to look it up in");
    }
    bool range_ok = true;
    if (e.first_frame < 0) {
      problems.push_back(where + ": first_frame must be >= 0");
      range_ok = false;
    }
    if (e.last_frame >= 0 && e.last_frame < e.first_frame) {
      problems.push_back(where + ": last_frame " + std::to_string(e.last_frame) + " is before first_frame " +
                         std::to_string(e.first_frame));
      range_ok = false;
    }
    if (std::find(sequences.begin(), sequences.end(), e.actor + "/" + e.sequence) != sequences.end())
      problems.push_back(where + ": duplicate sequence id '" + e.sequence + "' for actor '" + e.actor + "'");
    sequences.push_back(e.actor + "/" + e.sequence);
    if (!options.check_files) continue;
    std::string why;
    if (!readable(e.path, why)) {
      problems.push_back(where + ": motion file '" + e.path + "' " + why);
    } else {
      try {
        e.declared_frames = bvh_declared_frames(e.path);
        const int last =
            e.last_frame < 0 ? e.declared_frames - 1 : std::min(e.last_frame, e.declared_frames - 1);
        const int frames = std::max(0, last - e.first_frame + 1);
        if (e.last_frame >= e.declared_frames)
          problems.push_back(where + ": last_frame " + std::to_string(e.last_frame) + " beyond the file's " +
                             std::to_string(e.declared_frames) + " frames");
        if (range_ok && frames < min_frames)
          problems.push_back(where + ": take has " + std::to_string(frames) +
                             " frames in range, fewer than the minimum " + std::to_string(min_frames));
      } catch (const Error& err) {
        problems.push_back(where + ": " + err.what());
      }
    }
    if (!e.sensor_log_path.empty() && !readable(e.sensor_log_path, why))
      problems.push_back(where + ": sensor log '" + e.sensor_log_path + "' " + why);
  }
  return problems;
}

Manifest load_manifest(const std::string& path, const ManifestOptions& options,
                       std::vector<std::string>* warnings) {
  Manifest m = parse_manifest(path, options.data_root);
  const std::vector<std::string> problems = validate_manifest(m, options);
  if (problems.empty()) return m;
  if (!options.skip_bad)
    throw InvalidArgument("manifest " + path + ": " + std::to_string(problems.size()) +
                          " problem(s) (fix or remove the entries named):" + join_lines(problems));
  // Drop every entry named in a problem (problems are prefixed "entries[i] ").
  std::vector<ManifestEntry> kept;
  for (const ManifestEntry& e : m.entries) {
    const std::string prefix = "entries[" + std::to_string(e.index) + "] ";
    const bool bad = std::any_of(problems.begin(), problems.end(),
                                 [&](const std::string& p) { return p.rfind(prefix, 0) == 0; });
    if (!bad) kept.push_back(e);
  }
  m.entries = std::move(kept);
  if (warnings != nullptr)
    for (const auto& p : problems) warnings->push_back("manifest " + path + ": skipped: " + p);
  return m;
}

}  // namespace imupose::io
