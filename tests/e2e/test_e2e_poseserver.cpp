// End-to-end: the daemon as a separate process, fed through ptys by fake RVC sensors (a stream
// synthesised from real mocap when IMUPOSE_DATA_ROOT has the CMU walking clip, else a smooth synthetic
// motion), a real subscriber process (posesub --csv) receiving pose_t and sensor_frame_t over UDP
// multicast. Must run inside a private network namespace: ctest wraps it in scripts/netns-run; the test
// refuses to run in a namespace whose multicast could leave the machine (no 224.0.0.0/4 route on lo).
//
// Fault tests: garbage bytes, a sensor that stops, a pty closed and reopened, SIGHUP with a corrupt
// model, SIGTERM during calibration. Assertions are on outcomes (counts, flags, exit codes, log lines);
// waits are bounded polls, never timing checks.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>

#include "imupose/learn/estimator.hpp"
#include "imupose/motion/bvh.hpp"
#include "imupose/motion/kinematics.hpp"
#include "imupose/motion/sensor_features.hpp"
#include "imupose/motion/virtual_sensor.hpp"
#include "imupose/pose_t.hpp"
#include "support/e2e_util.hpp"
#include "support/fake_estimator.hpp"
#include "support/test_model.hpp"

namespace {

using namespace imupose;
using namespace imupose::e2e;

const std::vector<std::string> kSites = {"left_wrist", "right_wrist", "left_shin", "right_shin"};

std::string env(const char* k) {
  const char* v = std::getenv(k);
  return v != nullptr ? v : "";
}

/// Per-site yaw/pitch/roll tracks at `rate` Hz.
struct Tracks {
  std::vector<Eigen::MatrixX3d> ypr;  // per site, frames x 3
  double rate_hz = 120.0;
  bool from_mocap = false;
  [[nodiscard]] Eigen::Index frames() const { return ypr.front().rows(); }
};

Tracks make_tracks() {
  Tracks t;
  const std::string root = env("IMUPOSE_DATA_ROOT");
  const std::string clip = root + "/cmu-mb/walking/07_01.bvh";
  if (!root.empty() && access(clip.c_str(), R_OK) == 0) {
    const Motion m = load_bvh(clip, BvhOptions{0.05644});
    const ForwardKinematics fk(m.skeleton);
    const auto poses = fk.compute_all(m);
    const auto sensors = make_virtual_sensors(m.skeleton, sensor_layout(4));
    t.ypr = sensor_tracks(sensors, poses);
    t.rate_hz = m.frame_rate();
    t.from_mocap = true;
    return t;
  }
  t.ypr = synthetic_tracks(600);
  return t;
}

/// Streams the tracks through the fake sensors at 200 Hz per site (looping), with per-site controls.
class Streamer {
 public:
  Streamer(std::vector<FakeRvcSensor*> sensors, Tracks tracks)
      : sensors_(std::move(sensors)), tracks_(std::move(tracks)) {
    for (auto& p : paused_) p = false;
    for (auto& g : garbage_) g = 0;
    thread_ = std::thread([this] { loop(); });
  }
  ~Streamer() {
    stop_ = true;
    thread_.join();
  }
  void alternate_activities(bool on) { alternate_ = on; }
  void pause(int site, bool p) { paused_[static_cast<std::size_t>(site)] = p; }
  /// Inserts `n` garbage bytes (incl. fake headers and a corrupt packet) before the next packets of site.
  void inject_garbage(int site, int n) { garbage_[static_cast<std::size_t>(site)] = n; }
  std::mutex& mutex() { return mu_; }

