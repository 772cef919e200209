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
// The *_100Hz variants are paced at 4 x 100 Hz (the sensors' rate) for scripts/bench-latency-load, which
// runs them beside CPU-bound neighbours; *_realtime adds `realtime: { policy: fifo, priority: 20,
// lock_memory: 1 }` (the daemon then moves this thread to SCHED_FIFO; the rig moves it back after).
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
#include <new>
#include <thread>

#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <sys/mman.h>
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

struct Rig {
  std::string dir;
  std::vector<std::unique_ptr<e2e::FakeRvcSensor>> sensors;
  std::shared_ptr<lcm::LCM> lcm;
  std::unique_ptr<server::Server> server;
  std::vector<Eigen::MatrixX3d> tracks;
  long received = 0;
  void on_pose(const lcm::ReceiveBuffer*, const std::string&) { ++received; }

  bool realtime = false;
  Rig(int activities, int m, bool variance_on, int cpu_latency_us, bool realtime_on = false)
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
      sensors.push_back(std::make_unique<e2e::FakeRvcSensor>(dir + "imu" + std::to_string(s)));
      c << "  - { type: rvc_tty, site: " << sites[static_cast<std::size_t>(s)]
        << ", path: " << sensors.back()->link() << " }\n";
    }
    c << "output: { trigger: master, master_site: right_shin, variance: " << (variance_on ? 1 : 0)
      << " }\ntimeouts: { degraded_ms: 1000, hold_ms: 5000 }\n";
    if (cpu_latency_us >= 0) c << "latency: { cpu_dma_latency_us: " << cpu_latency_us << " }\n";
    if (realtime) c << "realtime: { policy: fifo, priority: 20, lock_memory: 1 }\n";
    c.close();
    lcm = std::make_shared<lcm::LCM>("memq://");
    lcm->subscribe("IMUPOSE_POSE", &Rig::on_pose, this);
    server::ServerOptions o;
    o.handle_signals = false;
    o.lcm = lcm;
    o.logger = std::make_shared<spdlog::logger>("bench", std::make_shared<spdlog::sinks::null_sink_mt>());
    o.loader = [](const std::string& p) { return server::load_model_estimator(p); };
    server = std::make_unique<server::Server>(dir + "server.yaml", o);
    server->open_sources();
  }
  ~Rig() {
    if (realtime) {  // the next benchmarks run as they would without this one
      sched_param normal{};
      (void)sched_setscheduler(0, SCHED_OTHER, &normal);
      (void)munlockall();
    }
    server.reset();
    sensors.clear();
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
         int period_us = 0, bool realtime = false) {
  Rig rig(activities, m, variance_on, cpu_latency_us, realtime);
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
  run(s, 0, 0, true, -1, 10000);
}
void BM_PacketToPublish_demo_model_variance_100Hz_realtime(benchmark::State& s) {
  run(s, 0, 0, true, -1, 10000, true);
}
void BM_PacketToPublish_6x500_variance_100Hz(benchmark::State& s) {
  run(s, 6, 500, true, -1, 10000);
}
void BM_PacketToPublish_6x500_variance_100Hz_realtime(benchmark::State& s) {
  run(s, 6, 500, true, -1, 10000, true);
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
