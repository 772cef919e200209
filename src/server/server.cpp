#include "server/server.hpp"

#include <poll.h>
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <unistd.h>
#include <lcm/lcm-cpp.hpp>

#include "imupose/calibrate_t.hpp"
#include "imupose/pose_t.hpp"
#include "imupose/sensor_frame_t.hpp"
#include "imupose/skeleton_t.hpp"
#include "imupose/status_t.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "imupose/core/error.hpp"
#include "server/calibration.hpp"
#include "server/cpu_latency.hpp"
#include "server/frame_assembler.hpp"

namespace imupose::server {

using sensors::SensorSource;
using sensors::SourceCounters;
using sensors::SourceState;

namespace {

constexpr std::uint64_t kReqStop = 1;
constexpr std::uint64_t kReqReload = 2;
constexpr std::uint64_t kReqCalibrate = 4;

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

/// Checks the model against the config (site count, input dimension, site names if the model has them).
void check_model_against_config(const ModelInfo& m, const ServerConfig& c) {
  const int per_site = features_per_site(m.representation);
  const int expected = static_cast<int>(c.sites.size()) * per_site;
  if (m.input_dim != expected)
    throw FormatError(c.path + ": sites: " + std::to_string(c.sites.size()) + " sites give " +
                      std::to_string(expected) + " features (" +
                      std::string(representation_name(m.representation)) + "), but the model " +
                      c.model_path + " expects " + std::to_string(m.input_dim));
  if (!m.site_names.empty() && m.site_names != c.sites) {
    std::string ms;
    for (const auto& s : m.site_names) ms += (ms.empty() ? "" : ", ") + s;
    throw FormatError(c.path + ": sites: must list the model's sites in its order: [" + ms + "] (model " +
                      c.model_path + ")");
  }
  if (m.joint_names.empty()) throw FormatError(c.model_path + ": the model has no joints");
  if (m.roll_centres.size() != 0 && m.roll_centres.size() != static_cast<Eigen::Index>(c.sites.size()))
    throw FormatError(c.model_path + ": roll centres for " + std::to_string(m.roll_centres.size()) +
                      " sites, config has " + std::to_string(c.sites.size()));
}

Eigen::Matrix3Xd reference_matrix(const ServerConfig& c) {
  Eigen::Matrix3Xd ref = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(c.sites.size()));
  for (const auto& kv : c.calibration.reference_ypr) {
    const int i = c.site_index(kv.first);
    if (i >= 0) ref.col(i) = Eigen::Vector3d(kv.second[0], kv.second[1], kv.second[2]);
  }
  return ref;
}

struct SourceSlot {
  std::unique_ptr<SensorSource> source;
  std::string name;
  std::vector<int> sites;
  std::int64_t next_retry = 0;
  std::int64_t backoff = 0;
  bool failing_logged = false;  // the current outage has been logged
  bool ever_open = false;
  bool closed_logged = false;  // final counters logged (shutdown/reload)
  std::uint64_t packets_at_status = 0;
  double rate_hz = 0.0;
};

}  // namespace

/// Everything that a reload replaces, built completely before it takes over.
struct Runtime {
  ServerConfig cfg;
  std::unique_ptr<FrameEstimator> est;
  std::shared_ptr<lcm::LCM> lcm;
  lcm::Subscription* calibrate_sub = nullptr;
  std::vector<SourceSlot> slots;
  FrameAssembler assembler;
  MountingCalibration calibration;
  SensorFeatures features;
  int master_site = -1;

  AssembledFrame frame;
  Eigen::Matrix3Xd corrected;
  Eigen::VectorXd x;
  PoseOutput out;
  imupose::pose_t pose;
  imupose::sensor_frame_t sframe;
  std::vector<std::uint8_t> buf;
  std::vector<SiteSample> samples;
  std::vector<pollfd> fds;
  std::vector<int> fd_slot;
  std::vector<char> slot_ready;  // per slot: poll() reported its fd (or it has none): read it this round

