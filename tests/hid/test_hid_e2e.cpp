// End to end, across processes: a fake-hidapi body hub (scripted: 4 sites, paced at 250 reports/s)
// → the poseserver executable (poseserver_hid_fake: the real CLI and daemon, fake hidapi, fake
// estimator) → UDP multicast LCM → this process as subscriber. Runs inside a private network
// namespace (ctest wraps it in `unshare -rn`); refuses to run in the host namespace.
// Checks: every scripted report becomes one frame whose angles are the report's; every pose equals
// the offline estimator's output for its frame; SIGTERM ends the daemon with exit code 0.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "hid_daemon_support.hpp"
#include "imupose/angles.hpp"
#include "imupose/hub_report.hpp"

#ifndef POSESERVER_HID_FAKE
#error "POSESERVER_HID_FAKE (path of the poseserver_hid_fake executable) must be defined"
#endif

namespace {

using namespace imupose;

bool in_private_netns() {
  // The private namespace of the ctest wrapper has only "lo" (no other interface).
  std::ifstream dev("/proc/net/dev");
  std::string line;
  int interfaces = 0;
  bool only_lo = true;
  while (std::getline(dev, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    ++interfaces;
    const auto name = line.substr(line.find_first_not_of(' '), colon - line.find_first_not_of(' '));
    if (name != "lo") only_lo = false;
  }
  return interfaces >= 1 && only_lo;
}

using test::test_motion;
using test::to_hex;

TEST(HidEndToEnd, HubThroughPoseserverToLcmSubscriber) {
  if (!in_private_netns())
    GTEST_SKIP() << "not in a private network namespace (run through ctest, which uses unshare -rn)";
  const std::string dir = testing::TempDir() + "imupose_hid_e2e_" + std::to_string(getpid()) + "/";
  ASSERT_EQ(system(("mkdir -p " + dir).c_str()), 0);
  test::write_fake_model(dir + "model.fake", 4);
  // Channel k of the hub is worn on site channel_site[k] of the model's list.
  const int channel_site[4] = {3, 0, 1, 2};
  const int reports = 300;
  std::vector<HubReport> sent(reports);
  {
    std::ofstream script(dir + "hid.script");
    script << "device /dev/hidraw4 1209 0003 HUB1 ff00 0001 0 " << to_hex(hub_report_descriptor(4)) << "\n";
    script << "rate /dev/hidraw4 250\n";
    for (int i = 0; i < reports; ++i) {
      HubReport& r = sent[static_cast<std::size_t>(i)];
      r.site_count = 4;
      r.sequence = static_cast<std::uint16_t>(i);
      for (std::size_t k = 0; k < 4; ++k) {
        const Eigen::Vector3d t = test_motion(channel_site[k], i);
        const Eigen::Quaterniond q = ypr_to_quaternion(t(0), t(1), t(2));
        r.sites[k].set_quaternion(q.w(), q.x(), q.y(), q.z());
        // Channel 0 is sampled last (newest), so a master-triggered frame holds the whole report.
        r.sites[k].timestamp_us =
            4000U * static_cast<std::uint32_t>(i) + 1000U - 100U * static_cast<std::uint32_t>(k);
        r.sites[k].status = hub::kSitePresent | hub::kSiteFresh;
      }
      script << "input /dev/hidraw4 " << to_hex(encode_hub_report(r)) << "\n";
    }
  }
  std::ofstream(dir + "server.yaml") << "model: model.fake\nsites: [lforearm, rforearm, head, pelvis]\n"
                                     << "sensors:\n  - { type: hid, kind: hub, sites: [pelvis, lforearm, "
                                        "rforearm, head], vid: 0x1209, pid: 0x0003,"
                                        " report_interval_ms: 4 }\n"
                                     << "output: { trigger: master, master_site: pelvis }\n"
                                     << "lcm: { url: \"udpm://239.255.76.67:7667?ttl=0\" }\n";

  lcm::LCM lcm("udpm://239.255.76.67:7667?ttl=0");
  ASSERT_TRUE(lcm.good());
  test::PoseCollector got;
  got.subscribe(lcm);

  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    setenv("IMUPOSE_FAKE_HID_SCRIPT", (dir + "hid.script").c_str(), 1);
    const std::string cfg = dir + "server.yaml";
    execl(POSESERVER_HID_FAKE, POSESERVER_HID_FAKE, "--config", cfg.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Bounded wait for the scripted stream (1.2 s at 250 reports/s), not a timing assertion.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (got.poses.size() < static_cast<std::size_t>(reports) &&
         std::chrono::steady_clock::now() < deadline) {
    lcm.handleTimeout(100);
    int status = 0;
    if (waitpid(child, &status, WNOHANG) == child) FAIL() << "poseserver exited early, status " << status;
  }
  while (lcm.handleTimeout(200) > 0) {
  }
  kill(child, SIGTERM);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);

  ASSERT_EQ(got.frames.size(), static_cast<std::size_t>(reports));
  test::expect_poses_equal_offline(got, 4);
  for (std::size_t i = 0; i < got.frames.size(); ++i) {
    const auto& f = got.frames[i];
    const Eigen::Matrix3Xd ypr = test::frame_ypr(f);
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d t = test_motion(channel_site[k], static_cast<int>(i));
      for (int a = 0; a < 3; ++a)
        ASSERT_NEAR(ypr(a, channel_site[k]), t(a), 1e-3) << "frame " << i << " channel " << k;
      // Hub clock → host time: channel k is 100·k µs older than channel 0.
      ASSERT_EQ(f.sample_utime[channel_site[0]] - f.sample_utime[channel_site[k]], 100 * k);
    }
  }
  (void)system(("rm -rf " + dir).c_str());
}

}  // namespace
