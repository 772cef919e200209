// poseserver's configuration: one YAML file read with OpenCV's FileStorage.
//
// Every validation error is an imupose::FormatError whose message starts with "<file>: <key>:" (key as
// a path, e.g. "sensors[2].site"), says what was found and what was expected. Relative paths (model,
// replay logs, calibration file) are resolved against the config file's folder. The reference of every
// key is docs/poseserver.md.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sensors/source_spec.hpp"
#include "server/realtime.hpp"

namespace imupose::server {

enum class TriggerMode { kRate, kMaster };

struct OutputConfig {
  TriggerMode trigger = TriggerMode::kRate;
  double rate_hz = 100.0;
  std::string master_site;  ///< kMaster: the site whose samples trigger frames
  bool variance = true;     ///< compute the predictive variance per frame (pose_t.variance)
  /// pose_t.variance per joint (num_variance = num_joints) when the model has per-joint factors; false:
  /// the one shared variance of models without them.
  bool joint_variance = true;
  /// STATUS_LOW_CONFIDENCE when the frame's RMS per-joint sigma (rad) exceeds this; unset: the model's
  /// default (per-joint variance only); 0: never.
  std::optional<double> low_confidence_sigma;
};

struct LcmConfig {
  std::string url = "udpm://239.255.76.67:7667?ttl=0";
  std::string pose_channel = "IMUPOSE_POSE";
  std::string sensor_channel = "IMUPOSE_SENSORS";  ///< sensor_frame_t; empty: not published
  std::string status_channel = "IMUPOSE_STATUS";
  std::string skeleton_channel = "IMUPOSE_SKELETON";
  std::string calibrate_channel = "IMUPOSE_CALIBRATE";  ///< commands in; empty: not subscribed
};

struct TimeoutConfig {
  std::int64_t degraded_us = 50000;         ///< site older than this: frame flagged degraded
  std::int64_t hold_us = 500000;            ///< older than this: value no longer used (no pose)
  std::int64_t reconnect_min_us = 100000;   ///< first retry after a loss
  std::int64_t reconnect_max_us = 5000000;  ///< backoff doubles up to this
};

struct CalibrationConfig {
  bool on_start = false;
  double duration_s = 3.0;
  std::string file;  ///< offsets persisted here (loaded at start if present); empty: not persisted
  /// Per site: the orientation the sensor should report in the reference pose [yaw, pitch, roll] rad
  /// (yaw is ignored: heading depends on where the wearer faces). Missing sites: zero.
  std::map<std::string, std::vector<double>> reference_ypr;
};

/// Linux PM QoS: while poseserver runs it holds a request on /dev/cpu_dma_latency that caps how long a
/// CPU may take to leave an idle state. Idle exit is most of a packet's wake-up time on many machines
/// (deep C-states; VMs that halt their vCPUs), at the price of power: the CPUs idle in shallower states.
struct LatencyConfig {
  int cpu_dma_latency_us = -1;  ///< -1: no request (the default); 0..2000000: the cap in µs
};

struct ServerConfig {
  std::string path;                ///< the config file itself
  std::string model_path;          ///< resolved
  std::vector<std::string> sites;  ///< body sites in model input order
  /// The sensor inputs, in config order; their factories come with ServerOptions (server.hpp).
  std::vector<sensors::SourceSpec> sensors;
  OutputConfig output;
  LcmConfig lcm;
  TimeoutConfig timeouts;
  CalibrationConfig calibration;
  LatencyConfig latency;
  RealtimeConfig realtime;  ///< scheduling policy and locked memory after start-up
  std::string log_level = "info";
  /// on_replay_end: exit (true) stops the daemon once every input has ended (replays without loop);
  /// keep_running keeps publishing status (and nothing else) until stopped.
  bool exit_when_replays_end = true;

  /// Index of a site name, -1 when unknown.
  [[nodiscard]] int site_index(const std::string& name) const;
};

/// Reads and validates (structure, ranges, cross references: every sensor site is a configured site,
/// every configured site is served by exactly one sensor, the master site exists). Does not open the
/// model or any device. Throws FormatError.
ServerConfig load_server_config(const std::string& path);
/// Same from YAML text (path used for messages and for resolving relative paths).
ServerConfig parse_server_config(const std::string& yaml, const std::string& path);

/// `p` resolved against the folder of `config_path` unless absolute or empty.
std::string resolve_relative(const std::string& config_path, const std::string& p);

}  // namespace imupose::server
