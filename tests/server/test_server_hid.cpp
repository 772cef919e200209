// The daemon in-process with HID inputs over the fake hidapi: four HID Sensor devices (two Inclinometer
// 3D, two Device Orientation) or one body hub → poseserver's loop → pose_t/sensor_frame_t on memq://.
// Checks: the published sensor frames carry the angles the devices sent; every pose equals the
// offline (fake) estimator's output for that frame; a HID device unplugged and replugged is re-opened
// with backoff while frames keep coming. No timed test: a manual clock, one loop round per report set.
#include <gtest/gtest.h>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "fakes/fake_hidapi.hpp"
#include "fakes/hid_descriptor_builder.hpp"
#include "imupose/core/angles.hpp"
#include "imupose/sensors/hid_descriptor.hpp"
#include "imupose/sensors/hub_report.hpp"
#include "sensors/hid/hid_source_factory.hpp"
#include "server/server.hpp"
#include "support/hid_daemon_support.hpp"

namespace {

using namespace imupose;
using namespace imupose::server;
using sensors::ManualClock;

using test::test_motion;

std::uint8_t byte_of(std::int64_t v, int b) {
  return static_cast<std::uint8_t>((static_cast<std::uint64_t>(v) >> (8 * b)) & 0xFFU);
}

// Inclinometer report (exponent -2, degrees): returns the ypr the device actually encodes (quantised).
std::vector<std::uint8_t> tilt_report(const Eigen::Vector3d& ypr, Eigen::Vector3d& encoded) {
  const long x = std::lround(rad_to_deg(ypr(2)) * 100);  // roll = tilt X
  const long y = std::lround(rad_to_deg(ypr(1)) * 100);  // pitch = tilt Y
  const long z = std::lround(rad_to_deg(ypr(0)) * 100);  // yaw = tilt Z
  encoded =
      Eigen::Vector3d(deg_to_rad(static_cast<double>(z) / 100.0), deg_to_rad(static_cast<double>(y) / 100.0),
                      deg_to_rad(static_cast<double>(x) / 100.0));
  return {1, 2, 1, byte_of(x, 0), byte_of(x, 1), byte_of(y, 0), byte_of(y, 1), byte_of(z, 0), byte_of(z, 1)};
}

// Device Orientation report (exponent -4), HID order X, Y, Z, W.
std::vector<std::uint8_t> quaternion_report(const Eigen::Vector3d& ypr) {
  const Eigen::Quaterniond q = ypr_to_quaternion(ypr(0), ypr(1), ypr(2));
  std::vector<std::uint8_t> r{2, 2, 1};
  for (double v : {q.x(), q.y(), q.z(), q.w()}) {
    const long raw = std::lround(v * 1e4);
    r.push_back(byte_of(raw, 0));
    r.push_back(byte_of(raw, 1));
  }
  return r;
}

class HidServer : public ::testing::Test {
 protected:
  void SetUp() override {
    fake_hid::reset();
    dir_ = testing::TempDir() + "imupose_hid_server_" + std::to_string(getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name() + "/";
    ASSERT_EQ(system(("mkdir -p " + dir_).c_str()), 0);
    test::write_fake_model(dir_ + "model.fake", 4);
    lcm_ = std::make_shared<lcm::LCM>("memq://");
    ASSERT_TRUE(lcm_->good());
    got_.subscribe(*lcm_);
    log_ = std::make_shared<std::ostringstream>();
    logger_ =
        std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::ostream_sink_mt>(*log_));
  }
  void TearDown() override { (void)system(("rm -rf " + dir_).c_str()); }

