// The daemon in-process: replay input → frames → fake estimator → pose_t/sensor_frame_t/status_t on a
// memq:// LCM instance, reload with a corrupt model, calibration requests, stop. No timed tests: the
// replay runs as fast as possible in recorded time with the master trigger.
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>
#include <lcm/lcm-cpp.hpp>

#include "imupose/pose_t.hpp"
#include "imupose/sensor_frame_t.hpp"
#include "imupose/skeleton_t.hpp"
#include "imupose/status_t.hpp"

#include <spdlog/sinks/null_sink.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>
#include <vector>

#include "imupose/core/error.hpp"
#include "sensors/replay_source.hpp"
#include "server/model_loader.hpp"
#include "server/server.hpp"
#include "support/fake_estimator.hpp"
#include "support/test_model.hpp"

namespace {

using namespace imupose;
using namespace imupose::server;
using sensors::ManualClock;

struct Collector {
  std::vector<imupose::pose_t> poses;
  std::vector<imupose::sensor_frame_t> frames;
  std::vector<imupose::status_t> status;
  std::vector<imupose::skeleton_t> skeletons;
  void on_pose(const lcm::ReceiveBuffer*, const std::string&, const imupose::pose_t* m) {
    poses.push_back(*m);
  }
  void on_frame(const lcm::ReceiveBuffer*, const std::string&, const imupose::sensor_frame_t* m) {
    frames.push_back(*m);
  }
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const imupose::status_t* m) {
    status.push_back(*m);
  }
  void on_skel(const lcm::ReceiveBuffer*, const std::string&, const imupose::skeleton_t* m) {
    skeletons.push_back(*m);
  }
};

class ServerLcm : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::TempDir() + "imupose_server_" + std::to_string(getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name() + "/";
    ASSERT_EQ(system(("mkdir -p " + dir_).c_str()), 0);
    std::ofstream log(dir_ + "log.csv");
    log << "utime,site,yaw,pitch,roll\n";
    // Two sites at different rates: a at 100 Hz, b at 50 Hz (independent clocks).
    for (int i = 0; i < 200; ++i) {
      log << 1'000'000 + 10'000 * i << ",a," << 0.01 * i << "," << 0.3 * std::sin(0.05 * i) << "," << 0.2
          << "\n";
      if (i % 2 == 1)
        log << 1'000'000 + 10'000 * i + 3000 << ",b," << 0.0 << "," << -0.1 << "," << 0.4 * std::cos(0.1 * i)
            << "\n";
    }
    log.close();
    test::write_fake_model(dir_ + "model.fake", 2);
    write_config("master", "a");
    lcm_ = std::make_shared<lcm::LCM>("memq://");
    ASSERT_TRUE(lcm_->good());
    lcm_->subscribe("IMUPOSE_POSE", &Collector::on_pose, &got_);
    lcm_->subscribe("IMUPOSE_SENSORS", &Collector::on_frame, &got_);
    lcm_->subscribe("IMUPOSE_STATUS", &Collector::on_status, &got_);
    lcm_->subscribe("IMUPOSE_SKELETON", &Collector::on_skel, &got_);
    log_stream_ = std::make_shared<std::ostringstream>();
    logger_ = std::make_shared<spdlog::logger>(
        "test", std::make_shared<spdlog::sinks::ostream_sink_mt>(*log_stream_));
  }
  void TearDown() override { (void)system(("rm -rf " + dir_).c_str()); }

  void write_config(const std::string& trigger, const std::string& master, const std::string& extra = "") {
    std::ofstream c(dir_ + "server.yaml");
    c << "model: model.fake\nsites: [a, b]\nsensors:\n  - { type: replay, sites: [a, b], path: log.csv, "
         "speed: 0 }\n"
      << "output: { trigger: " << trigger << ", master_site: " << master << " }\n"
      << "timeouts: { degraded_ms: 15, hold_ms: 100 }\n"
      << extra;
  }

  ServerOptions options() {
    ServerOptions o = test::fake_server_options(clock_, logger_, lcm_);
    return o;
  }

  void pump(Server& s, int rounds) {
    for (int i = 0; i < rounds; ++i) {
      s.run_once(0);
      while (lcm_->handleTimeout(0) > 0) {
      }
    }
  }

  std::string dir_;
  ManualClock clock_{5'000'000'000};
  std::shared_ptr<lcm::LCM> lcm_;
  Collector got_;
  std::shared_ptr<std::ostringstream> log_stream_;
  std::shared_ptr<spdlog::logger> logger_;
};

