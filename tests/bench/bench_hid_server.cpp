// poseserver latency with the HID input: one four-site body-hub report (docs/hid-hub-report.md) per
// frame through the fake hidapi (tests/fakes: in-memory, so there is no kernel transport to time) →
// HidSource → frame on the master site → estimator (features, SVM, window, GP blend + variance) →
// pose_t published on memq://. The same real model files as bench_server: 6 activities × M = 500
// built through the library API, or the shipped demo model. Counters per frame, as in bench_server:
//   p50_us/p99_us         report queued at the fake device → publish returned;
//   daemon_p50/p99_us     the daemon's own part, read → publish (what pose_t.latency_us carries).
// Paced at 400 frames/s (the loop idles 2.5 ms between frames, as the *_400Hz server benchmarks);
// range(0) = 1 holds the daemon's PM QoS request of 0 µs (latency.cpu_dma_latency_us: 0).
#include <benchmark/benchmark.h>
#include <lcm/lcm-cpp.hpp>

#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <unistd.h>

#include "fakes/fake_hidapi.hpp"
#include "imupose/core/angles.hpp"
#include "imupose/sensors/hub_report.hpp"
#include "sensors/hid/hid_source_factory.hpp"
#include "server/model_loader.hpp"
#include "server/server.hpp"
#include "support/test_model.hpp"

namespace {

using namespace imupose;

double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

// activities == 0: the shipped demo model.
void run(benchmark::State& state, int activities) {
  fake_hid::reset();
  const std::string dir = "/tmp/imupose_bench_hid_server_" + std::to_string(getpid()) + "/";
  std::filesystem::create_directories(dir);
  const std::vector<Eigen::MatrixX3d> tracks = e2e::synthetic_tracks(4000);
  e2e::write_bench_model(dir + "model.imp", activities, 500, tracks,
                         std::string(IMUPOSE_SOURCE_DIR) + "/models/demo/demo.imp");
  fake_hid::FakeDevice hub;
  hub.path = "/dev/hidraw0";
  hub.vendor_id = 0x1209;
  hub.product_id = 3;
  hub.serial_number = L"HUB1";
  hub.report_descriptor = hub_report_descriptor(4);
  fake_hid::add_device(hub);
  {
    std::ofstream c(dir + "server.yaml");
    c << "model: model.imp\nsites: [left_wrist, right_wrist, left_shin, right_shin]\nsensors:\n"
      << "  - { type: hid, kind: hub, sites: [left_wrist, right_wrist, left_shin, right_shin], vid: 0x1209 "
         "}\n"
      << "output: { trigger: master, master_site: right_shin, variance: 1 }\n"
      << "timeouts: { degraded_ms: 1000, hold_ms: 5000 }\n";
    if (state.range(0) == 1) c << "latency: { cpu_dma_latency_us: 0 }\n";
  }
  auto lcm = std::make_shared<lcm::LCM>("memq://");
  server::ServerOptions o;
  o.handle_signals = false;
  o.lcm = lcm;
  o.logger = std::make_shared<spdlog::logger>("bench", std::make_shared<spdlog::sinks::null_sink_mt>());
  o.loader = [](const std::string& p) { return server::load_model_estimator(p); };
  o.source_factories.merge(sensors::hid::hid_source_factories());
  auto srv = std::make_unique<server::Server>(dir + "server.yaml", o);
  srv->open_sources();

  std::vector<double> lat;
  std::vector<double> daemon_lat;
  lat.reserve(1 << 16);
  daemon_lat.reserve(1 << 16);
  Eigen::Index k = 0;
  auto step = [&](bool measure) {
    HubReport r;
    r.site_count = 4;
    r.sequence = static_cast<std::uint16_t>(k);
    for (std::size_t s = 0; s < 4; ++s) {
      Eigen::Vector3d v = tracks[s].row(k % 4000).transpose();
      if ((k / 200) % 2 == 1) v.y() += 0.3;  // alternate the activity, as bench_server does
      const Eigen::Quaterniond q = ypr_to_quaternion(v(0), v(1), v(2));
      r.sites[s].set_quaternion(q.w(), q.x(), q.y(), q.z());
      r.sites[s].timestamp_us = static_cast<std::uint32_t>(2500 * k);
      r.sites[s].status = hub::kSitePresent | hub::kSiteFresh;
    }
    const std::vector<std::uint8_t> report = encode_hub_report(r);
    const auto before = srv->stats().frames_published;
    const auto t0 = std::chrono::steady_clock::now();
    fake_hid::queue_input(hub.path, report);
    while (srv->stats().frames_published == before) srv->run_once(0);
    const auto t1 = std::chrono::steady_clock::now();
    if (measure) {
      lat.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      daemon_lat.push_back(static_cast<double>(srv->stats().last_latency_us));
    }
    while (lcm->handleTimeout(0) > 0) {
    }
    ++k;
  };
  for (int i = 0; i < 500; ++i) step(false);
  auto next = std::chrono::steady_clock::now();
  for (auto _ : state) {
    next += std::chrono::microseconds(2500);
    std::this_thread::sleep_until(next);
    step(true);
  }
  srv.reset();
  std::filesystem::remove_all(dir);
  state.counters["p50_us"] = percentile(lat, 0.50);
  state.counters["p99_us"] = percentile(lat, 0.99);
  state.counters["daemon_p50_us"] = percentile(daemon_lat, 0.50);
  state.counters["daemon_p99_us"] = percentile(daemon_lat, 0.99);
}

void BM_HubReportToPublish_demo_model_400Hz(benchmark::State& s) {
  run(s, 0);
}
void BM_HubReportToPublish_6x500_400Hz(benchmark::State& s) {
  run(s, 6);
}

}  // namespace

BENCHMARK(BM_HubReportToPublish_demo_model_400Hz)
    ->ArgName("cpu_latency_0")
    ->Arg(0)
    ->Arg(1)
    ->Iterations(4000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HubReportToPublish_6x500_400Hz)
    ->ArgName("cpu_latency_0")
    ->Arg(0)
    ->Arg(1)
    ->Iterations(4000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
