// bench-libs: imupose::server util
// poseserver latency: last byte of an RVC packet written to a pty -> the daemon loop has read, parsed,
// assembled, estimated (features -> SVM -> window -> GP blend + variance) and `publish` returned
// (memq:// LCM). Four sensors on four ptys, frames triggered by the master site's packet (written
// last), a real model file built through the library API: 6 activities x M = 500, 35 joints, gravity
// features (d = 12). Per-iteration times are collected and p50/p99 reported as counters; the
// allocation counter checks that the steady-state per-frame path allocates nothing.
#include <benchmark/benchmark.h>
#include <lcm/lcm-cpp.hpp>

#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <new>

#include "../e2e/e2e_util.hpp"
#include "../e2e/test_model.hpp"
#include "server/model_loader.hpp"
#include "server/server.hpp"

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

  Rig(int activities, int m, bool variance_on) {
    dir = "/tmp/imupose_bench_server_" + std::to_string(getpid()) + "_" + std::to_string(activities) + "_" +
          std::to_string(m) + "/";
    (void)system(("mkdir -p " + dir).c_str());
    const std::vector<std::string> sites = {"left_wrist", "right_wrist", "left_shin", "right_shin"};
    const int n = 4000;
    for (int s = 0; s < 4; ++s) {
      Eigen::MatrixX3d y(n, 3);
      for (int k = 0; k < n; ++k)
        y.row(k) << 0.3 * std::sin(0.01 * k + s), 0.6 * std::sin(0.05 * k + 0.7 * s),
            0.4 * std::cos(0.03 * k - s);
      tracks.push_back(y);
    }
    e2e::TestModelSpec spec;
    spec.sites = sites;
    spec.activities = activities;
    spec.frames_per_activity = m;
    save_model(e2e::make_test_model(tracks, spec), dir + "model.imp");
    std::ofstream c(dir + "server.yaml");
    c << "model: model.imp\nsites: [left_wrist, right_wrist, left_shin, right_shin]\nsensors:\n";
    for (int s = 0; s < 4; ++s) {
      sensors.push_back(std::make_unique<e2e::FakeRvcSensor>(dir + "imu" + std::to_string(s)));
      c << "  - { type: rvc_tty, site: " << sites[static_cast<std::size_t>(s)]
        << ", path: " << sensors.back()->link() << " }\n";
    }
    c << "output: { trigger: master, master_site: right_shin, variance: " << (variance_on ? 1 : 0)
      << " }\ntimeouts: { degraded_ms: 1000, hold_ms: 5000 }\n";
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
    server.reset();
    sensors.clear();
    (void)system(("rm -rf " + dir).c_str());
  }
};

void run(benchmark::State& state, int activities, int m, bool variance_on) {
  Rig rig(activities, m, variance_on);
  std::vector<double> lat;
  lat.reserve(1 << 20);
  std::uint8_t index = 0;
  Eigen::Index k = 0;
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
      allocs_steady += a1 - a0;
      ++frames_steady;
    }
    ++index;
    ++k;
  };
  for (int i = 0; i < 500; ++i) step(false);  // warm-up: first frames, status, window fill
  for (auto _ : state) step(true);
  while (rig.lcm->handleTimeout(0) > 0) {
  }
  std::sort(lat.begin(), lat.end());
  auto pct = [&](double p) {
    return lat.empty() ? 0.0 : lat[static_cast<std::size_t>(p * static_cast<double>(lat.size() - 1))];
  };
  state.counters["p50_us"] = pct(0.50);
  state.counters["p99_us"] = pct(0.99);
  state.counters["max_us"] = lat.empty() ? 0.0 : lat.back();
  state.counters["daemon_last_latency_us"] = static_cast<double>(rig.server->stats().last_latency_us);
  state.counters["allocs_per_frame"] =
      frames_steady > 0 ? static_cast<double>(allocs_steady) / static_cast<double>(frames_steady) : 0.0;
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

}  // namespace

BENCHMARK(BM_PacketToPublish_6x500_variance)->Iterations(4000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_6x500_mean_only)->Iterations(4000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PacketToPublish_2x150_variance)->Iterations(4000)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