  Runtime(ServerConfig c, std::unique_ptr<FrameEstimator> e)
      : cfg(std::move(c)),
        est(std::move(e)),
        assembler(FrameAssembler::Settings{static_cast<int>(cfg.sites.size()), cfg.timeouts.degraded_us,
                                           cfg.timeouts.hold_us}),
        calibration(reference_matrix(cfg)),
        features(est->info().representation, static_cast<int>(cfg.sites.size())) {
    const ModelInfo& m = est->info();
    if (m.roll_centres.size() != 0) features.set_roll_centres(m.roll_centres);
    if (cfg.output.trigger == TriggerMode::kMaster) master_site = cfg.site_index(cfg.output.master_site);
    const auto n = static_cast<std::size_t>(cfg.sites.size());
    frame = assembler.make_frame();
    corrected = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(n));
    x = Eigen::VectorXd::Zero(features.dimension());
    out = est->make_output();
    pose.num_joints = static_cast<std::int32_t>(m.joint_names.size());
    pose.joint_angles.assign(m.joint_names.size(), 0.0);
    // Not computed (output.variance: false): an empty array, so nobody mistakes 0 for a variance.
    pose.num_variance = cfg.output.variance ? static_cast<std::int32_t>(out.variance.size()) : 0;
    pose.variance.assign(static_cast<std::size_t>(pose.num_variance), 0.0);
    pose.num_activities = static_cast<std::int32_t>(m.activity_names.size());
    pose.activity_weights.assign(m.activity_names.size(), 0.0);
    sframe.num_sites = static_cast<std::int32_t>(n);
    sframe.site_names = cfg.sites;
    sframe.yaw.assign(n, 0.0);
    sframe.pitch.assign(n, 0.0);
    sframe.roll.assign(n, 0.0);
    sframe.sample_utime.assign(n, 0);
    sframe.age_us.assign(n, 0);
    buf.resize(static_cast<std::size_t>(std::max(pose.getEncodedSize(), sframe.getEncodedSize())) + 256);
    samples.reserve(4096);
  }
  ~Runtime() {
    // A shared (injected) LCM instance outlives us: do not leave a handler pointing at a dead runtime.
    if (lcm && calibrate_sub != nullptr) lcm->unsubscribe(calibrate_sub);
  }
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;
};

struct Server::Impl {
  ServerOptions opt;
  std::shared_ptr<spdlog::logger> log;
  std::string config_path;
  std::unique_ptr<Runtime> rt;
  ServerStats stats;
  int sig_fd = -1;
  int event_fd = -1;
  std::atomic<std::uint64_t> requests{0};
  std::atomic<double> requested_cal_s{0.0};
  bool stop = false;
  std::int64_t start_time = 0;
  std::int64_t next_status = 0;
  std::int64_t next_frame = 0;  // rate mode
  std::int64_t period_us = 10000;
  std::int64_t seq = 0;
  std::uint32_t last_degraded = 0;
  bool last_unusable = false;
  std::uint64_t frames_at_status = 0;
  double frame_rate = 0.0;
  CpuLatencyRequest cpu_latency;  // latency.cpu_dma_latency_us, held while the daemon runs

