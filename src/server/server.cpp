#include "server/server.hpp"

#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "imupose/core/error.hpp"
#include "server/cpu_latency.hpp"
#include "server/lcm_reach.hpp"
#include "server/log_text.hpp"
#include "server/loop_wakeup.hpp"
#include "server/realtime.hpp"
#include "server/runtime.hpp"
#include "server/status_report.hpp"

namespace imupose::server {

namespace {

std::shared_ptr<spdlog::logger> default_logger() {
  auto existing = spdlog::get("poseserver");
  if (existing) return existing;
  auto l = spdlog::stderr_color_mt("poseserver");
  // journald timestamps lines itself; on a terminal we add an ISO time. Messages are "event key=value".
  if (std::getenv("JOURNAL_STREAM") != nullptr) {
    l->set_pattern("%l %v");
  } else {
    l->set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
  }
  return l;
}

}  // namespace

/// The poll() loop: waits on the sources, LCM and the wake-up descriptors, feeds samples into frames,
/// takes frames (rate or master trigger) through calibration, features and the estimator to LCM, keeps
/// the sources connected, publishes the status, and carries out stop, reload and calibration.
class Server::Loop {
 public:
  Loop(const std::string& path, ServerOptions options) : opt_(std::move(options)), config_path_(path) {
    if (!opt_.loader) throw InvalidArgument("Server: no estimator loader");
    log_ = opt_.logger ? opt_.logger : default_logger();
    rt_ = build();
    wakeup_ = std::make_unique<LoopWakeup>(opt_.handle_signals);
    start_time_ = opt_.clock->now_us();
  }

  ~Loop() {
    if (rt_) close_all("shutdown");
  }

  Loop(const Loop&) = delete;
  Loop& operator=(const Loop&) = delete;

  void open_all() {
    apply_cpu_latency();
    // After start-up (config, model and sources built), so that only the running loop is locked in.
    if (rt_->cfg.realtime.requested()) apply_realtime(rt_->cfg.realtime, RealtimeSyscalls::system(), *log_);
    const std::int64_t now = opt_.clock->now_us();
    for (auto& s : rt_->slots) s.try_open(now, *log_);
    frame_timer_ = RateTimer(rt_->cfg.output.rate_hz, now);
    next_status_ = now;  // skeleton + status right at start
    if (rt_->cfg.calibration.on_start) start_calibration(0.0, "start-up");
  }

  void close_all(const char* why) {
    for (auto& s : rt_->slots) s.close(why, *log_);
  }