 private:
  void loop() {
    std::uint8_t index = 0;
    Eigen::Index k = 0;
    while (!stop_) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        for (std::size_t s = 0; s < sensors_.size(); ++s) {
          if (paused_[s]) continue;
          const int g = garbage_[s].exchange(0);
          if (g > 0) {
            std::vector<std::uint8_t> junk;
            for (int i = 0; i < g; ++i) junk.push_back(static_cast<std::uint8_t>((i * 37 + 11) & 0xFF));
            junk.push_back(0xAA);
            auto bad = encode_rvc(make_rvc_packet(index, Eigen::Vector3d(0.1, 0.2, 0.3)));
            bad[18] ^= 0x5A;
            junk.insert(junk.end(), bad.begin(), bad.end());
            sensors_[s]->write_bytes(junk.data(), junk.size());
          }
          Eigen::Vector3d v = tracks_.ypr[s].row(k % tracks_.frames()).transpose();
          // Optionally switch "activity" every 0.5 s: the test model's second class is pitch + 0.3 rad.
          if (alternate_ && (k / 100) % 2 == 1) v.y() = std::clamp(v.y() + 0.3, -1.5, 1.5);
          sensors_[s]->send(index, v);
        }
      }
      ++index;
      ++k;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  std::vector<FakeRvcSensor*> sensors_;
  Tracks tracks_;
  std::array<std::atomic<bool>, 8> paused_;
  std::array<std::atomic<int>, 8> garbage_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> alternate_{false};
  std::mutex mu_;
  std::thread thread_;
};

struct PoseLine {
  long long seq = 0, utime = 0;
  int status = 0, degraded = 0, frame_class = 0, window_class = 0, latency = 0;
  double variance = 0;
  std::vector<double> angles;
  std::vector<double> variances;  ///< all num_variance values
};
struct FrameLine {
  long long seq = 0;
  int degraded = 0;
  Eigen::Matrix3Xd ypr;
  std::vector<int> ages;
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, ',')) out.push_back(c);
  return out;
}

void parse_output(const std::string& text, std::vector<PoseLine>& poses, std::vector<FrameLine>& frames) {
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    const auto c = split(line);
    if (c.empty()) continue;
    if (c[0] == "pose" && c.size() >= 10) {
      PoseLine p;
      p.seq = std::stoll(c[1]);
      p.utime = std::stoll(c[2]);
      p.status = std::stoi(c[3]);
      p.degraded = std::stoi(c[4]);
      p.frame_class = std::stoi(c[5]);
      p.window_class = std::stoi(c[6]);
      p.latency = std::stoi(c[7]);
      p.variance = std::strtod(c[8].c_str(), nullptr);
      const int n = std::stoi(c[9]);
      if (static_cast<int>(c.size()) < 11 + n) continue;  // a line cut by the subscriber's exit
      for (int j = 0; j < n; ++j)
        p.angles.push_back(std::strtod(c[static_cast<std::size_t>(10 + j)].c_str(), nullptr));
      const int m = std::stoi(c[static_cast<std::size_t>(10 + n)]);
      if (static_cast<int>(c.size()) != 11 + n + m) continue;
      for (int j = 0; j < m; ++j)
        p.variances.push_back(std::strtod(c[static_cast<std::size_t>(11 + n + j)].c_str(), nullptr));
      poses.push_back(p);
    } else if (c[0] == "frame" && c.size() >= 5) {
      FrameLine f;
      f.seq = std::stoll(c[1]);
      f.degraded = std::stoi(c[3]);
      const int n = std::stoi(c[4]);
      if (static_cast<int>(c.size()) != 5 + 4 * n) continue;
      f.ypr.resize(3, n);
      for (int s = 0; s < n; ++s)
        for (int a = 0; a < 3; ++a)
          f.ypr(a, s) = std::strtod(c[static_cast<std::size_t>(5 + 3 * s + a)].c_str(), nullptr);
      for (int s = 0; s < n; ++s) f.ages.push_back(std::stoi(c[static_cast<std::size_t>(5 + 3 * n + s)]));
      frames.push_back(f);
    }
  }
}

