// poseserver latency: last byte of an RVC packet written to a pty -> the daemon loop has read, parsed,
// assembled, estimated (features -> SVM -> window -> GP blend + variance) and `publish` returned
// (memq:// LCM). Four sensors on four ptys, frames triggered by the master site's packet (written
// last), a real model file built through the library API: 6 activities x M = 500, 35 joints, gravity
// features (d = 12), or the shipped demo model (models/demo/demo.imp). Per-iteration times are collected and
// p50/p99 reported as counters; the allocation counter checks that the steady-state per-frame path allocates
// nothing.
//
// Three numbers per model, all per frame:
//   p50_us/p99_us         last byte written to the master's pty -> publish returned (end to end);
//   daemon_p50/p99_us     the daemon's own part: read() returned the master's packet -> publish returned
//                         (what pose_t.latency_us carries);
//   BM_PtyTransportFloor  the same ptys and packets read by a bare poll()+read() loop: the kernel's pty
//                         delivery (flip-buffer work item + wake-up), which no daemon can go below.
// The *_cpu_latency_0 variants (and the floor with cpu_latency:0) hold a PM QoS request of 0 µs
// (latency.cpu_dma_latency_us): the wake-up then skips the idle-state exit, which on VMs that halt idle
// vCPUs is most of the floor. The floor with period_us:2500 is paced like the *_400Hz variants.
//
// The *_100Hz variants (scripts/bench-latency-load runs them beside CPU-bound neighbours) split the
// device from the daemon, as in operation: the daemon runs its real loop (Server::run) on a thread of its
// own, and *_realtime gives it `realtime: { policy: fifo, priority: 20, lock_memory: 1, huge_pages: 1 }`,
// which the daemon applies to that loop thread (and its memory) itself. The benchmark thread is the device:
// it writes the four packets every 10 ms (absolute deadlines) at SCHED_FIFO priority kDevicePriority when
// permitted, in both variants, because a real sensor's bytes enter the kernel from the USB host controller's
// interrupt, which no user-space load delays. From there on the path is the product's: on a pty the
// kernel hands the bytes to the reader through the tty flip-buffer work item (a time-sharing kworker,
// as for a USB-serial adapter), on a FIFO (*_fifo) the writer wakes the reader directly (as hidraw does
// for the HID sensors). Per frame and stage (daemon clock, µs): deliver = written -> the daemon's read()
// returned, estimate = read -> estimator returned, publish = estimator -> publish returned; e2e is
// their sum. device_fifo / daemon_fifo say whether the two threads really ran SCHED_FIFO.
#include <benchmark/benchmark.h>
#include <lcm/lcm-cpp.hpp>

#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <new>
#include <thread>

#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "server/cpu_latency.hpp"
#include "server/model_loader.hpp"
#include "server/server.hpp"
#include "support/e2e_util.hpp"
#include "support/test_model.hpp"

namespace {
std::atomic<long> g_allocs{0};
}  // namespace

// Counting replacement of the global allocation functions (malloc-backed on both sides; GCC cannot see
// that the replaced new and delete pair up).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop

namespace {

using namespace imupose;

enum class Transport { kPty, kFifo };

/// A sensor behind a named pipe: the daemon's rvc_tty input reads the FIFO; the write end is held
/// open read-write, so the daemon never sees end of stream, and written non-blocking.
class FifoSensor {
 public:
  explicit FifoSensor(std::string path) : path_(std::move(path)) {
    ::unlink(path_.c_str());
    if (::mkfifo(path_.c_str(), 0600) != 0) throw std::runtime_error("mkfifo " + path_ + " failed");
    fd_ = ::open(path_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) throw std::runtime_error("open " + path_ + " failed");
  }
  ~FifoSensor() {
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  FifoSensor(const FifoSensor&) = delete;
  FifoSensor& operator=(const FifoSensor&) = delete;
  void send(std::uint8_t index, const Eigen::Vector3d& ypr) {
    const auto p = encode_rvc(make_rvc_packet(index, ypr));
    (void)::write(fd_, p.data(), p.size());  // a full pipe drops, like a UART overrun
  }

 private:
  std::string path_;
  int fd_ = -1;
};

struct Rig {
  std::string dir;
  std::vector<std::unique_ptr<e2e::FakeRvcSensor>> sensors;
  std::shared_ptr<lcm::LCM> lcm;
  std::unique_ptr<server::Server> server;
  std::vector<Eigen::MatrixX3d> tracks;
  long received = 0;
  void on_pose(const lcm::ReceiveBuffer*, const std::string&) { ++received; }

