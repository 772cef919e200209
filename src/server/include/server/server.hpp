// poseserver's daemon: sensor sources -> frame assembly -> mounting calibration -> features ->
// estimator -> LCM (pose_t, sensor_frame_t, skeleton_t, status_t), in one poll() loop.
//
// The loop waits on every open source's fd, the LCM fd (calibrate commands), a signalfd and an eventfd
// (stop/reload/calibrate requests from other threads or tests). Signals: SIGINT/SIGTERM stop (the
// loop wakes at once: well within 100 ms), SIGHUP reloads config and model atomically (a complete new
// runtime is built first; if anything in it is invalid the old one keeps running), SIGUSR1 starts a
// mounting calibration. The caller must block those signals in every thread before creating the
// Server (block_server_signals()), so that only the signalfd sees them.
//
// Sources that fail are closed, their frames degrade, and they are re-opened with exponential backoff
// (reconnect_min .. reconnect_max); each transition is logged once. After start-up the per-frame path
// allocates nothing of its own (buffers sized once; LCM encodes into a reserved buffer).
//
// Its parts: runtime.hpp (what a reload swaps), source_slot.hpp (a source and its reconnect backoff),
// lcm_link.hpp (messages in and out), loop_wakeup.hpp (signals and requests), poll_set.hpp (one
// round's descriptors), status_report.hpp; server.cpp is the loop that ties them.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "sensors/clock.hpp"
#include "sensors/source_factory.hpp"
#include "server/builtin_source_factories.hpp"
#include "server/config.hpp"
#include "server/frame_estimator.hpp"

namespace spdlog {
class logger;
}
namespace lcm {
class LCM;
}

namespace imupose::server {

/// One published frame's way through the daemon, in the daemon's clock (µs): the newest sample's read()
/// returned, the estimator returned, the pose's publish returned. seq is pose_t.seq.
struct FrameTiming {
  std::int64_t seq = 0;
  std::int64_t arrival_us = 0;
  std::int64_t estimated_us = 0;
  std::int64_t published_us = 0;
};

struct ServerOptions {
  const sensors::Clock* clock = &sensors::SystemClock::instance();
  EstimatorLoader loader;  ///< required
  /// The sensor input types the config may name; the executable adds the inputs it links (e.g. HID).
  sensors::SourceFactories source_factories = builtin_source_factories();
  std::shared_ptr<spdlog::logger> logger;  ///< default: stderr (journald-friendly)
  bool handle_signals = true;              ///< create a signalfd for INT/TERM/HUP/USR1
  std::string lcm_url_override;            ///< non-empty: replaces lcm.url (tests: memq://)
  std::shared_ptr<lcm::LCM> lcm;           ///< non-null: use this instance (in-process memq:// tests)
  std::string cpu_latency_path = "/dev/cpu_dma_latency";  ///< PM QoS device (tests: a plain file)
  /// Called on the loop thread after each published frame (benchmarks: per-stage latency); it runs on
  /// the real-time path, so it must neither block nor allocate. Empty: nothing is called.
  std::function<void(const FrameTiming&)> on_frame_published;
};

/// Counters of the running daemon (for tests and the status message).
struct ServerStats {
  std::uint64_t frames_published = 0;
  std::uint64_t frames_degraded = 0;
  std::uint64_t frames_unusable = 0;  ///< frames not estimated: a site missing beyond the hold time
  std::uint64_t estimator_failures = 0;
  std::uint64_t reloads = 0;
  std::uint64_t reload_failures = 0;
  std::uint64_t calibrations = 0;
  std::int64_t last_latency_us = 0;
};

/// Blocks SIGINT, SIGTERM, SIGHUP, SIGUSR1 in the calling thread (call first in main()).
void block_server_signals();

/// What --check-config does: validates the config and the model (dimensions, sites) and constructs the
/// sources with `factories` without opening any device. Throws imupose::Error naming the key or file.
ServerConfig check_server_config(const std::string& config_path, const EstimatorLoader& loader,
                                 const sensors::SourceFactories& factories);

class Server {
 public:
  /// Loads config and model, builds sources and LCM. Throws imupose::Error (config/model: FormatError).
  Server(const std::string& config_path, ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Opens the sources (failures are retried in the loop) and runs until stopped. Returns 0.
  int run();
  /// One loop iteration waiting at most max_wait_ms (tests). open_sources() must have been called.
  void run_once(int max_wait_ms);
  void open_sources();

  /// Thread-safe requests (wake the loop through an eventfd).
  void request_stop() noexcept;
  void request_reload() noexcept;
  void request_calibration(double duration_s = 0.0) noexcept;

  [[nodiscard]] bool stopping() const noexcept;
  [[nodiscard]] const ServerStats& stats() const noexcept;
  [[nodiscard]] const ServerConfig& config() const noexcept;
  [[nodiscard]] bool calibrating() const noexcept;

 private:
  class Loop;
  std::unique_ptr<Loop> loop_;
};

}  // namespace imupose::server