class E2e : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string routes = read_file("/proc/net/route");
    // Guard: only inside the private namespace (loopback only, multicast routed to lo).
    const std::string devs = read_file("/proc/net/dev");
    if (devs.find("eth") != std::string::npos || devs.find("ens") != std::string::npos ||
        devs.find("enp") != std::string::npos || routes.find("lo\t000000E0") == std::string::npos) {
      GTEST_SKIP()
          << "not inside a private network namespace with multicast on lo: run through scripts/netns-run";
    }
    bin_ = env("IMUPOSE_BINARY_DIR");
    if (bin_.empty()) bin_ = IMUPOSE_BINARY_DIR;  // the build folder this test was compiled for
    daemon_ = bin_ + "/tests/e2e/poseserver_fake";
    posesub_ = bin_ + "/apps/posesub/posesub";
    dir_ = testing::TempDir() + "imupose_e2e_" + std::to_string(getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name() + "/";
    ASSERT_EQ(system(("rm -rf " + dir_ + " && mkdir -p " + dir_).c_str()), 0);
    tracks_ = make_tracks();
    for (std::size_t s = 0; s < kSites.size(); ++s)
      sensors_.push_back(std::make_unique<FakeRvcSensor>(dir_ + "imu" + std::to_string(s)));
    test::write_fake_model(dir_ + "model.fake", 4);
  }
  void TearDown() override {
    streamer_.reset();
    sub_.reset();
    daemon_proc_.reset();
    sensors_.clear();
    if (!HasFailure()) (void)system(("rm -rf " + dir_).c_str());
  }

  void write_config(const std::string& extra = "",
                    const std::string& output = "{ trigger: rate, rate_hz: 100 }",
                    const std::string& model = "model.fake") {
    std::ofstream c(dir_ + "server.yaml");
    c << "model: " << model << "\nsites: [left_wrist, right_wrist, left_shin, right_shin]\nsensors:\n";
    for (std::size_t s = 0; s < kSites.size(); ++s)
      c << "  - { type: rvc_tty, site: " << kSites[s] << ", path: " << sensors_[s]->link() << " }\n";
    c << "output: " << output << "\n"
      << "lcm: { url: \"udpm://239.255.76.67:7667?ttl=0\" }\n"
      << "timeouts: { degraded_ms: 40, hold_ms: 300, reconnect_min_ms: 20, reconnect_max_ms: 200 }\n"
      << extra;
  }

  void start(bool with_status = false, const std::string& daemon = "") {
    std::vector<std::string> sub_args = {posesub_, "--csv", "--frames"};
    if (with_status) sub_args.push_back("--status");
    sub_ = std::make_unique<Child>(sub_args, dir_ + "sub.out", dir_ + "sub.err");
    ASSERT_TRUE(wait_for([&] { return read_file(dir_ + "sub.out").find("ready") != std::string::npos; }));
    std::vector<FakeRvcSensor*> raw;
    for (auto& s : sensors_) raw.push_back(s.get());
    streamer_ = std::make_unique<Streamer>(raw, tracks_);
    daemon_proc_ = std::make_unique<Child>(
        std::vector<std::string>{daemon.empty() ? daemon_ : daemon, "--config", dir_ + "server.yaml"},
        dir_ + "daemon.out", dir_ + "daemon.err");
  }

  std::string log() const { return read_file(dir_ + "daemon.err"); }
  void outputs(std::vector<PoseLine>& p, std::vector<FrameLine>& f) const {
    parse_output(read_file(dir_ + "sub.out"), p, f);
  }
  std::size_t pose_count() const {
    return static_cast<std::size_t>(count_of(read_file(dir_ + "sub.out"), "\npose,"));
  }
  bool wait_more_poses(std::size_t n) {
    const std::size_t base = pose_count();
    return wait_for([&] { return pose_count() >= base + n; });
  }
  bool wait_log(const std::string& s, int times = 1) {
    return wait_for([&] { return count_of(log(), s) >= times; });
  }
  int stop_daemon() {
    daemon_proc_->signal(SIGTERM);
    return daemon_proc_->wait();
  }

  std::string bin_, daemon_, posesub_, dir_;
  Tracks tracks_;
  std::vector<std::unique_ptr<FakeRvcSensor>> sensors_;
  std::unique_ptr<Streamer> streamer_;
  std::unique_ptr<Child> sub_;
  std::unique_ptr<Child> daemon_proc_;
};

