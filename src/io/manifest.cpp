#include "io/manifest.hpp"

#include "imupose/core/error.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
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

// Reads an optional string key; a YAML integer (e.g. an unquoted actor id) is accepted as text.
bool read_string(const cv::FileNode& map, const char* key, std::string& out, std::vector<std::string>& errors,
                 const std::string& where, bool required) {
  const cv::FileNode n = map[key];
  if (n.empty() || n.isNone()) {
    if (required) errors.push_back(where + ": missing key '" + key + "'");
    return false;
  }
  if (n.isString()) {
    out = static_cast<std::string>(n);
  } else if (n.isInt()) {
    out = std::to_string(static_cast<int>(n));
  } else {
    errors.push_back(where + ": key '" + key + "' must be a string");
    return false;
  }
  if (required && out.empty()) {
    errors.push_back(where + ": key '" + key + "' is empty");
    return false;
  }
  return true;
}

bool read_int(const cv::FileNode& map, const char* key, int& out, std::vector<std::string>& errors,
              const std::string& where) {
  const cv::FileNode n = map[key];
  if (n.empty() || n.isNone()) return false;
  if (!n.isInt()) {
    errors.push_back(where + ": key '" + key + "' must be an integer");
    return false;
  }
  out = static_cast<int>(n);
  return true;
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
  cv::FileStorage storage;
  try {
    storage.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw FormatError("manifest " + path + ": not valid YAML: " + e.what());
  }
  if (!storage.isOpened()) throw FormatError("manifest " + path + ": cannot be parsed as YAML");
  const cv::FileNode root = storage.root();
  Manifest m;
  m.path = path;
  const std::string dir = fs::path(path).parent_path().string();
  std::vector<std::string> errors;
  if (!root.isMap())
    throw FormatError("manifest " + path + ": top level must be a mapping with an 'entries' list");
  read_string(root, "name", m.name, errors, path, false);
  std::string data_root = ".";
  read_string(root, "data_root", data_root, errors, path, false);
  m.data_root = data_root_override.empty() ? resolve(dir, data_root)
                                           : fs::path(data_root_override).lexically_normal().string();
  std::string body_dir;
  if (read_string(root, "body_model_dir", body_dir, errors, path, false))
    m.body_model_dir = resolve(dir, body_dir);
  read_int(root, "min_frames", m.min_frames, errors, path);
  const cv::FileNode acts = root["activities"];
  if (!acts.empty() && !acts.isNone()) {
    if (!acts.isSeq()) {
      errors.push_back(path + ": 'activities' must be a list of names");
    } else {
      for (const cv::FileNode& a : acts) {
        if (a.isString()) {
          m.activities.push_back(static_cast<std::string>(a));
        } else {
          errors.push_back(path + ": 'activities' must contain strings only");
        }
      }
    }
  }
  const cv::FileNode entries = root["entries"];
  if (entries.empty() || !entries.isSeq()) {
    errors.push_back(path + ": missing 'entries' list");
  } else {
    int index = 0;
    for (const cv::FileNode& node : entries) {
      const std::string where = path + ": entries[" + std::to_string(index) + "]";
      if (!node.isMap()) {
        errors.push_back(where + ": must be a mapping (file, actor, activity, skeleton, ...)");
        ++index;
        continue;
      }
      ManifestEntry e;
      e.index = index;
      read_string(node, "file", e.file, errors, where, true);
      read_string(node, "actor", e.actor, errors, where, true);
      read_string(node, "activity", e.activity, errors, where, true);
      if (!read_string(node, "skeleton", e.skeleton, errors, where, false))
        read_string(node, "body_model", e.skeleton, errors, where, false);
      if (e.skeleton.empty())
        errors.push_back(where + ": missing key 'skeleton' (body-model name or YAML path)");
      read_string(node, "sensor_log", e.sensor_log, errors, where, false);
      read_string(node, "sequence", e.sequence, errors, where, false);
      read_int(node, "first_frame", e.first_frame, errors, where);
      read_int(node, "last_frame", e.last_frame, errors, where);
      e.path = resolve(m.data_root, e.file);
      if (!e.sensor_log.empty()) e.sensor_log_path = resolve(m.data_root, e.sensor_log);
      if (e.sequence.empty()) e.sequence = fs::path(e.file).stem().string();
      m.entries.push_back(std::move(e));
      ++index;
    }
  }
  if (!errors.empty())
    throw FormatError("manifest " + path + ": " + std::to_string(errors.size()) +
                      " problem(s):" + join_lines(errors));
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
                          " problem(s) (use --skip-bad to drop bad entries):" + join_lines(problems));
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
