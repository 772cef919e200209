// End to end, across processes: a fake-hidapi body hub (scripted: 4 sites, paced at 250 reports/s)
// → the poseserver executable (poseserver_hid_fake: the real CLI and daemon, fake hidapi) → UDP
// multicast LCM → this process as subscriber. Runs inside a private network namespace (ctest wraps
// it in `unshare -rn`); skips in the host namespace.
// Checks: every scripted report becomes one frame whose angles and sample times are the report's;
// every pose equals the offline estimator's output for its frame, with the fake estimator and with a
// real model file (GP per activity + SVM, imupose::Estimator offline); SIGTERM ends the daemon (exit 0).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "imupose/core/angles.hpp"
#include "imupose/learn/estimator.hpp"
#include "imupose/sensors/hub_report.hpp"
#include "support/hid_daemon_support.hpp"
#include "support/test_model.hpp"

#ifndef POSESERVER_HID_FAKE
#error "POSESERVER_HID_FAKE (path of the poseserver_hid_fake executable) must be defined"
#endif

namespace {

using namespace imupose;
using test::test_motion;

bool in_private_netns() {
  // The private namespace of the ctest wrapper has only "lo".
  std::ifstream dev("/proc/net/dev");
  std::string line;
  int interfaces = 0;
  bool only_lo = true;
  while (std::getline(dev, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    ++interfaces;
    const auto start = line.find_first_not_of(' ');
    if (line.substr(start, colon - start) != "lo") only_lo = false;
  }
  return interfaces >= 1 && only_lo;
}

// Channel k of the hub is worn on site kChannelSite[k] of the model's list [lforearm, rforearm, head,
// pelvis].
constexpr int kChannelSite[4] = {3, 0, 1, 2};
constexpr int kReports = 300;

class HidEndToEnd : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!in_private_netns())
      GTEST_SKIP() << "not in a private network namespace (run through ctest: unshare -rn)";
    dir_ = testing::TempDir() + "imupose_hid_e2e_" + std::to_string(getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name() + "/";
    ASSERT_EQ(system(("mkdir -p " + dir_).c_str()), 0);
  }
  void TearDown() override {
    if (!dir_.empty()) (void)system(("rm -rf " + dir_).c_str());
  }

  /// Scripts the hub, runs poseserver_hid_fake with `model`, collects what it publishes, stops it.
  void run_daemon(const std::string& model) {
    {
      std::ofstream script(dir_ + "hid.script");
      script << "device /dev/hidraw4 1209 0003 HUB1 ff00 0001 0 " << test::to_hex(hub_report_descriptor(4))
             << "\n";
      script << "rate /dev/hidraw4 250\n";
      for (int i = 0; i < kReports; ++i) {
        HubReport r;
        r.site_count = 4;
        r.sequence = static_cast<std::uint16_t>(i);
        for (std::size_t k = 0; k < 4; ++k) {
          const Eigen::Vector3d t = test_motion(kChannelSite[k], i);
          const Eigen::Quaterniond q = ypr_to_quaternion(t(0), t(1), t(2));
          r.sites[k].set_quaternion(q.w(), q.x(), q.y(), q.z());
          // Channel 0 is sampled last (newest), so a master-triggered frame holds the whole report.
          r.sites[k].timestamp_us =
              4000U * static_cast<std::uint32_t>(i) + 1000U - 100U * static_cast<std::uint32_t>(k);
          r.sites[k].status = hub::kSitePresent | hub::kSiteFresh;
        }
        script << "input /dev/hidraw4 " << test::to_hex(encode_hub_report(r)) << "\n";
      }
    }
    std::ofstream(dir_ + "server.yaml")
        << "model: " << model << "\nsites: [lforearm, rforearm, head, pelvis]\nsensors:\n"
        << "  - { type: hid, kind: hub, sites: [pelvis, lforearm, rforearm, head], vid: 0x1209, pid: 0x0003,"
           " report_interval_ms: 4 }\n"
        << "output: { trigger: master, master_site: pelvis }\n"
        << "lcm: { url: \"udpm://239.255.76.67:7667?ttl=0\" }\n";

    lcm::LCM lcm("udpm://239.255.76.67:7667?ttl=0");
    ASSERT_TRUE(lcm.good());
    got_.subscribe(lcm);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      setenv("IMUPOSE_FAKE_HID_SCRIPT", (dir_ + "hid.script").c_str(), 1);
      const std::string cfg = dir_ + "server.yaml";
      execl(POSESERVER_HID_FAKE, POSESERVER_HID_FAKE, "--config", cfg.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    // Bounded wait for the scripted stream (1.2 s at 250 reports/s), not a timing assertion.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    bool exited = false;
    while (got_.poses.size() < static_cast<std::size_t>(kReports) &&
           std::chrono::steady_clock::now() < deadline) {
      lcm.handleTimeout(100);
      int status = 0;
      if (waitpid(child, &status, WNOHANG) == child) {
        exited = true;
        ADD_FAILURE() << "poseserver exited early, status " << status;
        break;
      }
    }
    while (lcm.handleTimeout(200) > 0) {
    }
    if (exited) return;
    kill(child, SIGTERM);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
  }

  /// One frame per report, angles within Q14 quantisation, sample times from the hub clock.
  void expect_frames_are_the_reports() {
    ASSERT_EQ(got_.frames.size(), static_cast<std::size_t>(kReports));
    for (std::size_t i = 0; i < got_.frames.size(); ++i) {
      const auto& f = got_.frames[i];
      const Eigen::Matrix3Xd ypr = test::frame_ypr(f);
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d t = test_motion(kChannelSite[k], static_cast<int>(i));
        for (int a = 0; a < 3; ++a)
          ASSERT_NEAR(ypr(a, kChannelSite[k]), t(a), 1e-3) << "frame " << i << " channel " << k;
        // Hub clock → host time: channel k is 100·k µs older than channel 0.
        ASSERT_EQ(f.sample_utime[kChannelSite[0]] - f.sample_utime[kChannelSite[k]], 100 * k);
      }
    }
  }

