// Dataset manifests: which recordings make up a training/evaluation set.
//
// A manifest is YAML (read with io/yaml_reader.hpp; the %YAML directive is optional):
//
//   %YAML:1.0
//   ---
//   name: cmu
//   data_root: "../../../shared/data"   # optional; relative to the manifest's folder; default "."
//   body_model_dir: "../body"           # optional; where skeleton names resolve (<dir>/<name>.yaml)
//   activities: [ walk, run, dribble ]  # optional; entries with another activity are an error
//   min_frames: 20                      # optional (default 20); shorter takes are an error
//   entries:
//     - { file: "cmu-mb/walking/07_01.bvh", actor: "07", activity: walk, skeleton: cmu_cgspeed }
//     - { file: "x.bvh", actor: a, activity: run, skeleton: "my/body.yaml", sensor_log: "x.csv",
//         first_frame: 10, last_frame: 400, sequence: "x-take1" }
//
// Paths of entries (file, sensor_log) are relative to the data root: the command line's --data-root
// when given (ManifestOptions::data_root), else the manifest's data_root resolved against the
// manifest's folder. `skeleton` (alias `body_model`) is a body-model name looked up as
// <body_model_dir>/<name>.yaml, or a path (containing '/' or ending in .yaml) relative to the manifest.
// Frame range: BVH file frames [first_frame, last_frame] (inclusive, -1 = last), applied before the
// clean-up of leading reference-pose frames.
//
// Loading reports ALL problems at once: structural ones (not a mapping, missing or mistyped keys) as
// one FormatError ("manifest <path>: N problem(s):" and one "<key>: found ..., expected ..." each; a key not
// listed above is "unknown key (did you mean ...?)", at the top level and in entries); content
// problems (missing/unreadable file, unknown activity or skeleton, a take shorter than the minimum, a bad
// frame range) as one InvalidArgument, or, with skip_bad, as warnings with the bad entries dropped.
#pragma once

#include <string>
#include <vector>

namespace imupose::io {

struct ManifestEntry {
  int index = 0;     ///< position in the manifest's entries (0-based), for messages
  std::string file;  ///< as written
  std::string path;  ///< resolved BVH path
  std::string actor;
  std::string activity;
  std::string skeleton;         ///< body-model name or path, as written
  std::string body_model_path;  ///< resolved body-model YAML ("" when it could not be resolved)
  std::string sensor_log;       ///< optional, as written
  std::string sensor_log_path;  ///< resolved, "" when none
  int first_frame = 0;
  int last_frame = -1;       ///< inclusive; -1 = the last frame
  std::string sequence;      ///< sequence id; default: the file name without folder and extension
  int declared_frames = -1;  ///< the BVH header's frame count (filled by validation, -1 unknown)
};

struct Manifest {
  std::string path;  ///< the manifest file
  std::string name;
  std::string data_root;                ///< resolved data root
  std::string body_model_dir;           ///< resolved
  std::vector<std::string> activities;  ///< declared activity list (empty: any)
  int min_frames = -1;                  ///< manifest's own minimum (-1: not given)
  std::vector<ManifestEntry> entries;

  /// Distinct actors / activities in entry order.
  [[nodiscard]] std::vector<std::string> actors() const;
  [[nodiscard]] std::vector<std::string> entry_activities() const;
  /// Entries of one actor (all actors when empty), optionally restricted to some activities.
  [[nodiscard]] std::vector<ManifestEntry> select(const std::string& actor,
                                                  const std::vector<std::string>& activities = {}) const;
};

struct ManifestOptions {
  std::string data_root;  ///< overrides the manifest's data_root when non-empty (e.g. --data-root)
  /// Minimum frames of a take within its range: -1 = the manifest's min_frames, or kDefaultMinFrames
  /// when it has none; any other value overrides the manifest (e.g. a command-line option).
  int min_frames = -1;
  static constexpr int kDefaultMinFrames = 20;
  bool skip_bad = false;    ///< drop bad entries with warnings instead of throwing
  bool check_files = true;  ///< check that files exist/are readable and read the BVH frame counts
  std::vector<std::string> known_activities;  ///< extra allowed activities (empty: manifest's list)
};

/// Parses a manifest without checking files (structure errors → one FormatError listing all).
[[nodiscard]] Manifest parse_manifest(const std::string& path, const std::string& data_root_override = "");

/// All content problems of a parsed manifest, one message per problem ("entries[3] (x.bvh): ...").
/// Fills ManifestEntry::declared_frames when the file was read.
[[nodiscard]] std::vector<std::string> validate_manifest(Manifest& manifest, const ManifestOptions& options);

/// parse_manifest + validate_manifest. Problems → InvalidArgument listing all of them, unless
/// options.skip_bad: then the bad entries are removed and the problems appended to `warnings`.
[[nodiscard]] Manifest load_manifest(const std::string& path, const ManifestOptions& options = {},
                                     std::vector<std::string>* warnings = nullptr);

/// Frame count declared in a BVH file's "Frames:" line (reads only up to it). Throws Error when the
/// file cannot be opened, FormatError when there is no valid Frames line.
[[nodiscard]] int bvh_declared_frames(const std::string& path);

}  // namespace imupose::io