  /// One round: wait no longer than the next frame, status, reconnect or source timeout, then read the
  /// ready sources, take a due frame, keep the sources connected, publish the status, and handle
  /// commands, requests and signals.
  void step(int max_wait_ms) {
    Runtime& r = *rt_;
    std::int64_t now = opt_.clock->now_us();
    std::int64_t wait_us = static_cast<std::int64_t>(max_wait_ms) * 1000;
    if (r.cfg.output.trigger == TriggerMode::kRate) wait_us = std::min(wait_us, frame_timer_.until_next(now));
    wait_us = std::min(wait_us, std::max<std::int64_t>(0, next_status_ - now));
    PollSet& ps = r.poll_set;
    ps.clear();
    if (wakeup_->signal_fd() >= 0) ps.add(wakeup_->signal_fd(), PollTarget::kSignals);
    ps.add(wakeup_->request_fd(), PollTarget::kRequests);
    ps.add(r.lcm->fd(), PollTarget::kLcm);
    for (std::size_t i = 0; i < r.slots.size(); ++i) {
      const SourceSlot& s = r.slots[i];
      if (s.source().state() == sensors::SourceState::kOpen) {
        const int fd = s.source().fd();
        if (fd >= 0) ps.add(fd, PollTarget::kSource, i);
        const int t = s.source().poll_timeout_ms();
        if (t >= 0) wait_us = std::min<std::int64_t>(wait_us, static_cast<std::int64_t>(t) * 1000);
      } else {
        wait_us = std::min(wait_us, std::max<std::int64_t>(0, s.next_retry() - now));
      }
    }
    const int n = ps.wait(static_cast<int>((wait_us + 999) / 1000));
    if (n < 0 && errno != EINTR) log_->error("poll_failed errno={}", errno);

    bool lcm_ready = false;
    bool signals_ready = false;
    bool requests_ready = false;
    // Sources without fd (replay; HID without a hidraw node) are read every round; fd sources only
    // when poll() reported them (data, hang-up or error): at 4 sensors a frame wakes the loop up to four
    // times, and reading every fd each time would triple the read() calls for nothing.
    for (std::size_t i = 0; i < r.slots.size(); ++i) r.slot_ready[i] = r.slots[i].source().fd() < 0 ? 1 : 0;
    if (n > 0) {
      ps.for_each_ready([&](const PollSet::Ready& ready) {
        switch (ready.target) {
          case PollTarget::kSource:
            r.slot_ready[ready.slot] = 1;
            break;
          case PollTarget::kSignals:
            signals_ready = true;
            break;
          case PollTarget::kRequests:
            requests_ready = true;
            break;
          case PollTarget::kLcm:
            lcm_ready = true;
            break;
        }
      });
    }
    // Sensors first (latency), in config order.
    for (std::size_t i = 0; i < r.slots.size(); ++i)
      if (r.slot_ready[i] != 0) read_slot(r, r.slots[i]);
    note_ended_inputs(r);
    now = opt_.clock->now_us();
    if (r.cfg.output.trigger == TriggerMode::kRate && frame_timer_.due(now)) produce_frame(r, now);
    for (auto& s : r.slots) s.keep_connected(now, *log_);
    if (now >= next_status_) {
      publish_status(r, now);
      next_status_ = now + StatusReport::kPeriodUs;
    } else if (status_.sites_changed(r, now)) {
      r.lcm->publish_status(status_.compose(r, stats_, now, start_time_));
      next_status_ = now + StatusReport::kPeriodUs;
    }
    if (lcm_ready) r.lcm->handle_pending();
    if (requests_ready) handle_requests();
    if (signals_ready) handle_signals();
  }

  void log_config() {
    const Runtime& r = *rt_;
    const ModelInfo& m = r.est->info();
    log_->info(
        "config_loaded path={} model={} model_id=\"{}\" sites={} sensors={} joints={} activities={} "
        "representation={} "
        "trigger={} rate_hz={:.1f} lcm_url={}",
        r.cfg.path, r.cfg.model_path, m.id, r.cfg.sites.size(), r.slots.size(), m.joint_names.size(),
        m.activity_names.size(), representation_name(m.representation),
        r.cfg.output.trigger == TriggerMode::kRate ? "rate" : "master", r.cfg.output.rate_hz, r.cfg.lcm.url);
    if (const std::string reach = lcm_reach_warning(r.cfg.lcm.url); !reach.empty())
      log_->warn("poses_leave_host reason=\"{}\"", reach);
    if (r.calibration.calibrated()) log_->info("calibration_loaded file={}", r.cfg.calibration.file);
  }

  int run() {
    open_all();
    while (!stop_) step(1000);
    log_->info("shutdown frames_published={} frames_degraded={} frames_unusable={}", stats_.frames_published,
               stats_.frames_degraded, stats_.frames_unusable);
    if (rt_->calibration.active()) log_->warn("calibration_abandoned reason=shutdown offsets=unchanged");
    close_all("shutdown");
    return 0;
  }

  [[nodiscard]] LoopWakeup& wakeup() noexcept { return *wakeup_; }
  [[nodiscard]] bool stopping() const noexcept { return stop_; }
  [[nodiscard]] const ServerStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const Runtime& runtime() const noexcept { return *rt_; }