  void add(const char* path, std::uint16_t pid, const wchar_t* serial, std::vector<std::uint8_t> desc) {
    fake_hid::FakeDevice d;
    d.path = path;
    d.vendor_id = 0x1209;
    d.product_id = pid;
    d.serial_number = serial;
    // hidraw enumerates the top-level collection's usage.
    const std::uint32_t top = HidDescriptor::parse(desc).top_level_usage();
    d.usage_page = static_cast<std::uint16_t>(top >> 16U);
    d.usage = static_cast<std::uint16_t>(top & 0xFFFFU);
    d.report_descriptor = std::move(desc);
    fake_hid::add_device(d);
  }
  void write_config(const std::string& sensors) {
    std::ofstream(dir_ + "server.yaml") << "model: model.fake\nsites: [lforearm, rforearm, head, pelvis]\n"
                                        << "sensors:\n"
                                        << sensors << "output: { trigger: master, master_site: pelvis }\n";
  }
  ServerOptions options() {
    ServerOptions o = test::fake_server_options(clock_, logger_, lcm_);
    o.source_factories.merge(sensors::hid::hid_source_factories());
    return o;
  }
  void pump(Server& s) {
    s.run_once(0);
    while (lcm_->handleTimeout(0) > 0) {
    }
  }
  std::string dir_;
  ManualClock clock_{6'000'000'000};
  std::shared_ptr<lcm::LCM> lcm_;
  test::PoseCollector got_;
  std::shared_ptr<std::ostringstream> log_;
  std::shared_ptr<spdlog::logger> logger_;
};

TEST_F(HidServer, FourHidSensorSitesToPosesWithUnplugAndReplug) {
  add("/dev/hidraw0", 1, L"INC1", fake_hid::inclinometer_3d_descriptor(1, -2));
  add("/dev/hidraw1", 2, L"ORI1", fake_hid::device_orientation_descriptor(2, -4));
  add("/dev/hidraw2", 1, L"INC2", fake_hid::inclinometer_3d_descriptor(1, -2));
  add("/dev/hidraw3", 2, L"ORI2", fake_hid::device_orientation_descriptor(2, -4));
  // Unquoted 0x1209 reaches the HID factory as the decimal text "4617"; pid quoted stays hex.
  write_config(
      "  - { type: hid, site: lforearm, vid: 0x1209, pid: \"0001\", serial: INC1, report_interval_ms: 10 }\n"
      "  - { type: hid, site: rforearm, vid: 0x1209, serial: ORI1 }\n"
      "  - { type: hid, site: head, serial: INC2 }\n"
      "  - { type: hid, site: pelvis, usage_page: 0x20, usage: 0x8a, serial: ORI2 }\n");
  Server s(dir_ + "server.yaml", options());
  s.open_sources();
  ASSERT_EQ(fake_hid::open_handles("/dev/hidraw0"), 1);
  ASSERT_EQ(fake_hid::sent_feature_reports("/dev/hidraw0").size(), 1U);  // interval + power configured
  EXPECT_EQ(fake_hid::sent_feature_reports("/dev/hidraw0")[0][5], 10);
  const char* paths[4] = {"/dev/hidraw0", "/dev/hidraw1", "/dev/hidraw2", "/dev/hidraw3"};
  const int rounds = 60;
  std::vector<std::array<Eigen::Vector3d, 4>> sent(rounds);
  std::vector<std::int64_t> round_time(rounds);
  for (int i = 0; i < rounds; ++i) {
    clock_.advance(10'000);
    round_time[static_cast<std::size_t>(i)] = clock_.now_us();
    if (i == 20) fake_hid::disconnect(paths[1]);
    if (i == 32) fake_hid::reconnect(paths[1]);
    for (int site = 0; site < 4; ++site) {
      Eigen::Vector3d& expect = sent[static_cast<std::size_t>(i)][static_cast<std::size_t>(site)];
      const Eigen::Vector3d truth = test_motion(site, i);
      if (site % 2 == 0) {
        fake_hid::queue_input(paths[site], tilt_report(truth, expect));
      } else {
        fake_hid::queue_input(paths[site], quaternion_report(truth));
        expect = truth;
      }
    }
    pump(s);
  }
  // Master (pelvis) sample each round → one frame per round.
  ASSERT_EQ(got_.frames.size(), static_cast<std::size_t>(rounds)) << log_->str();
  test::expect_poses_equal_offline(got_, 4);
  std::size_t rforearm_degraded = 0;
  for (int i = 0; i < rounds; ++i) {
    const auto& f = got_.frames[static_cast<std::size_t>(i)];
    ASSERT_EQ(f.num_sites, 4);
    for (int site = 0; site < 4; ++site) {
      if (site == 1 && i >= 20 && f.sample_utime[1] != round_time[static_cast<std::size_t>(i)])
        continue;  // held
      const auto& e = sent[static_cast<std::size_t>(i)][static_cast<std::size_t>(site)];
      const double tol = site % 2 == 0 ? 1e-12 : 5e-4;  // inclinometer: exact; quaternion: 1e-4 quantisation
      EXPECT_NEAR(f.yaw[site], e(0), tol) << "round " << i << " site " << site;
      EXPECT_NEAR(f.pitch[site], e(1), tol) << "round " << i << " site " << site;
      EXPECT_NEAR(f.roll[site], e(2), tol) << "round " << i << " site " << site;
      EXPECT_EQ(f.sample_utime[site], round_time[static_cast<std::size_t>(i)]);
    }
    if ((got_.poses[static_cast<std::size_t>(i)].degraded_sites & 0b10) != 0) ++rforearm_degraded;
  }
  // Unplugged at round 20, replugged at 32: re-opened after the 100 ms backoff, fresh again by the end.
  EXPECT_GT(rforearm_degraded, 5U);
  EXPECT_EQ(got_.frames.back().sample_utime[1], round_time.back());
  EXPECT_EQ(got_.frames[25].sample_utime[1], round_time[19]);  // held from before the unplug
  EXPECT_EQ(fake_hid::open_count(paths[1]), 2);
  EXPECT_EQ(fake_hid::unenumerated_opens(), 0);
  EXPECT_EQ(fake_hid::nonzero_timeout_reads(), 0);
  EXPECT_NE(log_->str().find("sensor_lost"), std::string::npos);
}

TEST_F(HidServer, OneHubServesFourSitesInConfiguredOrder) {
  add("/dev/hidraw5", 3, L"HUB1", hub_report_descriptor(4));
  // Hub channels 0..3 are worn on pelvis, head, lforearm, rforearm (not the model's site order).
  write_config(
      "  - { type: hid, kind: hub, sites: [pelvis, head, lforearm, rforearm], vid: 0x1209, pid: 0x0003 }\n");
  Server s(dir_ + "server.yaml", options());
  s.open_sources();
  ASSERT_EQ(fake_hid::sent_feature_reports("/dev/hidraw5").size(), 1U);
  const int model_site_of_channel[4] = {3, 2, 0, 1};
  const int rounds = 40;
  std::vector<std::int64_t> round_time(rounds);
  for (int i = 0; i < rounds; ++i) {
    clock_.advance(2'500);
    round_time[static_cast<std::size_t>(i)] = clock_.now_us();
    HubReport r;
    r.site_count = 4;
    r.sequence = static_cast<std::uint16_t>(i);
    for (std::size_t k = 0; k < 4; ++k) {
      const Eigen::Vector3d truth = test_motion(model_site_of_channel[k], i);
      const Eigen::Quaterniond q = ypr_to_quaternion(truth(0), truth(1), truth(2));
      r.sites[k].set_quaternion(q.w(), q.x(), q.y(), q.z());
      r.sites[k].timestamp_us =
          1'000'000U + 2'500U * static_cast<std::uint32_t>(i) - 200U * static_cast<std::uint32_t>(k);
      r.sites[k].status = hub::kSitePresent | hub::kSiteFresh;
    }
    fake_hid::queue_input("/dev/hidraw5", encode_hub_report(r));
    pump(s);
  }
  ASSERT_EQ(got_.frames.size(), static_cast<std::size_t>(rounds));  // master pelvis = channel 0
  test::expect_poses_equal_offline(got_, 4);
  for (int i = 0; i < rounds; ++i) {
    const auto& f = got_.frames[static_cast<std::size_t>(i)];
    for (int k = 0; k < 4; ++k) {
      const int site = model_site_of_channel[k];
      const Eigen::Vector3d truth = test_motion(site, i);
      EXPECT_NEAR(f.yaw[site], truth(0), 1e-3) << "round " << i << " channel " << k;
      EXPECT_NEAR(f.pitch[site], truth(1), 1e-3);
      EXPECT_NEAR(f.roll[site], truth(2), 1e-3);
      // Channel 0 is the newest sample (receive time); channel k was taken 200·k µs before it.
      EXPECT_EQ(f.sample_utime[site], round_time[static_cast<std::size_t>(i)] - 200 * k);
    }
  }
}

}  // namespace