TEST_F(ServerLcm, PosesEqualOfflineEstimatorOnPublishedFrames) {
  Server s(dir_ + "server.yaml", options());
  s.open_sources();
  pump(s, 10);
  // 200 samples of the master site 'a'; the first two come before b's first sample (at 1.013 s):
  // b missing → not estimated.
  ASSERT_EQ(got_.poses.size(), 198u);
  ASSERT_EQ(got_.poses.size(), got_.frames.size());
  EXPECT_EQ(s.stats().frames_unusable, 2u);
  test::FakeEstimator offline(2, FeatureRepresentation::kPitchRoll, "offline");
  PoseOutput out = offline.make_output();
  SensorFeatures features(FeatureRepresentation::kPitchRoll, 2);
  Eigen::VectorXd x(4);
  for (std::size_t k = 0; k < got_.poses.size(); ++k) {
    const auto& p = got_.poses[k];
    const auto& f = got_.frames[k];
    ASSERT_EQ(p.seq, static_cast<std::int64_t>(k));
    ASSERT_EQ(f.seq, p.seq);
    Eigen::Matrix3Xd ypr(3, 2);
    for (int site = 0; site < 2; ++site)
      ypr.col(site) = Eigen::Vector3d(f.yaw[site], f.pitch[site], f.roll[site]);
    features.compute(ypr, x);
    offline.compute(x, out);
    ASSERT_EQ(p.num_joints, 5);
    for (int j = 0; j < 5; ++j)
      ASSERT_EQ(p.joint_angles[static_cast<std::size_t>(j)], out.mean(j)) << "frame " << k;
    ASSERT_EQ(p.variance[0], out.variance(0));
    ASSERT_EQ(p.frame_class, out.frame_class);
    ASSERT_EQ(p.activity_weights[1], out.activity_weights(1));
    EXPECT_EQ(p.utime, std::max(f.sample_utime[0], f.sample_utime[1]));
    EXPECT_TRUE(p.status & imupose::pose_t::STATUS_UNCALIBRATED);
  }
  // Frames are taken on 'a' (recorded time): 'a' age 0, 'b' (50 Hz, 3 ms offset) age 7 or 17 ms.
  const auto& f = got_.frames[10];
  EXPECT_EQ(f.age_us[0], 0);
  EXPECT_TRUE(f.age_us[1] == 7000 || f.age_us[1] == 17000) << f.age_us[1];
  // degraded_ms 15: b is degraded on every other frame.
  std::size_t degraded = 0;
  for (const auto& p : got_.poses) degraded += (p.degraded_sites == 0b10) ? 1 : 0;
  EXPECT_NEAR(static_cast<double>(degraded), got_.poses.size() / 2.0, 2.0);
  EXPECT_EQ(s.stats().frames_degraded, degraded);
  // Skeleton and status at start.
  ASSERT_GE(got_.skeletons.size(), 1u);
  EXPECT_EQ(got_.skeletons[0].joint_names[4], "joint4");
  EXPECT_EQ(got_.skeletons[0].site_names[1], "b");
  EXPECT_EQ(got_.skeletons[0].representation, "pitch_roll");
  ASSERT_GE(got_.status.size(), 1u);
  EXPECT_EQ(got_.status[0].num_sensors, 1);
}