 private:
  std::unique_ptr<Runtime> build() {
    return build_runtime(config_path_, opt_,
                         [this](double duration_s) { start_calibration(duration_s, "lcm"); });
  }

  void start_calibration(double duration_s, const char* why) {
    const double d = duration_s > 0 ? duration_s : rt_->cfg.calibration.duration_s;
    rt_->calibration.start(opt_.clock->now_us(), static_cast<std::int64_t>(std::llround(d * 1e6)));
    log_->info("calibration_start trigger={} duration_s={:.2f} hold the reference pose", why, d);
  }

  // Holds, changes or withdraws the PM QoS request of latency.cpu_dma_latency_us (start and reload). A
  // failure (no permission: see deploy/99-imupose.rules) is logged and the daemon runs without it.
  void apply_cpu_latency() {
    const int want = rt_->cfg.latency.cpu_dma_latency_us;
    if (want == cpu_latency_.value_us()) return;  // value_us() is -1 unless a request is held
    if (want < 0) {
      cpu_latency_.release();
      log_->info("cpu_latency_released");
      return;
    }
    std::string error;
    if (cpu_latency_.acquire(opt_.cpu_latency_path, want, error))
      log_->info("cpu_latency_request max_us={} path={}", want, opt_.cpu_latency_path);
    else
      log_->warn("cpu_latency_request_failed max_us={} path={} error=\"{}\" running_without=1", want,
                 opt_.cpu_latency_path, error);
  }

  /// Logs each input that has ended (`replay_finished`, once) and, when every input has, stops the
  /// loop (on_replay_end: exit) or says that it keeps running: a replay without loop that ended would
  /// otherwise leave a daemon that publishes nothing and logs nothing, forever.
  void note_ended_inputs(Runtime& r) {
    if (inputs_ended_) return;
    bool all = !r.slots.empty();
    for (auto& s : r.slots) {
      const bool ended = s.note_finished(*log_);
      all = all && ended;
    }
    if (!all) return;
    inputs_ended_ = true;
    if (r.cfg.exit_when_replays_end) {
      log_->info("inputs_ended action=shutdown frames_published={}", stats_.frames_published);
      stop_ = true;
    } else {
      log_->info("inputs_ended action=keep_running (on_replay_end: keep_running)");
    }
  }

  void read_slot(Runtime& r, SourceSlot& s) noexcept {
    if (s.source().state() != sensors::SourceState::kOpen) return;
    r.samples.clear();
    s.source().read_available(r.samples);
    if (r.samples.empty()) return;
    const std::int64_t arrival = opt_.clock->now_us();
    for (const SiteSample& smp : r.samples) {
      r.assembler.add(smp, arrival);
      if (smp.site == r.master_site) produce_frame(r, smp.utime);
    }
  }

