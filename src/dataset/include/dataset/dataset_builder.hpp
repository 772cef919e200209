// The dataset builder: recordings (BVH mocap, optionally with a real sensor log) -> the learning data
// of the paper, X (frames x d sensor features) and Y (frames x 35 joint angles), with sequence,
// actor and activity labels. posesynth, posetrain --manifest and poseeval all build on it.
//
// Per take:  load BVH -> frame range -> drop leading reference-pose/degenerate frames -> resample to
// the target rate (slerp) -> forward kinematics (Z-up world) -> virtual sensors (virtual_sensor.hpp)
// -> noise model (sensor_noise.hpp, seeded per sequence and site) -> features (sensor_features.hpp);
// Y = the body model's joint angles (body_model.hpp), unwrapped over time.
// With a real sensor log (manifest `sensor_log`), the log replaces the virtual readings: its clock
// offset to the mocap is estimated by cross-correlating the gravity components of the log against
// those of the noise-free virtual sensors (time_alignment.hpp), the log is slerp-resampled onto the
// mocap frames, and frames the log does not cover are dropped.
//
// Noise seeds are derived from (options.seed, actor/sequence id, site), so a sequence's noise does not
// depend on which other entries are built with it or in which order; that is what lets
// build_training_set build the takes on several threads with the same result.
#pragma once

#include "imupose/motion/body_model.hpp"
#include "imupose/motion/body_skeleton.hpp"
#include "imupose/motion/bvh.hpp"
#include "imupose/motion/sensor_features.hpp"
#include "imupose/motion/sensor_noise.hpp"
#include "imupose/motion/time_alignment.hpp"
#include "imupose/motion/virtual_sensor.hpp"
#include "io/manifest.hpp"
#include "io/sensor_log.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace imupose::dataset {

struct SynthesisOptions {
  std::vector<BodySite> layout = sensor_layout(4);
  FeatureRepresentation representation = FeatureRepresentation::kPitchRoll;
  NoiseParams noise = NoiseParams::defaults();
  std::uint64_t seed = 1;
  double rate_hz = 0.0;                   ///< target frame rate; 0 = keep the file's
  bool drop_leading_frames = true;        ///< drop reference-pose / degenerate leading frames
  std::vector<SitePlacement> placements;  ///< per-site joint/mounting overrides
  bool anatomical_mounting = true;        ///< mount from the body model's reference pose (virtual_sensor.hpp)
  Eigen::VectorXd roll_centres;           ///< pitch_roll only; empty = 0 for every site
  TimeAlignmentOptions alignment;         ///< for entries with a real sensor log
};

/// Result of aligning a real sensor log (entries with sensor_log only).
struct LogAlignment {
  double offset_s = 0.0;     ///< mocap_time = log_time + offset_s, log time = utime / 1e6
  double correlation = 0.0;  ///< normalised cross-correlation at the peak
  int frames_dropped = 0;    ///< mocap frames outside the log's time span
};

/// One take, ready for learning.
struct SequenceData {
  std::string sequence;  ///< id (unique per actor)
  std::string actor;
  std::string activity;
  std::string source;       ///< BVH path
  double frame_rate = 0.0;  ///< Hz, after resampling
  Eigen::VectorXd time;     ///< seconds since the first kept frame
  std::vector<Eigen::MatrixX3d>
      readings;  ///< per site: frames x 3 yaw/pitch/roll as the sensor reports (noisy or real)
  std::vector<Eigen::MatrixX3d> truth;  ///< per site: noise-free virtual sensor yaw/pitch/roll
  Eigen::MatrixXd x;                    ///< frames x d features
  Eigen::MatrixXd y;                    ///< frames x 35 joint angles [rad]
  BodySkeleton body;                    ///< the performer's skeleton as the body model maps it
  std::optional<LogAlignment> alignment;

  [[nodiscard]] int frames() const noexcept { return static_cast<int>(x.rows()); }
};

/// A set of takes with shared column names.
struct TrainingSet {
  FeatureRepresentation representation = FeatureRepresentation::kPitchRoll;
  std::vector<std::string> sites;          ///< site names in feature order
  std::vector<std::string> feature_names;  ///< e.g. "left_wrist.pitch"
  std::vector<std::string> target_names;   ///< the body model's dof names
  std::vector<SequenceData> sequences;

  [[nodiscard]] int total_frames() const noexcept;
  /// All sequences' rows stacked (in sequence order).
  [[nodiscard]] Eigen::MatrixXd stacked_x() const;
  [[nodiscard]] Eigen::MatrixXd stacked_y() const;
  /// Per stacked row: the sequence index.
  [[nodiscard]] std::vector<int> row_sequence() const;
};

/// Builds one take from an already loaded motion (raw, as read from the file) and its body model.
/// `first_frame`/`last_frame` select file frames before clean-up (last -1 = to the end). `log`, when
/// given, supplies real readings (see file comment). Throws InvalidArgument (e.g. a site with no
/// joint, too few frames left, a log with a missing site) naming the source.
[[nodiscard]] SequenceData synthesize_sequence(const Motion& motion, const BodyModel& model,
                                               const SynthesisOptions& options, const std::string& actor,
                                               const std::string& activity, const std::string& sequence,
                                               int first_frame = 0, int last_frame = -1,
                                               const io::SensorLog* log = nullptr);

/// Loads and builds one manifest entry (BVH, its body model from entry.body_model_path, optional log).
[[nodiscard]] SequenceData build_entry(const io::ManifestEntry& entry, const SynthesisOptions& options);

/// Progress callback: (entries done, entries total, entry just built).
using BuildProgress = std::function<void(int, int, const io::ManifestEntry&)>;

/// Builds every entry (body models loaded once per path, on the calling thread), the takes on up to
/// `threads` threads (0: all cores). The set is the same for any thread count: sequences in manifest
/// order, noise seeded per sequence. Throws the error of the first entry in manifest order that fails,
/// naming it; validate the manifest first (load_manifest) to catch file problems up front. `progress`
/// may be called from worker threads, but one call at a time, with `done` counting up in completion
/// order (the entry passed is the one just built, not necessarily the done-th of the manifest).
[[nodiscard]] TrainingSet build_training_set(const std::vector<io::ManifestEntry>& entries,
                                             const SynthesisOptions& options,
                                             const BuildProgress& progress = {}, unsigned threads = 1);

/// The raw sensor log of a take (readings at the take's frame times, utime = start_utime + t*1e6),
/// with a comment naming the source. For posesynth --sensor-log and the demo log.
[[nodiscard]] io::SensorLog sequence_sensor_log(const SequenceData& data,
                                                const std::vector<std::string>& sites,
                                                std::int64_t start_utime = 0);

/// The tabular CSV (io/csv_table.hpp format: sequence, activity, x:<feature>..., y:<dof>...),
/// written atomically.
void write_training_csv(const std::string& path, const TrainingSet& set);

/// Seed of a sequence's noise: mixes the run seed with the actor/sequence id (FNV-1a).
[[nodiscard]] std::uint64_t sequence_seed(std::uint64_t seed, const std::string& actor,
                                          const std::string& sequence);

}  // namespace imupose::dataset