// STATUS_LOW_CONFIDENCE with a real model (per-joint factors, 35 joints): the first 150 frames replay the
// model's own training orientations, the last 50 an orientation far from all of them (pitch 1.45 rad,
// roll 2.8 rad on both sites). The model's default threshold flags exactly the far frames; a configured
// 0 never flags; the shared variance (joint_variance: false) publishes one value and, without a
// configured threshold, no flag.
TEST_F(ServerLcm, LowConfidenceFlagsFramesFarFromTheTrainingData) {
  const std::vector<Eigen::MatrixX3d> tracks = e2e::synthetic_tracks(400, 2);
  e2e::TestModelSpec spec;
  spec.sites = {"a", "b"};
  spec.activities = 1;
  spec.frames_per_activity = 200;
  Model model = e2e::make_test_model(tracks, spec);
  e2e::add_joint_uncertainty(model);
  save_model(model, dir_ + "model.imp");
  {
    std::ofstream log(dir_ + "log.csv");
    log << "utime,site,yaw,pitch,roll\n";
    for (int i = 0; i < 200; ++i)
      for (const char* site : {"b", "a"}) {  // b first: fresh when a triggers the frame
        const Eigen::Vector3d ypr = i < 150
                                        ? Eigen::Vector3d(tracks[site[0] == 'a' ? 0 : 1].row(i).transpose())
                                        : Eigen::Vector3d(0.0, 1.45, 2.8);
        log << 1'000'000 + 10'000 * i + (site[0] == 'a' ? 1000 : 0) << "," << site << "," << ypr.x() << ","
            << ypr.y() << "," << ypr.z() << "\n";
      }
  }
  auto run = [&](const std::string& output_extra) {
    std::ofstream c(dir_ + "server.yaml");
    c << "model: model.imp\nsites: [a, b]\nsensors:\n  - { type: replay, sites: [a, b], path: log.csv, "
         "speed: 0 }\n"
      << "output: { trigger: master, master_site: a" << output_extra << " }\n"
      << "timeouts: { degraded_ms: 15, hold_ms: 100 }\n";
    c.close();
    got_.poses.clear();
    ServerOptions o = options();
    o.loader = [](const std::string& path) { return load_model_estimator(path); };
    Server s(dir_ + "server.yaml", o);
    s.open_sources();
    pump(s, 10);
    std::vector<int> flagged;
    for (const auto& p : got_.poses)
      flagged.push_back((p.status & imupose::pose_t::STATUS_LOW_CONFIDENCE) != 0 ? 1 : 0);
    return flagged;
  };
  std::vector<int> flagged = run("");
  ASSERT_EQ(flagged.size(), 200u);
  for (std::size_t k = 0; k < flagged.size(); ++k) EXPECT_EQ(flagged[k], k >= 150 ? 1 : 0) << "frame " << k;
  ASSERT_EQ(got_.poses[0].num_variance, 35);
  // Every joint has its own variance: the factors differ between joints.
  EXPECT_NE(got_.poses[0].variance[0], got_.poses[0].variance[1]);
  flagged = run(", low_confidence_sigma: 0");
  EXPECT_EQ(std::count(flagged.begin(), flagged.end(), 1), 0);
  flagged = run(", joint_variance: false");
  EXPECT_EQ(std::count(flagged.begin(), flagged.end(), 1), 0);
  ASSERT_EQ(got_.poses.size(), 200u);
  EXPECT_EQ(got_.poses[0].num_variance, 1);
  // Constants are not part of LCM's fingerprint: the type hash lcm-gen wrote before the new bit
  // (0xede2e83c765ba2ad), rotated left by one as LCM's getHash() does, so subscribers built before
  // STATUS_LOW_CONFIDENCE still decode every pose.
  EXPECT_EQ(static_cast<std::uint64_t>(imupose::pose_t::getHash()), 0xdbc5d078ecb7455bULL);
}