  /// The per-frame path: assemble, calibrate, features, estimate, publish. noexcept, allocation-free.
  void produce_frame(Runtime& r, std::int64_t frame_time) noexcept {
    const bool usable = r.assembler.assemble(frame_time, r.frame);
    const std::int64_t now = opt_.clock->now_us();
    if (r.calibration.active()) {
      if (r.calibration.add(now, r.frame.ypr, r.frame.degraded_mask)) finish_calibration(r);
    }
    log_degraded_changes(r);
    if (!usable) {
      ++stats_.frames_unusable;
      if (!last_unusable_)
        log_->warn("frames_suspended reason=site_missing_beyond_hold missing_mask={:#x}",
                   r.frame.missing_mask);
      last_unusable_ = true;
      return;
    }
    if (last_unusable_) {
      log_->info("frames_resumed");
      r.est->reset();  // the activity window must not mix frames from before a gap
      last_unusable_ = false;
    }
    r.calibration.apply(r.frame.ypr, r.corrected);
    r.features.compute(r.corrected, r.x);
    if (!r.est->update(r.x, r.out)) {
      ++stats_.estimator_failures;
      return;
    }
    const std::int64_t estimated = opt_.clock->now_us();
    std::int32_t status = 0;
    if (r.frame.degraded_mask != 0) status |= imupose::pose_t::STATUS_DEGRADED;
    if (r.calibration.active()) status |= imupose::pose_t::STATUS_CALIBRATING;
    if (!r.calibration.calibrated()) status |= imupose::pose_t::STATUS_UNCALIBRATED;
    if (r.frame.held_mask != 0) status |= imupose::pose_t::STATUS_HELD;
    if (r.low_confidence_sigma > 0.0 && r.out.uncertainty > r.low_confidence_sigma)
      status |= imupose::pose_t::STATUS_LOW_CONFIDENCE;
    r.lcm->publish_sensor_frame(r.frame, seq_);
    r.lcm->publish_pose(r.frame, r.out, seq_, status, opt_.clock->now_us() - r.frame.newest_arrival);
    const std::int64_t published = opt_.clock->now_us();
    stats_.last_latency_us = published - r.frame.newest_arrival;
    if (opt_.on_frame_published)
      opt_.on_frame_published({seq_, r.frame.newest_arrival, estimated, published});
    ++seq_;
    ++stats_.frames_published;
    if (r.frame.degraded_mask != 0) ++stats_.frames_degraded;
  }

  void log_degraded_changes(const Runtime& r) noexcept {
    if (r.frame.degraded_mask == last_degraded_) return;
    for (int s = 0; s < r.assembler.sites(); ++s) {
      const std::uint32_t bit = 1u << s;
      if ((r.frame.degraded_mask & bit) != (last_degraded_ & bit))
        log_->warn("site_{} site={} age_us={}", (r.frame.degraded_mask & bit) ? "degraded" : "recovered",
                   r.cfg.sites[static_cast<std::size_t>(s)], r.frame.age_us[static_cast<std::size_t>(s)]);
    }
    last_degraded_ = r.frame.degraded_mask;
  }

  void finish_calibration(Runtime& r) noexcept {
    if (!r.calibration.last_error().empty()) {
      log_->error("calibration_failed reason=\"{}\" offsets=unchanged", one_line(r.calibration.last_error()));
      return;
    }
    ++stats_.calibrations;
    for (int s = 0; s < r.calibration.sites(); ++s) {
      const Eigen::Quaterniond& q = r.calibration.offset(s);
      const double angle_deg = 2.0 * std::acos(std::min(1.0, std::abs(q.w()))) * 180.0 / EIGEN_PI;
      log_->info("calibration_offset site={} samples={} w={:.6f} x={:.6f} y={:.6f} z={:.6f} angle_deg={:.2f}",
                 r.cfg.sites[static_cast<std::size_t>(s)],
                 r.calibration.sample_counts()[static_cast<std::size_t>(s)], q.w(), q.x(), q.y(), q.z(),
                 angle_deg);
    }
    if (!r.cfg.calibration.file.empty()) {
      try {
        r.calibration.save(r.cfg.calibration.file, r.cfg.sites);
        log_->info("calibration_saved file={}", r.cfg.calibration.file);
      } catch (const std::exception& e) {
        log_->error("calibration_save_failed file={} reason=\"{}\"", r.cfg.calibration.file,
                    one_line(e.what()));
      }
    }
  }

  void publish_status(Runtime& r, std::int64_t now) {
    r.lcm->publish_skeleton(now);
    r.lcm->publish_status(status_.compose(r, stats_, now, start_time_));
  }

  /// SIGHUP or request_reload(): a complete new runtime takes over, or the old one keeps running.
  void reload() {
    log_->info("reload_requested path={}", config_path_);
    std::unique_ptr<Runtime> fresh;
    try {
      fresh = build();
    } catch (const std::exception& e) {
      ++stats_.reload_failures;
      log_->error("reload_failed reason=\"{}\" keeping=previous_config_and_model", one_line(e.what()));
      return;
    }
    close_all("reload");
    rt_ = std::move(fresh);
    inputs_ended_ = false;
    ++stats_.reloads;
    last_degraded_ = 0;
    last_unusable_ = false;
    log_config();
    open_all();
    // The new model's names and body before any of its poses (the status round follows next).
    rt_->lcm->publish_skeleton(opt_.clock->now_us());
  }