  Impl(const std::string& path, ServerOptions o) : opt(std::move(o)), config_path(path) {
    if (!opt.loader) throw InvalidArgument("Server: no estimator loader");
    log = opt.logger ? opt.logger : default_logger();
    rt = build(path);
    if (opt.handle_signals) {
      sigset_t set;
      sigemptyset(&set);
      for (int s : {SIGINT, SIGTERM, SIGHUP, SIGUSR1}) sigaddset(&set, s);
      sig_fd = signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC);
      if (sig_fd < 0) throw DeviceError(std::string("signalfd: ") + std::strerror(errno));
    }
    event_fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (event_fd < 0) throw DeviceError(std::string("eventfd: ") + std::strerror(errno));
    start_time = opt.clock->now_us();
  }

  ~Impl() {
    if (rt) close_all(*rt, "shutdown");
    if (sig_fd >= 0) ::close(sig_fd);
    if (event_fd >= 0) ::close(event_fd);
  }

  std::unique_ptr<Runtime> build(const std::string& path) {
    ServerConfig cfg = load_server_config(path);
    if (!opt.lcm_url_override.empty()) cfg.lcm.url = opt.lcm_url_override;
    std::unique_ptr<FrameEstimator> est = opt.loader(cfg.model_path);
    if (!est) throw FormatError(cfg.model_path + ": the model could not be loaded");
    check_model_against_config(est->info(), cfg);
    est->set_compute_variance(cfg.output.variance);
    auto r = std::make_unique<Runtime>(std::move(cfg), std::move(est));
    for (const auto& s : r->cfg.sensors) {
      SourceSlot slot;
      slot.source = sensors::make_source(s, opt.source_factories, *opt.clock);
      slot.name = slot.source->name();
      slot.sites = s.site_indices;
      r->slots.push_back(std::move(slot));
    }
    if (!r->cfg.calibration.file.empty() && ::access(r->cfg.calibration.file.c_str(), R_OK) == 0) {
      r->calibration.load(r->cfg.calibration.file, r->cfg.sites);  // a corrupt file is a config error
    }
    r->lcm = opt.lcm ? opt.lcm : std::make_shared<lcm::LCM>(r->cfg.lcm.url);
    if (!r->lcm->good())
      throw DeviceError(r->cfg.path + ": lcm.url: cannot create LCM instance for '" + r->cfg.lcm.url + "'");
    if (!r->cfg.lcm.calibrate_channel.empty())
      r->calibrate_sub = r->lcm->subscribe(r->cfg.lcm.calibrate_channel, &Impl::on_calibrate, this);
    r->fds.reserve(r->slots.size() + 4);
    r->fd_slot.reserve(r->slots.size() + 4);
    r->slot_ready.assign(r->slots.size(), 0);
    return r;
  }

  void on_calibrate(const lcm::ReceiveBuffer*, const std::string&, const imupose::calibrate_t* msg) {
    start_calibration(msg->duration_s, "lcm");
  }

  void start_calibration(double duration_s, const char* why) {
    const double d = duration_s > 0 ? duration_s : rt->cfg.calibration.duration_s;
    rt->calibration.start(opt.clock->now_us(), static_cast<std::int64_t>(std::llround(d * 1e6)));
    log->info("calibration_start trigger={} duration_s={:.2f} hold the reference pose", why, d);
  }

  void log_config(const Runtime& r) {
    const ModelInfo& m = r.est->info();
    log->info(
        "config_loaded path={} model={} model_id=\"{}\" sites={} sensors={} joints={} activities={} "
        "representation={} "
        "trigger={} rate_hz={:.1f} lcm_url={}",
        r.cfg.path, r.cfg.model_path, m.id, r.cfg.sites.size(), r.slots.size(), m.joint_names.size(),
        m.activity_names.size(), representation_name(m.representation),
        r.cfg.output.trigger == TriggerMode::kRate ? "rate" : "master", r.cfg.output.rate_hz, r.cfg.lcm.url);
    if (r.calibration.calibrated()) log->info("calibration_loaded file={}", r.cfg.calibration.file);
  }

  // Holds, changes or withdraws the PM QoS request of latency.cpu_dma_latency_us (start and reload). A
  // failure (no permission: see deploy/99-imupose.rules) is logged and the daemon runs without it.
  void apply_cpu_latency(const Runtime& r) {
    const int want = r.cfg.latency.cpu_dma_latency_us;
    if (want == cpu_latency.value_us()) return;  // value_us() is -1 unless a request is held
    if (want < 0) {
      cpu_latency.release();
      log->info("cpu_latency_released");
      return;
    }
    std::string error;
    if (cpu_latency.acquire(opt.cpu_latency_path, want, error))
      log->info("cpu_latency_request max_us={} path={}", want, opt.cpu_latency_path);
    else
      log->warn("cpu_latency_request_failed max_us={} path={} error=\"{}\" running_without=1", want,
                opt.cpu_latency_path, error);
  }

  void open_all(Runtime& r) {
    apply_cpu_latency(r);
    const std::int64_t now = opt.clock->now_us();
    for (auto& s : r.slots) try_open(r, s, now);
    period_us = std::max<std::int64_t>(1, std::llround(1e6 / r.cfg.output.rate_hz));
    next_frame = now + period_us;
    next_status = now;  // skeleton + status right at start
    if (r.cfg.calibration.on_start) start_calibration(0.0, "start-up");
  }

  void try_open(Runtime& r, SourceSlot& s, std::int64_t now) {
    try {
      s.source->open();
      if (s.ever_open || s.failing_logged) {
        log->info("sensor_connected sensor={} after_outage=1", s.name);
      } else {
        log->info("sensor_open sensor={}", s.name);
      }
      s.ever_open = true;
      s.failing_logged = false;
      s.backoff = 0;
    } catch (const Error& e) {
      if (!s.failing_logged) {
        log->warn("sensor_unavailable sensor={} reason=\"{}\" retry=backoff", s.name, e.what());
        s.failing_logged = true;
      }
      s.backoff = s.backoff == 0 ? r.cfg.timeouts.reconnect_min_us
                                 : std::min(2 * s.backoff, r.cfg.timeouts.reconnect_max_us);
      s.next_retry = now + s.backoff;
    }
  }

  void close_all(Runtime& r, const char* why) {
    for (auto& s : r.slots) {
      if (s.source->state() == SourceState::kClosed && s.closed_logged) continue;
      s.closed_logged = true;
      const SourceCounters c = s.source->counters();
      log->info(
          "sensor_close sensor={} reason={} bytes={} packets={} corrupt={} skipped_bytes={} read_errors={} "
          "reconnects={}",
          s.name, why, c.bytes, c.packets, c.corrupt_packets, c.skipped_bytes, c.read_errors, c.reconnects);
      s.source->close();
    }
  }

  void publish_raw(Runtime& r, const std::string& channel, int len) {
    if (len > 0) r.lcm->publish(channel, r.buf.data(), static_cast<unsigned>(len));
  }

  template <typename Msg>
  void publish_msg(Runtime& r, const std::string& channel, const Msg& m) {
    if (channel.empty()) return;
    const int need = m.getEncodedSize();
    if (need > static_cast<int>(r.buf.size()))
      r.buf.resize(static_cast<std::size_t>(need));  // 1 Hz messages only
    const int len = m.encode(r.buf.data(), 0, need);
    publish_raw(r, channel, len);
  }

  void produce_frame(Runtime& r, std::int64_t frame_time) noexcept {
    const bool usable = r.assembler.assemble(frame_time, r.frame);
    const std::int64_t now = opt.clock->now_us();
    if (r.calibration.active()) {
      if (r.calibration.add(now, r.frame.ypr, r.frame.degraded_mask)) finish_calibration(r);
    }
    if (r.frame.degraded_mask != last_degraded) {
      for (int s = 0; s < r.assembler.sites(); ++s) {
        const std::uint32_t bit = 1u << s;
        if ((r.frame.degraded_mask & bit) != (last_degraded & bit))
          log->warn("site_{} site={} age_us={}", (r.frame.degraded_mask & bit) ? "degraded" : "recovered",
                    r.cfg.sites[static_cast<std::size_t>(s)], r.frame.age_us[static_cast<std::size_t>(s)]);
      }
      last_degraded = r.frame.degraded_mask;
    }
    if (!usable) {
      ++stats.frames_unusable;
      if (!last_unusable)
        log->warn("frames_suspended reason=site_missing_beyond_hold missing_mask={:#x}",
                  r.frame.missing_mask);
      last_unusable = true;
      return;
    }
    if (last_unusable) {
      log->info("frames_resumed");
      r.est->reset();  // the activity window must not mix frames from before a gap
      last_unusable = false;
    }
    r.calibration.apply(r.frame.ypr, r.corrected);
    r.features.compute(r.corrected, r.x);
    if (!r.est->update(r.x, r.out)) {
      ++stats.estimator_failures;
      return;
    }
    auto& p = r.pose;
    p.utime = r.frame.newest_utime;
    p.seq = seq;
    for (Eigen::Index i = 0; i < r.out.mean.size() && i < p.num_joints; ++i)
      p.joint_angles[static_cast<std::size_t>(i)] = r.out.mean(i);
    for (Eigen::Index i = 0; i < r.out.variance.size() && i < p.num_variance; ++i)
      p.variance[static_cast<std::size_t>(i)] = r.out.variance(i);
    for (Eigen::Index i = 0; i < r.out.activity_weights.size() && i < p.num_activities; ++i)
      p.activity_weights[static_cast<std::size_t>(i)] = r.out.activity_weights(i);
    p.frame_class = static_cast<std::int16_t>(r.out.frame_class);
    p.window_class = static_cast<std::int16_t>(r.out.window_class);
    p.degraded_sites = static_cast<std::int32_t>(r.frame.degraded_mask);
    p.status = 0;
    if (r.frame.degraded_mask != 0) p.status |= imupose::pose_t::STATUS_DEGRADED;
    if (r.calibration.active()) p.status |= imupose::pose_t::STATUS_CALIBRATING;
    if (!r.calibration.calibrated()) p.status |= imupose::pose_t::STATUS_UNCALIBRATED;
    if (r.frame.held_mask != 0) p.status |= imupose::pose_t::STATUS_HELD;
    if (!r.cfg.lcm.sensor_channel.empty()) {
      auto& f = r.sframe;
      f.utime = r.frame.newest_utime;
      f.seq = seq;
      for (std::size_t s = 0; s < static_cast<std::size_t>(f.num_sites); ++s) {
        f.yaw[s] = r.frame.ypr(0, static_cast<Eigen::Index>(s));
        f.pitch[s] = r.frame.ypr(1, static_cast<Eigen::Index>(s));
        f.roll[s] = r.frame.ypr(2, static_cast<Eigen::Index>(s));
        f.sample_utime[s] = r.frame.sample_utime[s];
        f.age_us[s] = r.frame.age_us[s];
      }
      f.degraded_sites = static_cast<std::int32_t>(r.frame.degraded_mask);
      const int len = f.encode(r.buf.data(), 0, static_cast<int>(r.buf.size()));
      publish_raw(r, r.cfg.lcm.sensor_channel, len);
    }
    const std::int64_t latency = opt.clock->now_us() - r.frame.newest_arrival;
    p.latency_us = static_cast<std::int32_t>(std::clamp<std::int64_t>(latency, 0, INT32_MAX));
    const int len = p.encode(r.buf.data(), 0, static_cast<int>(r.buf.size()));
    publish_raw(r, r.cfg.lcm.pose_channel, len);
    stats.last_latency_us = opt.clock->now_us() - r.frame.newest_arrival;
    ++seq;
    ++stats.frames_published;
    if (r.frame.degraded_mask != 0) ++stats.frames_degraded;
  }

  void finish_calibration(Runtime& r) noexcept {
    if (!r.calibration.last_error().empty()) {
      log->error("calibration_failed reason=\"{}\" offsets=unchanged", r.calibration.last_error());
      return;
    }
    ++stats.calibrations;
    for (int s = 0; s < r.calibration.sites(); ++s) {
      const Eigen::Quaterniond& q = r.calibration.offset(s);
      const double angle_deg = 2.0 * std::acos(std::min(1.0, std::abs(q.w()))) * 180.0 / EIGEN_PI;
      log->info("calibration_offset site={} samples={} w={:.6f} x={:.6f} y={:.6f} z={:.6f} angle_deg={:.2f}",
                r.cfg.sites[static_cast<std::size_t>(s)],
                r.calibration.sample_counts()[static_cast<std::size_t>(s)], q.w(), q.x(), q.y(), q.z(),
                angle_deg);
    }
    if (!r.cfg.calibration.file.empty()) {
      try {
        r.calibration.save(r.cfg.calibration.file, r.cfg.sites);
        log->info("calibration_saved file={}", r.cfg.calibration.file);
      } catch (const std::exception& e) {
        log->error("calibration_save_failed file={} reason=\"{}\"", r.cfg.calibration.file, e.what());
      }
    }
  }

  void publish_status(Runtime& r, std::int64_t now) {
    const ModelInfo& m = r.est->info();
    imupose::skeleton_t sk;
    sk.utime = now;
    sk.model_id = m.id;
    sk.num_joints = static_cast<std::int32_t>(m.joint_names.size());
    sk.joint_names = m.joint_names;
    sk.joint_units.assign(m.joint_names.size(), "rad");
    sk.num_activities = static_cast<std::int32_t>(m.activity_names.size());
    sk.activity_names = m.activity_names;
    sk.num_sites = static_cast<std::int32_t>(r.cfg.sites.size());
    sk.site_names = r.cfg.sites;
    sk.representation = std::string(representation_name(m.representation));
    publish_msg(r, r.cfg.lcm.skeleton_channel, sk);

    imupose::status_t st;
    st.utime = now;
    st.uptime_s = static_cast<double>(now - start_time) * 1e-6;
    st.model_id = m.id;
    st.config_path = r.cfg.path;
    st.num_sensors = static_cast<std::int32_t>(r.slots.size());
    const double dt = 1.0;  // status period
    for (auto& s : r.slots) {
      const SourceCounters c = s.source->counters();
      st.sensor_names.push_back(s.name);
      std::string sites;
      for (int i : s.sites) sites += (sites.empty() ? "" : ",") + r.cfg.sites[static_cast<std::size_t>(i)];
      st.site_names.push_back(sites);
      st.sensor_state.push_back(static_cast<std::int8_t>(s.source->state()));
      st.bytes.push_back(static_cast<std::int64_t>(c.bytes));
      st.packets.push_back(static_cast<std::int64_t>(c.packets));
      st.corrupt_packets.push_back(static_cast<std::int64_t>(c.corrupt_packets));
      st.skipped_bytes.push_back(static_cast<std::int64_t>(c.skipped_bytes));
      st.read_errors.push_back(static_cast<std::int64_t>(c.read_errors));
      st.reconnects.push_back(static_cast<std::int64_t>(c.reconnects));
      s.rate_hz = static_cast<double>(c.packets - std::min(c.packets, s.packets_at_status)) / dt;
      s.packets_at_status = c.packets;
      st.packet_rate_hz.push_back(s.rate_hz);
    }
    st.frames_published = static_cast<std::int64_t>(stats.frames_published);
    st.frames_degraded = static_cast<std::int64_t>(stats.frames_degraded);
    frame_rate = static_cast<double>(stats.frames_published - frames_at_status) / dt;
    frames_at_status = stats.frames_published;
    st.frame_rate_hz = frame_rate;
    st.calibrating = r.calibration.active() ? 1 : 0;
    st.calibrated = r.calibration.calibrated() ? 1 : 0;
    publish_msg(r, r.cfg.lcm.status_channel, st);
  }

  void reload() {
    log->info("reload_requested path={}", config_path);
    std::unique_ptr<Runtime> fresh;
    try {
      fresh = build(config_path);
    } catch (const std::exception& e) {
      ++stats.reload_failures;
      log->error("reload_failed reason=\"{}\" keeping=previous_config_and_model", e.what());
      return;
    }
    close_all(*rt, "reload");
    rt = std::move(fresh);
    ++stats.reloads;
    last_degraded = 0;
    last_unusable = false;
    log_config(*rt);
    open_all(*rt);
  }

  void handle_signals() {
    signalfd_siginfo si{};
    while (::read(sig_fd, &si, sizeof si) == static_cast<ssize_t>(sizeof si)) {
      switch (si.ssi_signo) {
        case SIGINT:
        case SIGTERM:
          log->info("signal_received signal={} action=shutdown",
                    si.ssi_signo == SIGINT ? "SIGINT" : "SIGTERM");
          stop = true;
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
    std::uint64_t v = 0;
    if (::read(event_fd, &v, sizeof v) < 0) v = 0;
    const std::uint64_t req = requests.exchange(0);
    if (req & kReqStop) stop = true;
    if (req & kReqReload) reload();
    if (req & kReqCalibrate) start_calibration(requested_cal_s.load(), "request");
  }

  void step(int max_wait_ms) {
    Runtime& r = *rt;
    std::int64_t now = opt.clock->now_us();
    // Wait no longer than the next frame, status, reconnect or source timeout.
    std::int64_t wait_us = static_cast<std::int64_t>(max_wait_ms) * 1000;
    if (r.cfg.output.trigger == TriggerMode::kRate)
      wait_us = std::min(wait_us, std::max<std::int64_t>(0, next_frame - now));
    wait_us = std::min(wait_us, std::max<std::int64_t>(0, next_status - now));
    r.fds.clear();
    r.fd_slot.clear();
    if (sig_fd >= 0) {
      r.fds.push_back({sig_fd, POLLIN, 0});
      r.fd_slot.push_back(-1);
    }
    r.fds.push_back({event_fd, POLLIN, 0});
    r.fd_slot.push_back(-2);
    r.fds.push_back({r.lcm->getFileno(), POLLIN, 0});
    r.fd_slot.push_back(-3);
    for (std::size_t i = 0; i < r.slots.size(); ++i) {
      auto& s = r.slots[i];
      const SourceState st = s.source->state();
      if (st == SourceState::kOpen) {
        const int fd = s.source->fd();
        if (fd >= 0) {
          r.fds.push_back({fd, POLLIN, 0});
          r.fd_slot.push_back(static_cast<int>(i));
        }
        const int t = s.source->poll_timeout_ms();
        if (t >= 0) wait_us = std::min<std::int64_t>(wait_us, static_cast<std::int64_t>(t) * 1000);
      } else {
        wait_us = std::min(wait_us, std::max<std::int64_t>(0, s.next_retry - now));
      }
    }
    const int timeout_ms = static_cast<int>((wait_us + 999) / 1000);
    const int n = ::poll(r.fds.data(), r.fds.size(), timeout_ms);
    if (n < 0 && errno != EINTR) log->error("poll_failed errno={}", errno);

    bool lcm_ready = false;
    bool sig_ready = false;
    bool req_ready = false;
    // Sources without fd (replay; HID without a hidraw node) are read every round; fd sources only
    // when poll() reported them (data, hang-up or error): at 4 sensors a frame wakes the loop up to four
    // times, and reading every fd each time would triple the read() calls for nothing.
    for (std::size_t i = 0; i < r.slots.size(); ++i) r.slot_ready[i] = r.slots[i].source->fd() < 0 ? 1 : 0;
    for (std::size_t k = 0; k < r.fds.size() && n > 0; ++k) {
      if (r.fds[k].revents == 0) continue;
      if (r.fd_slot[k] == -1) sig_ready = true;
      if (r.fd_slot[k] == -2) req_ready = true;
      if (r.fd_slot[k] == -3) lcm_ready = true;
      if (r.fd_slot[k] >= 0) r.slot_ready[static_cast<std::size_t>(r.fd_slot[k])] = 1;
    }
    // Sensors first (latency), in config order.
    for (std::size_t i = 0; i < r.slots.size(); ++i)
      if (r.slot_ready[i] != 0) read_slot(r, i);
    now = opt.clock->now_us();
    if (r.cfg.output.trigger == TriggerMode::kRate && now >= next_frame) {
      const std::int64_t behind = (now - next_frame) / period_us;
      next_frame += (behind + 1) * period_us;
      produce_frame(r, now);
    }
    // Lost sources: log once, close, and retry with backoff.
    for (auto& s : r.slots) {
      const SourceState st = s.source->state();
      if (st == SourceState::kLost) {
        if (!s.failing_logged) {
          log->warn("sensor_lost sensor={} read_errors={} retry_in_ms={}", s.name,
                    s.source->counters().read_errors, r.cfg.timeouts.reconnect_min_us / 1000);
          s.failing_logged = true;
        }
        s.source->close();
        s.backoff = r.cfg.timeouts.reconnect_min_us;
        s.next_retry = now + s.backoff;
      } else if (st == SourceState::kClosed && now >= s.next_retry) {
        try_open(r, s, now);
      }
    }
    if (now >= next_status) {
      publish_status(r, now);
      next_status = now + 1000000;
    }
    if (lcm_ready) r.lcm->handleTimeout(0);
    if (req_ready) handle_requests();
    if (sig_ready) handle_signals();
  }

  void read_slot(Runtime& r, std::size_t i) {
    auto& s = r.slots[i];
    if (s.source->state() != SourceState::kOpen) return;
    r.samples.clear();
    s.source->read_available(r.samples);
    if (r.samples.empty()) return;
    const std::int64_t arrival = opt.clock->now_us();
    for (const SiteSample& smp : r.samples) {
      r.assembler.add(smp, arrival);
      if (smp.site == r.master_site) produce_frame(r, smp.utime);
    }
  }

  void wake(std::uint64_t req) noexcept {
    requests.fetch_or(req);
    const std::uint64_t one = 1;
    if (::write(event_fd, &one, sizeof one) < 0) {
      // the counter is saturated: a wake-up is already pending
    }
  }
};

void block_server_signals() {
  sigset_t set;
  sigemptyset(&set);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGUSR1}) sigaddset(&set, s);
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
    : impl_(std::make_unique<Impl>(config_path, std::move(options))) {
  impl_->log_config(*impl_->rt);
}