  std::vector<std::unique_ptr<FifoSensor>> fifos;  // transport kFifo: these instead of `sensors`
  void send(int s, std::uint8_t index, const Eigen::Vector3d& ypr) {
    if (fifos.empty())
      sensors[static_cast<std::size_t>(s)]->send(index, ypr);
    else
      fifos[static_cast<std::size_t>(s)]->send(index, ypr);
  }

  bool realtime = false;
  /// open: the sources are opened here (run_once() callers); else Server::run() opens them on its thread.
  Rig(int activities, int m, bool variance_on, int cpu_latency_us, bool realtime_on = false,
      Transport transport = Transport::kPty, bool open = true,
      std::function<void(const server::FrameTiming&)> on_frame = {})
      : realtime(realtime_on) {
    dir = "/tmp/imupose_bench_server_" + std::to_string(getpid()) + "_" + std::to_string(activities) + "_" +
          std::to_string(m) + "/";
    (void)system(("mkdir -p " + dir).c_str());
    const std::vector<std::string> sites = {"left_wrist", "right_wrist", "left_shin", "right_shin"};
    tracks = e2e::synthetic_tracks(4000);
    e2e::write_bench_model(dir + "model.imp", activities, m, tracks,
                           std::string(IMUPOSE_SOURCE_DIR) + "/models/demo/demo.imp");
    std::ofstream c(dir + "server.yaml");
    c << "model: model.imp\nsites: [left_wrist, right_wrist, left_shin, right_shin]\nsensors:\n";
    for (int s = 0; s < 4; ++s) {
      const std::string path = dir + "imu" + std::to_string(s);
      if (transport == Transport::kFifo) {
        fifos.push_back(std::make_unique<FifoSensor>(path));
      } else {
        sensors.push_back(std::make_unique<e2e::FakeRvcSensor>(path));
      }
      c << "  - { type: rvc_tty, site: " << sites[static_cast<std::size_t>(s)] << ", path: " << path
        << " }\n";
    }
    c << "output: { trigger: master, master_site: right_shin, variance: " << (variance_on ? 1 : 0)
      << " }\ntimeouts: { degraded_ms: 1000, hold_ms: 5000 }\n";
    if (cpu_latency_us >= 0) c << "latency: { cpu_dma_latency_us: " << cpu_latency_us << " }\n";
    if (realtime) c << "realtime: { policy: fifo, priority: 20, lock_memory: 1, huge_pages: 1 }\n";
    c.close();
    lcm = std::make_shared<lcm::LCM>("memq://");
    lcm->subscribe("IMUPOSE_POSE", &Rig::on_pose, this);
    server::ServerOptions o;
    o.handle_signals = false;
    o.lcm = lcm;
    o.logger = std::make_shared<spdlog::logger>("bench", std::make_shared<spdlog::sinks::null_sink_mt>());
    o.loader = [](const std::string& p) { return server::load_model_estimator(p); };
    o.on_frame_published = std::move(on_frame);
    server = std::make_unique<server::Server>(dir + "server.yaml", o);
    if (open) server->open_sources();
  }
  ~Rig() {
    // The loop thread that took the real-time policy has ended; the memory lock is the process's.
    if (realtime) (void)munlockall();  // the next benchmarks run as they would without this one
    server.reset();
    sensors.clear();
    fifos.clear();
    (void)system(("rm -rf " + dir).c_str());
  }
};

// p-th percentile (0..1) of the samples (sorted in place); 0 when empty.
double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

// period_us > 0: one frame per period (the *_400Hz variants: 4 sensors x 400 Hz, the target rate),
// the loop idle in between like the daemon between packets; caches and the CPU cool down. 0: back to back.
void run(benchmark::State& state, int activities, int m, bool variance_on, int cpu_latency_us = -1,
         int period_us = 0) {
  Rig rig(activities, m, variance_on, cpu_latency_us);
  std::vector<double> lat;
  lat.reserve(1 << 20);
  std::uint8_t index = 0;
  Eigen::Index k = 0;
  std::vector<double> daemon_lat;
  daemon_lat.reserve(1 << 20);
  long allocs_steady = 0;
  long frames_steady = 0;
  auto step = [&](bool measure) {
    // Alternate the activity every 200 frames (pitch offset) so the window switches GPs.
    for (int s = 0; s < 4; ++s) {
      Eigen::Vector3d v = rig.tracks[static_cast<std::size_t>(s)].row(k % 4000).transpose();
      if ((k / 200) % 2 == 1) v.y() += 0.3;
      rig.sensors[static_cast<std::size_t>(s)]->send(index, v);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const auto before = rig.server->stats().frames_published;
    const long a0 = g_allocs.load();
    // Until the master's frame is published (the pty delivers the bytes within microseconds).
    while (rig.server->stats().frames_published == before) rig.server->run_once(5);
    const long a1 = g_allocs.load();
    const auto t1 = std::chrono::steady_clock::now();
    if (measure) {
      lat.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      daemon_lat.push_back(static_cast<double>(rig.server->stats().last_latency_us));
      allocs_steady += a1 - a0;
      ++frames_steady;
    }
    ++index;
    ++k;
  };
  for (int i = 0; i < 500; ++i) step(false);  // warm-up: first frames, status, window fill
  auto next = std::chrono::steady_clock::now();
  for (auto _ : state) {
    if (period_us > 0) {
      next += std::chrono::microseconds(period_us);
      std::this_thread::sleep_until(next);
    }
    step(true);
  }
  while (rig.lcm->handleTimeout(0) > 0) {
  }
  state.counters["p50_us"] = percentile(lat, 0.50);
  state.counters["p99_us"] = percentile(lat, 0.99);
  state.counters["max_us"] = percentile(lat, 1.0);
  state.counters["daemon_p50_us"] = percentile(daemon_lat, 0.50);
  state.counters["daemon_p99_us"] = percentile(daemon_lat, 0.99);
  state.counters["allocs_per_frame"] =
      frames_steady > 0 ? static_cast<double>(allocs_steady) / static_cast<double>(frames_steady) : 0.0;
}

// The device's scheduling priority (SCHED_FIFO, above the daemon's 20): stands for the USB host
// controller's interrupt that brings a real sensor's bytes into the kernel whatever else runs.
constexpr int kDevicePriority = 50;

/// SCHED_FIFO kDevicePriority for the calling thread while it lives (when permitted), then back.
class DevicePriority {
 public:
  DevicePriority() {
    sched_param p{};
    p.sched_priority = kDevicePriority;
    granted_ = ::sched_setscheduler(0, SCHED_FIFO, &p) == 0;
  }
  ~DevicePriority() {
    sched_param p{};
    if (granted_) (void)::sched_setscheduler(0, SCHED_OTHER, &p);
  }
  DevicePriority(const DevicePriority&) = delete;
  DevicePriority& operator=(const DevicePriority&) = delete;
  [[nodiscard]] bool granted() const noexcept { return granted_; }

 private:
  bool granted_ = false;
};

/// Per-frame stage times of the paced cases, filled by the daemon's frame observer (its loop thread)
/// and the device thread; sized once, so neither side allocates while frames flow.
struct StageLog {
  explicit StageLog(std::size_t frames)
      : written(frames), arrival(frames), estimated(frames), published(frames) {}
  std::vector<std::int64_t> written, arrival, estimated, published;
  std::atomic<std::int64_t> first_seq{-1};  ///< seq of the first measured frame; -1: warming up
  std::atomic<long> published_count{0};
  std::atomic<int> daemon_policy{-1};  ///< sched_getscheduler() of the loop thread at its first frame
  // The loop thread's page faults and involuntary context switches (getrusage(RUSAGE_THREAD)) at the
  // first and the last measured frame.
  rusage first_usage{}, last_usage{};

  void on_frame(const server::FrameTiming& t) noexcept {
    if (daemon_policy.load(std::memory_order_relaxed) < 0) daemon_policy.store(::sched_getscheduler(0));
    const std::int64_t first = first_seq.load(std::memory_order_acquire);
    if (first >= 0 && t.seq >= first && t.seq - first < static_cast<std::int64_t>(arrival.size())) {
      const auto k = static_cast<std::size_t>(t.seq - first);
      arrival[k] = t.arrival_us;
      estimated[k] = t.estimated_us;
      published[k] = t.published_us;
      if (k == 0) (void)::getrusage(RUSAGE_THREAD, &first_usage);
      if (k + 1 == arrival.size()) (void)::getrusage(RUSAGE_THREAD, &last_usage);
    }
    published_count.fetch_add(1, std::memory_order_release);
  }
};

/// p50/p99 (µs) of b - a over the frames, as counters `<name>_p50_us` / `<name>_p99_us`.
void stage_counters(benchmark::State& state, const std::string& name, const std::vector<std::int64_t>& a,
                    const std::vector<std::int64_t>& b) {
  std::vector<double> d(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) d[k] = static_cast<double>(b[k] - a[k]);
  state.counters[name + "_p50_us"] = percentile(d, 0.50);
  state.counters[name + "_p99_us"] = percentile(d, 0.99);
  if (name == "e2e") {  // the headline numbers keep their names (scripts/bench-latency-load)
    state.counters["p50_us"] = state.counters[name + "_p50_us"];
    state.counters["p99_us"] = state.counters[name + "_p99_us"];
    state.counters["max_us"] = percentile(d, 1.0);
  }
}

// 4 sensors x 100 Hz with the daemon on its own thread and the benchmark thread as the device (see the
// head of this file). Warm-up frames go in lock-step (each waits for its pose), so that frame k of the
// measured ones is pose seq first_seq + k; a lost frame is reported (lost_frames) rather than mismatched.
void run_device_paced(benchmark::State& state, int activities, int m, bool realtime, Transport transport,
                      bool variance_on = true) {
  const auto frames = static_cast<std::size_t>(state.max_iterations);
  StageLog log(frames);
  Rig rig(activities, m, variance_on, -1, realtime, transport, false,
          [&log](const server::FrameTiming& t) { log.on_frame(t); });
  std::thread daemon([&rig] { (void)rig.server->run(); });
  const sensors::Clock& clock = sensors::SystemClock::instance();
  std::uint8_t index = 0;
  Eigen::Index k = 0;
  auto send_frame = [&] {
    for (int s = 0; s < 4; ++s) {  // the master site (right_shin) last
      Eigen::Vector3d v = rig.tracks[static_cast<std::size_t>(s)].row(k % 4000).transpose();
      if ((k / 200) % 2 == 1) v.y() += 0.3;  // alternate the activity every 200 frames
      rig.send(s, index, v);
    }
    ++index;
    ++k;
  };
  DevicePriority device;
  // Warm-up in lock-step: until 300 frames in a row were published (sources open, status sent, window full).
  for (int in_row = 0; in_row < 300;) {
    const long before = log.published_count.load(std::memory_order_acquire);
    send_frame();
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
    while (log.published_count.load(std::memory_order_acquire) == before &&
           std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    in_row = log.published_count.load(std::memory_order_acquire) == before ? 0 : in_row + 1;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  log.first_seq.store(log.published_count.load(), std::memory_order_release);  // seq counts from 0
  std::size_t f = 0;
  auto next = std::chrono::steady_clock::now();
  for (auto _ : state) {
    next += std::chrono::milliseconds(10);
    std::this_thread::sleep_until(next);
    send_frame();
    log.written[f++] = clock.now_us();
  }
  const long expected = log.first_seq.load() + static_cast<long>(frames);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (log.published_count.load() < expected && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  rig.server->request_stop();
  daemon.join();
  state.counters["lost_frames"] = static_cast<double>(expected - log.published_count.load());
  state.counters["device_fifo"] = device.granted() ? 1 : 0;
  state.counters["daemon_fifo"] = log.daemon_policy.load() == SCHED_FIFO ? 1 : 0;
  state.counters["daemon_page_faults"] =
      static_cast<double>(log.last_usage.ru_minflt + log.last_usage.ru_majflt - log.first_usage.ru_minflt -
                          log.first_usage.ru_majflt);
  state.counters["daemon_preemptions"] =
      static_cast<double>(log.last_usage.ru_nivcsw - log.first_usage.ru_nivcsw);
  if (log.published_count.load() != expected) {
    state.SkipWithError("frames were lost: the stage times cannot be matched to their packets");
    return;
  }
  stage_counters(state, "e2e", log.written, log.published);
  stage_counters(state, "deliver", log.written, log.arrival);
  stage_counters(state, "estimate", log.arrival, log.estimated);
  stage_counters(state, "publish", log.estimated, log.published);
  stage_counters(state, "daemon", log.arrival, log.published);
}

void BM_PacketToPublish_demo_model_variance(benchmark::State& s) {
  run(s, 0, 0, true);
}
void BM_PacketToPublish_demo_model_variance_cpu_latency_0(benchmark::State& s) {
  run(s, 0, 0, true, 0);
}
void BM_PacketToPublish_demo_model_variance_400Hz(benchmark::State& s) {
  run(s, 0, 0, true, -1, 2500);
}
void BM_PacketToPublish_demo_model_variance_400Hz_cpu_latency_0(benchmark::State& s) {
  run(s, 0, 0, true, 0, 2500);
}
void BM_PacketToPublish_6x500_variance_400Hz(benchmark::State& s) {
  run(s, 6, 500, true, -1, 2500);
}
void BM_PacketToPublish_6x500_variance_400Hz_cpu_latency_0(benchmark::State& s) {
  run(s, 6, 500, true, 0, 2500);
}
void BM_PacketToPublish_6x500_mean_only_400Hz_cpu_latency_0(benchmark::State& s) {
  run(s, 6, 500, false, 0, 2500);
}
void BM_PacketToPublish_demo_model_variance_100Hz(benchmark::State& s) {
  run_device_paced(s, 0, 0, false, Transport::kPty);
}
void BM_PacketToPublish_demo_model_variance_100Hz_realtime(benchmark::State& s) {
  run_device_paced(s, 0, 0, true, Transport::kPty);
}
void BM_PacketToPublish_6x500_variance_100Hz(benchmark::State& s) {
  run_device_paced(s, 6, 500, false, Transport::kPty);
}
void BM_PacketToPublish_6x500_variance_100Hz_realtime(benchmark::State& s) {
  run_device_paced(s, 6, 500, true, Transport::kPty);
}
void BM_PacketToPublish_demo_model_variance_100Hz_fifo(benchmark::State& s) {
  run_device_paced(s, 0, 0, false, Transport::kFifo);
}
void BM_PacketToPublish_demo_model_variance_100Hz_fifo_realtime(benchmark::State& s) {
  run_device_paced(s, 0, 0, true, Transport::kFifo);
}
void BM_PacketToPublish_6x500_variance_100Hz_fifo(benchmark::State& s) {
  run_device_paced(s, 6, 500, false, Transport::kFifo);
}
void BM_PacketToPublish_6x500_variance_100Hz_fifo_realtime(benchmark::State& s) {
  run_device_paced(s, 6, 500, true, Transport::kFifo);
}
void BM_PacketToPublish_6x500_mean_only_100Hz_fifo_realtime(benchmark::State& s) {
  run_device_paced(s, 6, 500, true, Transport::kFifo, false);
}
void BM_PacketToPublish_6x500_variance(benchmark::State& s) {
  run(s, 6, 500, true);
}
void BM_PacketToPublish_6x500_mean_only(benchmark::State& s) {
  run(s, 6, 500, false);
}
void BM_PacketToPublish_2x150_variance(benchmark::State& s) {
  run(s, 2, 150, true);
}
// With the daemon's PM QoS request (latency.cpu_dma_latency_us: 0; needs write access to
// /dev/cpu_dma_latency, else the daemon logs it and the run equals the one above).
void BM_PacketToPublish_6x500_variance_cpu_latency_0(benchmark::State& s) {
  run(s, 6, 500, true, 0);
}
void BM_PacketToPublish_6x500_mean_only_cpu_latency_0(benchmark::State& s) {
  run(s, 6, 500, false, 0);
}

// The transport floor: four ptys, the same four packets per frame written the same way, read by a bare
// poll()+read() loop over the four slave ends (non-blocking, raw) until the master's 19 bytes are in.
// No parsing, estimation or publishing: the time is the kernel's pty delivery alone.
// range(0) >= 0: hold a PM QoS request of that many µs meanwhile (as latency.cpu_dma_latency_us does).
// range(1) > 0: one frame per that many µs (2500: paced as the *_400Hz variants), else back to back.
void BM_PtyTransportFloor(benchmark::State& state) {
  server::CpuLatencyRequest qos;
  std::string qos_error;
  if (state.range(0) >= 0 &&
      !qos.acquire("/dev/cpu_dma_latency", static_cast<int>(state.range(0)), qos_error)) {
    state.SkipWithError(("no PM QoS request: " + qos_error).c_str());
    return;
  }
  const std::string dir = "/tmp/imupose_bench_floor_" + std::to_string(getpid()) + "/";
  (void)system(("mkdir -p " + dir).c_str());
  std::vector<std::unique_ptr<e2e::FakeRvcSensor>> sensors;
  std::vector<pollfd> fds;
  for (int s = 0; s < 4; ++s) {
    sensors.push_back(std::make_unique<e2e::FakeRvcSensor>(dir + "imu" + std::to_string(s)));
    const int fd = ::open(sensors.back()->link().c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) {
      state.SkipWithError("cannot open the pty");
      return;
    }
    fds.push_back({fd, POLLIN, 0});
  }
  std::vector<double> lat;
  lat.reserve(1 << 20);
  std::uint8_t index = 0;
  std::uint8_t buf[4096];
  auto step = [&](bool measure) {
    for (auto& s : sensors) s->send(index, Eigen::Vector3d(0.1, 0.2, 0.3));
    const auto t0 = std::chrono::steady_clock::now();
    std::size_t master_bytes = 0;
    while (master_bytes < 19) {
      if (::poll(fds.data(), fds.size(), 5) <= 0) continue;
      for (std::size_t s = 0; s < fds.size(); ++s) {
        if ((fds[s].revents & POLLIN) == 0) continue;
        const ssize_t n = ::read(fds[s].fd, buf, sizeof buf);
        if (n > 0 && s == 3) master_bytes += static_cast<std::size_t>(n);
      }
    }
    if (measure)
      lat.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    ++index;
  };
  for (int i = 0; i < 500; ++i) step(false);
  auto next = std::chrono::steady_clock::now();
  for (auto _ : state) {
    if (state.range(1) > 0) {
      next += std::chrono::microseconds(state.range(1));
      std::this_thread::sleep_until(next);
    }
    step(true);
  }
  for (auto& f : fds) ::close(f.fd);
  sensors.clear();
  (void)system(("rm -rf " + dir).c_str());
  state.counters["p50_us"] = percentile(lat, 0.50);
  state.counters["p99_us"] = percentile(lat, 0.99);
  state.counters["max_us"] = percentile(lat, 1.0);
}

}  // namespace

BENCHMARK(BM_PacketToPublish_demo_model_variance)->Iterations(4000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_demo_model_variance_cpu_latency_0)
    ->Iterations(4000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_demo_model_variance_400Hz)->Iterations(4000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_demo_model_variance_400Hz_cpu_latency_0)
    ->Iterations(4000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_6x500_variance_400Hz)->Iterations(4000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_6x500_variance_400Hz_cpu_latency_0)
    ->Iterations(4000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_6x500_mean_only_400Hz_cpu_latency_0)
    ->Iterations(4000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_demo_model_variance_100Hz)->Iterations(1500)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_demo_model_variance_100Hz_realtime)
    ->Iterations(1500)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_6x500_variance_100Hz)->Iterations(1500)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_6x500_variance_100Hz_realtime)->Iterations(1500)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_demo_model_variance_100Hz_fifo)->Iterations(1500)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_demo_model_variance_100Hz_fifo_realtime)
    ->Iterations(1500)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_6x500_variance_100Hz_fifo)->Iterations(1500)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_6x500_variance_100Hz_fifo_realtime)
    ->Iterations(1500)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_6x500_mean_only_100Hz_fifo_realtime)
    ->Iterations(1500)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_6x500_variance)->Iterations(4000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_6x500_mean_only)->Iterations(4000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_2x150_variance)->Iterations(4000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_6x500_variance_cpu_latency_0)->Iterations(4000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_6x500_mean_only_cpu_latency_0)->Iterations(4000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PtyTransportFloor)
    ->ArgNames({"cpu_latency", "period_us"})
    ->Args({-1, 0})
    ->Args({0, 0})
    ->Args({0, 2500})
    ->Iterations(4000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