// latency.cpu_dma_latency_us: the PM QoS request (an s32 written to the device and held open) follows
// the config across reloads; a device that cannot be opened is logged and the daemon runs on.
TEST_F(ServerLcm, CpuLatencyRequestFollowsTheConfig) {
  const std::string qos = dir_ + "cpu_dma_latency";
  std::ofstream(qos).close();
  auto held_value = [&] {
    std::ifstream in(qos, std::ios::binary);
    std::int32_t v = -99;
    in.read(reinterpret_cast<char*>(&v), sizeof v);
    return in ? v : -99;
  };
  write_config("master", "a", "latency: { cpu_dma_latency_us: 0 }\n");
  ServerOptions o = options();
  o.cpu_latency_path = qos;
  Server s(dir_ + "server.yaml", o);
  s.open_sources();
  EXPECT_EQ(held_value(), 0);
  EXPECT_NE(log_stream_->str().find("cpu_latency_request max_us=0 path=" + qos), std::string::npos);
  write_config("master", "a", "latency: { cpu_dma_latency_us: 25 }\n");
  s.request_reload();
  pump(s, 1);
  EXPECT_EQ(held_value(), 25);
  write_config("master", "a");
  s.request_reload();
  pump(s, 1);
  EXPECT_NE(log_stream_->str().find("cpu_latency_released"), std::string::npos);
  EXPECT_EQ(s.stats().reloads, 2u);

  write_config("master", "a", "latency: { cpu_dma_latency_us: 0 }\n");
  ServerOptions bad = options();
  bad.cpu_latency_path = dir_ + "no/such/device";
  Server t(dir_ + "server.yaml", bad);
  t.open_sources();
  EXPECT_NE(log_stream_->str().find("cpu_latency_request_failed max_us=0"), std::string::npos);
  got_.poses.clear();
  pump(t, 5);
  EXPECT_FALSE(got_.poses.empty());  // runs without the request
}

TEST_F(ServerLcm, StopRequestEndsRun) {
  Server s(dir_ + "server.yaml", options());
  s.request_stop();
  EXPECT_EQ(s.run(), 0);  // returns at once: the request is already pending
  EXPECT_TRUE(s.stopping());
  EXPECT_NE(log_stream_->str().find("shutdown"), std::string::npos);
}

TEST_F(ServerLcm, ReloadWithCorruptModelKeepsRunning) {
  Server s(dir_ + "server.yaml", options());
  s.open_sources();
  pump(s, 2);
  const auto before = got_.poses.size();
  std::ofstream(dir_ + "model.fake") << "garbage";
  s.request_reload();
  pump(s, 1);
  EXPECT_EQ(s.stats().reload_failures, 1u);
  EXPECT_EQ(s.stats().reloads, 0u);
  EXPECT_NE(log_stream_->str().find("reload_failed"), std::string::npos);
  EXPECT_NE(log_stream_->str().find("model.fake: not a fake model file"), std::string::npos);
  pump(s, 3);
  EXPECT_GT(got_.poses.size(), before);  // the old runtime kept publishing
  // A valid new config + model takes over.
  test::write_fake_model(dir_ + "model.fake", 2, "gravity");
  s.request_reload();
  pump(s, 1);
  EXPECT_EQ(s.stats().reloads, 1u);
  got_.poses.clear();
  pump(s, 5);
  ASSERT_FALSE(got_.poses.empty());
  EXPECT_NE(log_stream_->str().find("representation=gravity"), std::string::npos);
}

TEST_F(ServerLcm, ReloadWithBadConfigKeepsOld) {
  Server s(dir_ + "server.yaml", options());
  s.open_sources();
  std::ofstream(dir_ + "server.yaml") << "model: model.fake\nsites: [a, b]\nsensors: []\n";
  s.request_reload();
  pump(s, 1);
  EXPECT_EQ(s.stats().reload_failures, 1u);
  EXPECT_NE(log_stream_->str().find("sensors: empty"), std::string::npos);
  EXPECT_EQ(s.config().sites.size(), 2u);
}