TEST_F(E2e, PosesReachSubscriberAndEqualOfflineEstimate) {
  write_config();
  start();
  ASSERT_TRUE(wait_more_poses(300)) << log();
  EXPECT_EQ(stop_daemon(), 0) << log();
  std::vector<PoseLine> poses;
  std::vector<FrameLine> frames;
  outputs(poses, frames);
  ASSERT_GE(poses.size(), 300u);
  // Every frame and pose arrived, in order, none lost (seq contiguous from 0).
  std::map<long long, const FrameLine*> by_seq;
  for (const auto& f : frames) by_seq[f.seq] = &f;
  for (std::size_t k = 0; k < poses.size(); ++k) ASSERT_EQ(poses[k].seq, static_cast<long long>(k));
  // The offline estimate of the same inputs, bit for bit.
  test::FakeEstimator offline(4, FeatureRepresentation::kPitchRoll, "offline");
  server::PoseOutput out = offline.make_output();
  SensorFeatures features(FeatureRepresentation::kPitchRoll, 4);
  Eigen::VectorXd x(8);
  // The values the daemon used are the sensor's 0.01 deg quantisation of the tracks.
  std::set<long> sent_pitch_cdeg;
  for (Eigen::Index k = 0; k < tracks_.frames(); ++k)
    sent_pitch_cdeg.insert(make_rvc_packet(0, tracks_.ypr[0].row(k).transpose()).pitch_cdeg);
  std::size_t checked = 0;
  for (const auto& p : poses) {
    const auto it = by_seq.find(p.seq);
    ASSERT_NE(it, by_seq.end()) << "no sensor frame for pose " << p.seq;
    features.compute(it->second->ypr, x);
    offline.compute(x, out);
    ASSERT_EQ(p.angles.size(), 5u);
    for (int j = 0; j < 5; ++j)
      ASSERT_EQ(p.angles[static_cast<std::size_t>(j)], out.mean(j)) << "seq " << p.seq;
    ASSERT_EQ(p.variance, out.variance(0));
    ASSERT_EQ(p.frame_class, out.frame_class);
    const long cdeg = std::lround(it->second->ypr(1, 0) * 18000.0 / EIGEN_PI);
    ASSERT_EQ(sent_pitch_cdeg.count(cdeg), 1u)
        << "frame value " << it->second->ypr(1, 0) << " was never sent";
    ++checked;
  }
  EXPECT_EQ(checked, poses.size());
  // Healthy stream: after the first frames, nothing degraded; latency is reported.
  std::size_t degraded = 0;
  for (std::size_t k = 20; k < poses.size(); ++k) degraded += poses[k].degraded != 0 ? 1 : 0;
  EXPECT_LT(degraded, poses.size() / 20) << "too many degraded frames on a healthy 200 Hz stream";
  EXPECT_GT(poses.back().latency, 0);
  if (!tracks_.from_mocap) std::cout << "[note] IMUPOSE_DATA_ROOT clip absent: synthetic tracks used\n";
  EXPECT_NE(log().find("shutdown frames_published="), std::string::npos);
  EXPECT_NE(log().find("sensor_close sensor=rvc:tty:"), std::string::npos);  // last counters logged
}