  /// Reported, not asserted (no timed tests): the daemon's receive → publish latency per pose.
  void print_latency(const char* what) const {
    std::vector<int> lat;
    for (const auto& p : got_.poses) lat.push_back(p.latency_us);
    std::sort(lat.begin(), lat.end());
    if (lat.empty()) return;
    std::cout << "[note] daemon latency (HID receive -> publish), " << what << ": p50 " << lat[lat.size() / 2]
              << " us, p99 " << lat[lat.size() * 99 / 100] << " us over " << lat.size() << " poses\n";
  }

  std::string dir_;
  test::PoseCollector got_;
};

TEST_F(HidEndToEnd, HubThroughPoseserverToLcmSubscriber) {
  test::write_fake_model(dir_ + "model.fake", 4);
  run_daemon("model.fake");
  expect_frames_are_the_reports();
  test::expect_poses_equal_offline(got_, 4);
  print_latency("fake estimator");
}

TEST_F(HidEndToEnd, RealModelPosesEqualOfflineEstimator) {
  // A real model file through the library API (tests/e2e/test_model.hpp: GP per activity + SVM, gravity
  // features, 35 joints) trained on the same motion, then imupose::Estimator offline over the frames.
  std::vector<Eigen::MatrixX3d> tracks(4, Eigen::MatrixX3d(kReports, 3));
  for (int s = 0; s < 4; ++s)
    for (int i = 0; i < kReports; ++i)
      tracks[static_cast<std::size_t>(s)].row(i) = test_motion(s, i).transpose();
  e2e::TestModelSpec spec;
  spec.sites = {"lforearm", "rforearm", "head", "pelvis"};
  spec.frames_per_activity = 120;
  save_model(e2e::make_test_model(tracks, spec), dir_ + "model.imp");
  run_daemon("model.imp");
  expect_frames_are_the_reports();
  ASSERT_EQ(got_.poses.size(), got_.frames.size());
  const Model loaded = load_model(dir_ + "model.imp");
  EstimatorOptions opt;
  opt.variance = true;
  Estimator offline(loaded.activities, loaded.classifier, loaded.window.value_or(WindowSettings{}), opt);
  SensorFeatures features(spec.rep, 4);
  Eigen::VectorXd x(features.dimension());
  for (std::size_t k = 0; k < got_.poses.size(); ++k) {
    const auto& p = got_.poses[k];
    ASSERT_EQ(p.seq, static_cast<std::int64_t>(k)) << "a pose was lost: the window state would differ";
    features.compute(test::frame_ypr(got_.frames[k]), x);
    ASSERT_TRUE(offline.update(x));
    ASSERT_EQ(p.num_joints, 35);
    for (int j = 0; j < 35; ++j)
      ASSERT_EQ(p.joint_angles[static_cast<std::size_t>(j)], offline.mean()(j))
          << "frame " << k << " joint " << j;
    ASSERT_EQ(p.variance[0], offline.variance()) << "frame " << k;
    ASSERT_EQ(p.frame_class, offline.frame_class());
    ASSERT_EQ(p.window_class, offline.window_class());
  }
  print_latency("real model (2 GPs, M=120, + SVM)");
}

}  // namespace