  void handle_signals() {
    while (const int signo = wakeup_->next_signal()) {
      switch (signo) {
        case SIGINT:
        case SIGTERM:
          log_->info("signal_received signal={} action=shutdown", signo == SIGINT ? "SIGINT" : "SIGTERM");
          stop_ = true;
          break;
        case SIGHUP:
          reload();
          break;
        case SIGUSR1:
          start_calibration(0.0, "SIGUSR1");
          break;
        default:
          break;
      }
    }
  }

  void handle_requests() {
    const LoopRequests req = wakeup_->take_requests();
    if (req.stop) stop_ = true;
    if (req.reload) reload();
    if (req.calibrate) start_calibration(req.calibration_s, "request");
  }

  ServerOptions opt_;
  std::shared_ptr<spdlog::logger> log_;
  std::string config_path_;
  std::unique_ptr<Runtime> rt_;
  std::unique_ptr<LoopWakeup> wakeup_;
  ServerStats stats_;
  StatusReport status_;
  CpuLatencyRequest cpu_latency_;    // latency.cpu_dma_latency_us, held while the daemon runs
  RateTimer frame_timer_{100.0, 0};  // trigger: rate; restarted by open_all()
  bool stop_ = false;
  std::int64_t start_time_ = 0;
  std::int64_t next_status_ = 0;
  std::int64_t seq_ = 0;
  std::uint32_t last_degraded_ = 0;
  bool last_unusable_ = false;
  bool inputs_ended_ = false;  // every input has ended (logged once per runtime)
};

void block_server_signals() {
  const sigset_t set = server_signal_set();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

ServerConfig check_server_config(const std::string& config_path, const EstimatorLoader& loader,
                                 const sensors::SourceFactories& factories) {
  ServerConfig cfg = load_server_config(config_path);
  if (!loader) throw InvalidArgument("check_server_config: no estimator loader");
  std::unique_ptr<FrameEstimator> est = loader(cfg.model_path);
  if (!est) throw FormatError(cfg.model_path + ": the model could not be loaded");
  check_model_against_config(est->info(), cfg);
  for (const auto& spec : cfg.sensors)
    (void)sensors::make_source(spec, factories, sensors::SystemClock::instance());
  if (!cfg.calibration.file.empty() && ::access(cfg.calibration.file.c_str(), R_OK) == 0) {
    MountingCalibration cal(reference_matrix(cfg));
    cal.load(cfg.calibration.file, cfg.sites);
  }
  return cfg;
}

Server::Server(const std::string& config_path, ServerOptions options)
    : loop_(std::make_unique<Loop>(config_path, std::move(options))) {
  loop_->log_config();
}

Server::~Server() = default;

void Server::open_sources() {
  loop_->open_all();
}
int Server::run() {
  return loop_->run();
}
void Server::run_once(int max_wait_ms) {
  loop_->step(max_wait_ms);
}
void Server::request_stop() noexcept {
  loop_->wakeup().request_stop();
}
void Server::request_reload() noexcept {
  loop_->wakeup().request_reload();
}
void Server::request_calibration(double duration_s) noexcept {
  loop_->wakeup().request_calibration(duration_s);
}
bool Server::stopping() const noexcept {
  return loop_->stopping();
}
const ServerStats& Server::stats() const noexcept {
  return loop_->stats();
}
const ServerConfig& Server::config() const noexcept {
  return loop_->runtime().cfg;
}
bool Server::calibrating() const noexcept {
  return loop_->runtime().calibration.active();
}

}  // namespace imupose::server
