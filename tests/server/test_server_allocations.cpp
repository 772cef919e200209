// The daemon's loop thread after start-up: frames and the once-a-second skeleton_t and status_t
// rounds make no heap allocation (a program of its own: it replaces the global operator new).
#include "support/alloc_counter.hpp"  // first: before any Eigen header

#include <gtest/gtest.h>
#include <unistd.h>
#include <lcm/lcm-cpp.hpp>

#include "imupose/pose_t.hpp"
#include "imupose/skeleton_t.hpp"
#include "imupose/status_t.hpp"

#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "sensors/clock.hpp"
#include "server/server.hpp"
#include "support/fake_estimator.hpp"
#include "support/test_model.hpp"

namespace {

using namespace imupose;
using namespace imupose::server;

/// Both sites sampled on every read, on the test's clock: a steady stream that allocates nothing
/// (the loop's sample buffer is reserved at start-up).
class SteadySource final : public sensors::SensorSource {
 public:
  explicit SteadySource(const sensors::Clock& clock) : clock_(clock) {}
  [[nodiscard]] std::string name() const override { return "steady"; }
  void open() override { state_ = sensors::SourceState::kOpen; }
  void close() noexcept override { state_ = sensors::SourceState::kClosed; }
  [[nodiscard]] sensors::SourceState state() const noexcept override { return state_; }
  [[nodiscard]] int fd() const noexcept override { return -1; }
  void read_available(std::vector<SiteSample>& out) noexcept override {
    const double t = static_cast<double>(clock_.now_us()) * 1e-6;
    out.push_back(SiteSample{0, clock_.now_us(), Eigen::Vector3d(0, 0.1 * t, 0.2)});
    out.push_back(SiteSample{1, clock_.now_us(), Eigen::Vector3d(0, -0.1, 0.3 * t)});
  }
  [[nodiscard]] sensors::SourceCounters counters() const noexcept override { return {}; }

 private:
  const sensors::Clock& clock_;
  sensors::SourceState state_ = sensors::SourceState::kClosed;
};

struct Counter {
  int poses = 0, statuses = 0, skeletons = 0;
  void on_pose(const lcm::ReceiveBuffer*, const std::string&, const imupose::pose_t*) { ++poses; }
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const imupose::status_t*) { ++statuses; }
  void on_skel(const lcm::ReceiveBuffer*, const std::string&, const imupose::skeleton_t*) { ++skeletons; }
};

TEST(ServerAllocations, FramesAndTheOncePerSecondStatusRoundsAllocateNothing) {
  const std::string dir = testing::TempDir() + "imupose_server_alloc_" + std::to_string(getpid()) + "/";
  ASSERT_EQ(std::system(("mkdir -p " + dir).c_str()), 0);
  test::write_fake_model(dir + "model.fake", 2);
  std::ofstream(dir + "server.yaml")
      << "model: model.fake\nsites: [a, b]\nsensors:\n  - { type: steady, sites: [a, b] }\n"
      << "output: { trigger: master, master_site: a }\ntimeouts: { degraded_ms: 15, hold_ms: 100 }\n";
  sensors::ManualClock clock{5'000'000'000};
  auto lcm = std::make_shared<lcm::LCM>("memq://");
  ASSERT_TRUE(lcm->good());
  Counter got;
  lcm->subscribe("IMUPOSE_POSE", &Counter::on_pose, &got);
  lcm->subscribe("IMUPOSE_STATUS", &Counter::on_status, &got);
  lcm->subscribe("IMUPOSE_SKELETON", &Counter::on_skel, &got);
  auto logger = std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>());
  ServerOptions o = test::fake_server_options(clock, logger, lcm);
  o.source_factories["steady"] = [](const sensors::SourceSpec&, const sensors::Clock& c) {
    return std::make_unique<SteadySource>(c);
  };
  Server s(dir + "server.yaml", o);
  s.open_sources();
  // 100 Hz on the manual clock; the subscribers (which decode, and so allocate) run between rounds.
  const auto run_seconds = [&](int seconds, long* allocations) {
    for (int i = 0; i < 100 * seconds; ++i) {
      clock.advance(10'000);
      if (allocations != nullptr) {
        const test::AllocationScope scope;
        s.run_once(0);
        *allocations += scope.allocations();
      } else {
        s.run_once(0);
      }
      while (lcm->handleTimeout(0) > 0) {
      }
    }
  };
  run_seconds(2, nullptr);  // start-up: the first frames and status rounds size every buffer
  const Counter before = got;
  long allocations = 0;
  run_seconds(3, &allocations);
  EXPECT_EQ(got.poses - before.poses, 300);
  EXPECT_EQ(got.statuses - before.statuses, 3);
  EXPECT_EQ(got.skeletons - before.skeletons, 3);
  EXPECT_EQ(allocations, 0);
  (void)std::system(("rm -rf " + dir).c_str());
}

}  // namespace