TEST_F(ServerLcm, CalibrationRequestFlagsPosesAndAppliesOffsets) {
  write_config("master", "a", "calibration: { duration_s: 0.5, file: cal.yaml }\n");
  Server s(dir_ + "server.yaml", options());
  s.open_sources();
  s.request_calibration(0.0);
  pump(s, 1);  // the request is handled at the end of the round
  EXPECT_TRUE(s.calibrating());
  got_.poses.clear();
  pump(s, 1);
  ASSERT_FALSE(got_.poses.empty());
  EXPECT_TRUE(got_.poses.back().status & imupose::pose_t::STATUS_CALIBRATING);
  clock_.advance(600'000);  // calibration time is host time
  pump(s, 2);
  EXPECT_FALSE(s.calibrating());
  EXPECT_EQ(s.stats().calibrations, 1u);
  EXPECT_NE(log_stream_->str().find("calibration_saved"), std::string::npos);
  EXPECT_EQ(access((dir_ + "cal.yaml").c_str(), R_OK), 0);
  got_.poses.clear();
  pump(s, 2);
  ASSERT_FALSE(got_.poses.empty());
  EXPECT_FALSE(got_.poses.back().status & imupose::pose_t::STATUS_UNCALIBRATED);
}

TEST_F(ServerLcm, CheckConfigValidatesModelDimensions) {
  EXPECT_NO_THROW(
      check_server_config(dir_ + "server.yaml", test::load_fake_model, builtin_source_factories()));
  test::write_fake_model(dir_ + "model.fake", 3);
  try {
    check_server_config(dir_ + "server.yaml", test::load_fake_model, builtin_source_factories());
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("sites: 2 sites give 4 features"), std::string::npos) << e.what();
  }
  std::remove((dir_ + "model.fake").c_str());
  EXPECT_THROW(check_server_config(dir_ + "server.yaml", test::load_fake_model, builtin_source_factories()),
               FormatError);
}