TEST_F(E2e, RealModelPosesEqualOfflineEstimator) {
  // A real model file (2 activity GPs + SVM, gravity features, 35 joints) made through the library API,
  // the shipped poseserver binary, and imupose::Estimator run offline over the frames the daemon used.
  TestModelSpec spec;
  spec.sites = kSites;
  spec.activities = 2;
  spec.frames_per_activity = 150;
  Model model = make_test_model(tracks_.ypr, spec);
  add_joint_uncertainty(model);  // the daemon publishes one variance per joint
  save_model(model, dir_ + "model.imp");
  write_config("", "{ trigger: rate, rate_hz: 100 }", "model.imp");
  start(false, bin_ + "/apps/poseserver/poseserver");
  streamer_->alternate_activities(true);
  ASSERT_TRUE(wait_more_poses(400)) << log();
  EXPECT_EQ(stop_daemon(), 0) << log();
  std::vector<PoseLine> poses;
  std::vector<FrameLine> frames;
  outputs(poses, frames);
  ASSERT_GE(poses.size(), 300u);
  std::map<long long, const FrameLine*> by_seq;
  for (const auto& f : frames) by_seq[f.seq] = &f;
  const Model loaded = load_model(dir_ + "model.imp");
  EstimatorOptions opt;
  opt.variance = true;
  Estimator offline(loaded, opt);
  ASSERT_TRUE(offline.has_joint_variance());
  SensorFeatures features(FeatureRepresentation::kGravity, 4);
  Eigen::VectorXd x(12);
  std::set<int> classes;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const PoseLine& p = poses[k];
    ASSERT_EQ(p.seq, static_cast<long long>(k)) << "a pose was lost: the window state would differ";
    const auto it = by_seq.find(p.seq);
    ASSERT_NE(it, by_seq.end()) << "no sensor frame for pose " << p.seq;
    features.compute(it->second->ypr, x);
    ASSERT_TRUE(offline.update(x));
    ASSERT_EQ(p.angles.size(), 35u);
    for (int j = 0; j < 35; ++j)
      ASSERT_EQ(p.angles[static_cast<std::size_t>(j)], offline.mean()(j))
          << "seq " << p.seq << " joint " << j;
    ASSERT_EQ(p.variances.size(), 35u) << "seq " << p.seq;
    for (int j = 0; j < 35; ++j)
      ASSERT_EQ(p.variances[static_cast<std::size_t>(j)], offline.joint_variance()(j))
          << "seq " << p.seq << " joint " << j;
    ASSERT_EQ(p.variance, offline.joint_variance()(0)) << "seq " << p.seq;
    ASSERT_EQ(
        p.status & pose_t::STATUS_LOW_CONFIDENCE,
        offline.uncertainty() > loaded.uncertainty->low_confidence_sigma ? pose_t::STATUS_LOW_CONFIDENCE : 0)
        << "seq " << p.seq;
    ASSERT_EQ(p.frame_class, offline.frame_class());
    ASSERT_EQ(p.window_class, offline.window_class());
    classes.insert(p.frame_class);
  }
  EXPECT_GT(poses.back().variance, 0.0);
  EXPECT_EQ(classes.size(), 2u) << "the stream alternates between both activities";
  std::cout << "[note] " << poses.size() << " poses compared exactly; frame classes seen: " << classes.size()
            << (tracks_.from_mocap ? " (tracks from CMU 07_01 mocap)" : " (synthetic tracks)") << "\n";
}