Server::~Server() = default;

void Server::open_sources() {
  impl_->open_all(*impl_->rt);
}

int Server::run() {
  open_sources();
  while (!impl_->stop) impl_->step(1000);
  impl_->log->info("shutdown frames_published={} frames_degraded={} frames_unusable={}",
                   impl_->stats.frames_published, impl_->stats.frames_degraded, impl_->stats.frames_unusable);
  if (impl_->rt->calibration.active())
    impl_->log->warn("calibration_abandoned reason=shutdown offsets=unchanged");
  impl_->close_all(*impl_->rt, "shutdown");
  return 0;
}

void Server::run_once(int max_wait_ms) {
  impl_->step(max_wait_ms);
}
void Server::request_stop() noexcept {
  impl_->wake(kReqStop);
}
void Server::request_reload() noexcept {
  impl_->wake(kReqReload);
}
void Server::request_calibration(double duration_s) noexcept {
  impl_->requested_cal_s.store(duration_s);
  impl_->wake(kReqCalibrate);
}
bool Server::stopping() const noexcept {
  return impl_->stop;
}
const ServerStats& Server::stats() const noexcept {
  return impl_->stats;
}
const ServerConfig& Server::config() const noexcept {
  return impl_->rt->cfg;
}
bool Server::calibrating() const noexcept {
  return impl_->rt->calibration.active();
}

}  // namespace imupose::server