TEST_F(ServerLcm, RateTriggerOnManualClock) {
  // Replay at recorded speed on the manual clock: the output rate (100 Hz) follows host time.
  std::ofstream c(dir_ + "server.yaml");
  c << "model: model.fake\nsites: [a, b]\nsensors:\n  - { type: replay, sites: [a, b], path: log.csv, speed: "
       "1 }\n"
    << "output: { trigger: rate, rate_hz: 100 }\ntimeouts: { degraded_ms: 25, hold_ms: 100 }\n";
  c.close();
  Server s(dir_ + "server.yaml", options());
  s.open_sources();
  pump(s, 1);
  for (int i = 0; i < 50; ++i) {
    clock_.advance(10'000);
    pump(s, 1);
  }
  EXPECT_EQ(got_.poses.size() + s.stats().frames_unusable, 50u);
  ASSERT_GE(got_.poses.size(), 48u);
  EXPECT_EQ(got_.poses.back().degraded_sites, 0);
  // The replay stops after 2 s of log; frames then degrade and, past hold_ms, stop.
  clock_.advance(2'000'000);
  pump(s, 1);
  for (int i = 0; i < 20; ++i) {
    clock_.advance(10'000);
    pump(s, 1);
  }
  EXPECT_GT(s.stats().frames_unusable, 10u);
  EXPECT_NE(log_stream_->str().find("frames_suspended"), std::string::npos);
}

TEST_F(ServerLcm, EndedReplayIsLoggedAndStopsTheDaemon) {
  // A replay without loop that ended used to leave a daemon publishing nothing and logging nothing.
  Server s(dir_ + "server.yaml", options());
  EXPECT_EQ(s.run(), 0);  // returns by itself: the only input has ended
  const std::string log = log_stream_->str();
  EXPECT_NE(log.find("replay_finished sensor=replay:" + dir_ + "log.csv packets=300"), std::string::npos)
      << log;
  EXPECT_NE(log.find("inputs_ended action=shutdown"), std::string::npos) << log;
  EXPECT_GT(s.stats().frames_published, 0U);
}

TEST_F(ServerLcm, FrameObserverSeesEveryPublishedFrameInOrderOnTheLoopThread) {
  std::vector<FrameTiming> seen;
  seen.reserve(1000);
  std::thread::id observer_thread;
  ServerOptions o = options();
  o.on_frame_published = [&](const FrameTiming& t) {
    seen.push_back(t);
    observer_thread = std::this_thread::get_id();
  };
  Server s(dir_ + "server.yaml", o);
  std::thread::id loop_thread;
  std::thread loop([&] {
    loop_thread = std::this_thread::get_id();
    (void)s.run();  // ends with the replay
  });
  loop.join();
  ASSERT_EQ(seen.size(), s.stats().frames_published);
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(observer_thread, loop_thread);
  for (std::size_t k = 0; k < seen.size(); ++k) {
    EXPECT_EQ(seen[k].seq, static_cast<std::int64_t>(k));
    // The manual clock stands still: every stage reads the same time.
    EXPECT_EQ(seen[k].arrival_us, 5'000'000'000);
    EXPECT_EQ(seen[k].estimated_us, 5'000'000'000);
    EXPECT_EQ(seen[k].published_us, 5'000'000'000);
  }
}

// `realtime` moves the loop thread, which reads, estimates and publishes every frame, and nothing else:
// the thread that built the Server keeps its policy.
TEST_F(ServerLcm, RealtimePolicyIsTheLoopThreadsOwn) {
  write_config("master", "a", "realtime: { policy: fifo, priority: 5 }\n");
  int loop_policy = -1;
  int loop_priority = -1;
  ServerOptions o = options();
  o.on_frame_published = [&](const FrameTiming&) {
    sched_param p{};
    loop_policy = ::sched_getscheduler(0);
    loop_priority = ::sched_getparam(0, &p) == 0 ? p.sched_priority : -1;
  };
  Server s(dir_ + "server.yaml", o);
  std::thread loop([&] { (void)s.run(); });
  loop.join();
  if (log_stream_->str().find("realtime_scheduling_not_permitted") != std::string::npos)
    GTEST_SKIP() << "SCHED_FIFO not permitted here";
  EXPECT_NE(log_stream_->str().find("realtime_scheduling policy=fifo priority=5"), std::string::npos);
  EXPECT_EQ(loop_policy, SCHED_FIFO);
  EXPECT_EQ(loop_priority, 5);
  EXPECT_EQ(::sched_getscheduler(0), SCHED_OTHER);
}

TEST_F(ServerLcm, EndedReplayKeepsRunningWhenConfigured) {
  write_config("master", "a", "on_replay_end: keep_running\n");
  Server s(dir_ + "server.yaml", options());
  s.open_sources();
  pump(s, 10);
  EXPECT_FALSE(s.stopping());
  const std::string log = log_stream_->str();
  EXPECT_NE(log.find("replay_finished"), std::string::npos);
  EXPECT_NE(log.find("inputs_ended action=keep_running"), std::string::npos) << log;
  write_config("master", "a", "on_replay_end: stay\n");
  EXPECT_THROW(Server(dir_ + "server.yaml", options()), FormatError);
}

TEST_F(ServerLcm, ReloadFailureIsOneLogLine) {
  Server s(dir_ + "server.yaml", options());
  s.open_sources();
  std::ofstream(dir_ + "server.yaml") << "model: model.fake\nsites: [a, b\nsensors: []\n";  // YAML syntax
  s.request_reload();
  pump(s, 1);
  ASSERT_EQ(s.stats().reload_failures, 1u);
  std::istringstream lines(log_stream_->str());
  std::string line;
  int events = 0;
  while (std::getline(lines, line)) {
    if (line.find("reload_failed") == std::string::npos) continue;
    ++events;
    EXPECT_NE(line.find("not a valid YAML file (line"), std::string::npos) << line;
    EXPECT_NE(line.find("keeping=previous_config_and_model"), std::string::npos) << line;
    EXPECT_EQ(line.find("OpenCV"), std::string::npos) << line;
  }
  EXPECT_EQ(events, 1);
}

/// A source that is open once, then lost with 7 packets missing on the wire, and never comes back.
class VanishingSource final : public sensors::SensorSource {
 public:
  [[nodiscard]] std::string name() const override { return "vanishing"; }
  void open() override {
    if (opened_) throw DeviceError("vanishing: unplugged");
    opened_ = true;
    state_ = sensors::SourceState::kOpen;
  }
  void close() noexcept override { state_ = sensors::SourceState::kClosed; }
  [[nodiscard]] sensors::SourceState state() const noexcept override { return state_; }
  [[nodiscard]] int fd() const noexcept override { return -1; }
  void read_available(std::vector<SiteSample>&) noexcept override {
    if (state_ != sensors::SourceState::kOpen) return;
    counters_.lost_packets = 7;
    ++counters_.read_errors;
    state_ = sensors::SourceState::kLost;
  }
  [[nodiscard]] sensors::SourceCounters counters() const noexcept override { return counters_; }

 private:
  bool opened_ = false;
  sensors::SourceState state_ = sensors::SourceState::kClosed;
  sensors::SourceCounters counters_{};
};

TEST_F(ServerLcm, StatusShowsAnOutageAndLostPackets) {
  std::ofstream(dir_ + "server.yaml")
      << "model: model.fake\nsites: [a, b]\nsensors:\n  - { type: vanishing, sites: [a, b] }\n";
  ServerOptions o = options();
  o.source_factories["vanishing"] = [](const sensors::SourceSpec&, const sensors::Clock&) {
    return std::make_unique<VanishingSource>();
  };
  Server s(dir_ + "server.yaml", o);
  s.open_sources();
  pump(s, 1);  // read: lost; the slot closes it and waits to reconnect; the first status goes out
  ASSERT_FALSE(got_.status.empty());
  ASSERT_EQ(got_.status.back().num_sensors, 1);
  EXPECT_EQ(got_.status.back().sensor_state[0], 2);  // lost (reconnecting), not "closed"
  EXPECT_EQ(got_.status.back().lost_packets[0], 7);
  // Retries fail (backoff): still state 2 a status period later.
  clock_.advance(1'100'000);
  pump(s, 1);
  EXPECT_EQ(got_.status.back().sensor_state[0], 2);
  EXPECT_NE(log_stream_->str().find("sensor_lost sensor=vanishing read_errors=1"), std::string::npos);
}

// skeleton_t (names and body) goes out at start, right after a reload and then once a second.
TEST_F(ServerLcm, SkeletonAtStartAfterReloadAndOncePerSecond) {
  Server s(dir_ + "server.yaml", options());
  s.open_sources();
  pump(s, 1);
  ASSERT_EQ(got_.skeletons.size(), 1u);
  pump(s, 2);
  EXPECT_EQ(got_.skeletons.size(), 1u);  // the manual clock stands still: no 1 Hz repeat yet
  s.request_reload();
  pump(s, 1);
  EXPECT_EQ(s.stats().reloads, 1u);
  EXPECT_EQ(got_.skeletons.size(), 2u);  // published by the reload itself, before the new model's poses
  pump(s, 1);
  EXPECT_EQ(got_.skeletons.size(), 3u);  // and with the new runtime's first status round
  clock_.advance(1'000'000);
  pump(s, 1);
  EXPECT_EQ(got_.skeletons.size(), 4u);
}

/// Sites a and b whose samples the test hands over one read at a time, on the test's clock.
class HandFedSource final : public sensors::SensorSource {
 public:
  explicit HandFedSource(const sensors::Clock& clock) : clock_(clock) {}
  [[nodiscard]] std::string name() const override { return "hand"; }
  void open() override { state_ = sensors::SourceState::kOpen; }
  void close() noexcept override { state_ = sensors::SourceState::kClosed; }
  [[nodiscard]] sensors::SourceState state() const noexcept override { return state_; }
  [[nodiscard]] int fd() const noexcept override { return -1; }
  void read_available(std::vector<SiteSample>& out) noexcept override {
    for (int site : next_) out.push_back(SiteSample{site, clock_.now_us(), Eigen::Vector3d(0, 0.1, 0.2)});
    next_.clear();
  }
  [[nodiscard]] sensors::SourceCounters counters() const noexcept override { return {}; }
  void feed(std::vector<int> sites) { next_ = std::move(sites); }
  void lose() { state_ = sensors::SourceState::kLost; }

 private:
  const sensors::Clock& clock_;
  sensors::SourceState state_ = sensors::SourceState::kClosed;
  std::vector<int> next_;
};

// status_t.site_state: ok, degraded past timeouts.degraded_ms (15), missing past hold_ms (100), never
// sampled or with its sensor lost; a change goes out at once, not with the next 1 Hz status.
TEST_F(ServerLcm, StatusNamesEachSitesState) {
  std::ofstream(dir_ + "server.yaml")
      << "model: model.fake\nsites: [a, b]\nsensors:\n  - { type: hand, sites: [a, b] }\n"
      << "output: { trigger: master, master_site: a }\ntimeouts: { degraded_ms: 15, hold_ms: 100 }\n";
  ServerOptions o = options();
  HandFedSource* source = nullptr;
  o.source_factories["hand"] = [&](const sensors::SourceSpec&, const sensors::Clock& clock) {
    auto made = std::make_unique<HandFedSource>(clock);
    source = made.get();
    return made;
  };
  Server s(dir_ + "server.yaml", o);
  s.open_sources();
  ASSERT_NE(source, nullptr);
  const auto states = [&] {
    const imupose::status_t& st = got_.status.back();
    EXPECT_EQ(st.num_sites, 2);
    EXPECT_EQ(st.body_sites, (std::vector<std::string>{"a", "b"}));
    return std::vector<int>(st.site_state.begin(), st.site_state.end());
  };
  // One loop round `dt_us` after the previous one, in which the source hands over samples of `sites`.
  const auto round = [&](std::int64_t dt_us, std::vector<int> sites) {
    clock_.advance(dt_us);
    source->feed(std::move(sites));
    pump(s, 1);
  };
  round(0, {0});  // a only: b never sampled
  ASSERT_EQ(got_.status.size(), 1u);
  EXPECT_EQ(states(), (std::vector<int>{0, 2}));
  round(10'000, {0, 1});
  ASSERT_EQ(got_.status.size(), 1u);  // within 100 ms of the last status: the change waits
  round(100'000, {0});
  ASSERT_EQ(got_.status.size(), 2u);              // now it goes out, with b's sample 100 ms old:
  EXPECT_EQ(states(), (std::vector<int>{0, 1}));  // past degraded_ms, not past hold_ms
  round(100'000, {0, 1});
  ASSERT_EQ(got_.status.size(), 3u);
  EXPECT_EQ(states(), (std::vector<int>{0, 0}));
  pump(s, 3);
  EXPECT_EQ(got_.status.size(), 3u);  // no change, no status
  round(120'000, {});                 // nothing comes: both older than hold_ms (on the host clock: no frame)
  ASSERT_EQ(got_.status.size(), 4u);
  EXPECT_EQ(states(), (std::vector<int>{2, 2}));
  round(100'000, {0, 1});
  ASSERT_EQ(got_.status.size(), 5u);
  EXPECT_EQ(states(), (std::vector<int>{0, 0}));
  clock_.advance(100'000);
  source->lose();  // the sensor is lost: its sites are missing even with fresh values held
  pump(s, 1);
  ASSERT_GE(got_.status.size(), 6u);
  EXPECT_EQ(states(), (std::vector<int>{2, 2}));
  EXPECT_EQ(got_.status.back().sensor_state[0], 2);
}

}  // namespace