TEST_F(E2e, GarbageBytesAreCountedAndPosesContinue) {
  write_config();
  start(true);
  ASSERT_TRUE(wait_more_poses(50)) << log();
  for (int i = 0; i < 5; ++i) {
    streamer_->inject_garbage(1, 40);
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  ASSERT_TRUE(wait_more_poses(150)) << log();
  // The status message reports the errors of sensor 1 only.
  ASSERT_TRUE(wait_for([&] {
    const std::string out = read_file(dir_ + "sub.out");
    const auto p = out.rfind("\nstatus,");
    if (p == std::string::npos) return false;
    const auto c = split(out.substr(p + 1, out.find('\n', p + 1) - p - 1));
    // status,utime,published,degraded,calibrating,n, then 7 fields per sensor, m, 2 per site
    return c.size() == 6 + 4 * 7 + 1 + 2 * 4 && std::stoll(c[6 + 7 + 3]) >= 5 &&
           std::stoll(c[6 + 7 + 4]) >= 200;
  })) << read_file(dir_ + "sub.out").substr(0, 2000);
  const std::string out = read_file(dir_ + "sub.out");
  const auto p = out.rfind("\nstatus,");
  const auto c = split(out.substr(p + 1, out.find('\n', p + 1) - p - 1));
  EXPECT_EQ(std::stoll(c[6 + 3]), 0) << "sensor 0 saw no corrupt packet";
  EXPECT_EQ(std::stoll(c[6 + 4]), 0);
  EXPECT_EQ(stop_daemon(), 0);
}

TEST_F(E2e, SensorThatStopsDegradesThenSuspendsThenRecovers) {
  write_config();
  start(true);
  ASSERT_TRUE(wait_more_poses(50)) << log();
  streamer_->pause(2, true);
  ASSERT_TRUE(wait_log("site_degraded site=left_shin")) << log();
  ASSERT_TRUE(wait_log("frames_suspended")) << log();
  // The status names the stopped site missing (status_t.site_state), the others ok.
  const std::string stopped = ",4,left_wrist,0,right_wrist,0,left_shin,2,right_shin,0\n";
  const std::string all_ok = ",4,left_wrist,0,right_wrist,0,left_shin,0,right_shin,0\n";
  ASSERT_TRUE(wait_for([&] { return read_file(dir_ + "sub.out").find(stopped) != std::string::npos; }))
      << read_file(dir_ + "sub.out").substr(0, 3000);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // suspended for a while
  streamer_->pause(2, false);
  ASSERT_TRUE(wait_log("frames_resumed")) << log();
  ASSERT_TRUE(wait_log("site_recovered site=left_shin")) << log();
  ASSERT_TRUE(wait_for([&] {
    const std::string out = read_file(dir_ + "sub.out");
    return out.find(all_ok, out.find(stopped)) != std::string::npos;
  })) << "a status after the outage names every site ok again";
  ASSERT_TRUE(wait_more_poses(30));
  EXPECT_EQ(stop_daemon(), 0);
  std::vector<PoseLine> poses;
  std::vector<FrameLine> frames;
  outputs(poses, frames);
  bool saw_degraded = false;
  for (const auto& pl : poses) saw_degraded |= (pl.degraded & 0b100) != 0 && (pl.status & 1) != 0;
  EXPECT_TRUE(saw_degraded) << "frames within the hold time are published with the degraded flag";
  // No frame was estimated from a value held longer than hold_ms (300 ms).
  for (const auto& fl : frames) ASSERT_LE(fl.ages[2], 300000) << "frame " << fl.seq;
  EXPECT_EQ(poses.back().degraded & 0b100, 0);
  EXPECT_EQ(count_of(log(), "frames_suspended"), 1) << "each transition logged once";
}

TEST_F(E2e, PtyClosedAndReopenedReconnects) {
  write_config();
  start(true);
  ASSERT_TRUE(wait_more_poses(50)) << log();
  {
    std::lock_guard<std::mutex> lock(streamer_->mutex());
    sensors_[3]->unplug();
  }
  ASSERT_TRUE(wait_log("sensor_lost sensor=rvc:tty:" + sensors_[3]->link())) << log();
  ASSERT_TRUE(wait_log("frames_suspended")) << log();
  EXPECT_TRUE(daemon_proc_->running());
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // several failed retries (backoff)
  {
    std::lock_guard<std::mutex> lock(streamer_->mutex());
    sensors_[3]->plug();
  }
  ASSERT_TRUE(wait_log("sensor_connected sensor=rvc:tty:" + sensors_[3]->link())) << log();
  ASSERT_TRUE(wait_log("frames_resumed")) << log();
  ASSERT_TRUE(wait_more_poses(50));
  EXPECT_EQ(stop_daemon(), 0);
  EXPECT_EQ(count_of(log(), "sensor_lost"), 1) << "logged once per outage";
  EXPECT_LE(count_of(log(), "sensor_unavailable"), 1) << "failed retries logged once";
  EXPECT_NE(log().find("reconnects=1"), std::string::npos) << log();
}

TEST_F(E2e, SighupWithCorruptModelKeepsRunningThenReloads) {
  write_config();
  start();
  ASSERT_TRUE(wait_more_poses(50)) << log();
  std::ofstream(dir_ + "model.fake") << "\x01\x02 corrupt";
  daemon_proc_->signal(SIGHUP);
  ASSERT_TRUE(wait_log("reload_failed")) << log();
  EXPECT_NE(log().find("model.fake: not a fake model file"), std::string::npos);
  ASSERT_TRUE(wait_more_poses(50)) << "the old config and model keep running";
  test::write_fake_model(dir_ + "model.fake", 4, "gravity");
  daemon_proc_->signal(SIGHUP);
  ASSERT_TRUE(wait_log("config_loaded", 2)) << log();
  EXPECT_NE(log().find("representation=gravity"), std::string::npos);
  ASSERT_TRUE(wait_more_poses(50)) << log();
  EXPECT_EQ(stop_daemon(), 0);
}

TEST_F(E2e, SigtermDuringCalibrationShutsDownCleanly) {
  write_config("calibration: { on_start: 1, duration_s: 60, file: cal.yaml }\n");
  start();
  ASSERT_TRUE(wait_more_poses(30)) << log();
  std::vector<PoseLine> poses;
  std::vector<FrameLine> frames;
  outputs(poses, frames);
  ASSERT_FALSE(poses.empty());
  EXPECT_TRUE(poses.back().status & 2) << "calibrating flag";
  const auto t0 = std::chrono::steady_clock::now();
  daemon_proc_->signal(SIGTERM);
  EXPECT_EQ(daemon_proc_->wait(), 0) << log();
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "[measured] SIGTERM -> exit during calibration: " << ms << " ms (target <= 100 ms)\n";
  EXPECT_NE(log().find("calibration_abandoned"), std::string::npos) << log();
  EXPECT_NE(access((dir_ + "cal.yaml").c_str(), F_OK), 0) << "an unfinished calibration is not persisted";
}

TEST_F(E2e, CheckConfigExitCodes) {
  write_config();
  Child ok({daemon_, "--config", dir_ + "server.yaml", "--check-config"}, dir_ + "c.out", dir_ + "c.err");
  EXPECT_EQ(ok.wait(), 0) << read_file(dir_ + "c.err");
  std::ofstream(dir_ + "model.fake") << "corrupt";
  Child bad({daemon_, "--config", dir_ + "server.yaml", "--check-config"}, dir_ + "c.out", dir_ + "c.err");
  EXPECT_EQ(bad.wait(), 2);
  EXPECT_NE(read_file(dir_ + "c.err").find("model.fake"), std::string::npos);
  Child missing({daemon_, "--config", dir_ + "nope.yaml", "--check-config"}, dir_ + "c.out", dir_ + "c.err");
  EXPECT_EQ(missing.wait(), 2);
  EXPECT_NE(read_file(dir_ + "c.err").find("nope.yaml"), std::string::npos);
}

TEST_F(E2e, CheckConfigRejectsWhatWouldFailAtStartUp) {
  // lcm.url: bogus://x passed --check-config and failed only when the daemon ran.
  write_config();
  std::string text = read_file(dir_ + "server.yaml");
  text.replace(text.find("udpm://239.255.76.67:7667?ttl=0"), 31, "bogus://x");
  std::ofstream(dir_ + "server.yaml") << text;
  Child url({daemon_, "--config", dir_ + "server.yaml", "--check-config"}, dir_ + "c.out", dir_ + "c.err");
  EXPECT_EQ(url.wait(), 2);
  EXPECT_NE(read_file(dir_ + "c.err").find("server.yaml: lcm.url: unknown provider 'bogus'"),
            std::string::npos)
      << read_file(dir_ + "c.err");
  // A replay whose log has no rows for a configured site: an error at start-up naming the site (it
  // used to publish nothing forever, logging only missing_mask=0xe).
  std::ofstream(dir_ + "log.csv")
      << "utime,site,yaw,pitch,roll\n1000,left_wrist,0,0.1,0\n2000,left_wrist,0,0.1,0\n";
  std::ofstream(dir_ + "server.yaml")
      << "model: model.fake\nsites: [left_wrist, right_wrist, left_shin, right_shin]\nsensors:\n"
         "  - { type: replay, sites: [left_wrist, right_wrist, left_shin, right_shin], path: log.csv }\n";
  Child replay({daemon_, "--config", dir_ + "server.yaml", "--check-config"}, dir_ + "c.out", dir_ + "c.err");
  EXPECT_EQ(replay.wait(), 2);
  EXPECT_NE(read_file(dir_ + "c.err")
                .find("log.csv: no rows for site 'right_wrist' (the log has sites left_wrist)"),
            std::string::npos)
      << read_file(dir_ + "c.err");
}

TEST_F(E2e, ReplayThatEndsIsLoggedAndTheDaemonExits) {
  std::ofstream log_csv(dir_ + "log.csv");
  log_csv << "utime,site,yaw,pitch,roll\n";
  for (int i = 0; i < 30; ++i)  // 0.3 s of log
    for (const auto& site : kSites) log_csv << 1'000'000 + 10'000 * i << "," << site << ",0,0.1,0.2\n";
  log_csv.close();
  std::ofstream(dir_ + "server.yaml")
      << "model: model.fake\nsites: [left_wrist, right_wrist, left_shin, right_shin]\nsensors:\n"
         "  - { type: replay, sites: [left_wrist, right_wrist, left_shin, right_shin], path: log.csv }\n"
         "lcm: { url: \"udpm://239.255.76.67:7667?ttl=0\" }\n";
  Child d({daemon_, "--config", dir_ + "server.yaml"}, dir_ + "daemon.out", dir_ + "daemon.err");
  EXPECT_EQ(d.wait(10.0), 0) << log();
  EXPECT_EQ(count_of(log(), "replay_finished sensor=replay:" + dir_ + "log.csv packets=120"), 1) << log();
  EXPECT_EQ(count_of(log(), "inputs_ended action=shutdown"), 1) << log();
}

TEST_F(E2e, RelativeTtyPathsFollowTheConfigFileNotTheWorkingDirectory) {
  // The links are dir_/imuN; the config names them relative to itself, the daemon runs elsewhere.
  std::ofstream c(dir_ + "server.yaml");
  c << "model: model.fake\nsites: [left_wrist, right_wrist, left_shin, right_shin]\nsensors:\n";
  for (std::size_t k = 0; k < kSites.size(); ++k)
    c << "  - { type: rvc_tty, site: " << kSites[k] << ", path: imu" << k << " }\n";
  c << "lcm: { url: \"udpm://239.255.76.67:7667?ttl=0\" }\n";
  c.close();
  ASSERT_EQ(sensors_[0]->link(), dir_ + "imu0");
  const std::string cwd = std::filesystem::current_path().string();
  ASSERT_NE(::chdir("/"), -1);
  start();
  ASSERT_NE(::chdir(cwd.c_str()), -1);  // the daemon has started in "/"
  ASSERT_TRUE(wait_more_poses(20)) << log();
  EXPECT_EQ(count_of(log(), "sensor_unavailable"), 0) << log();
  EXPECT_EQ(stop_daemon(), 0);
}

}  // namespace
