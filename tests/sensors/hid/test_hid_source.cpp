// HidSource against the fake hidapi: selection (only enumerated paths), configuration feature reports,
// reports → ypr, mismatching reports counted, disconnect → kLost → re-open, the hub, config parsing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "fakes/fake_hidapi.hpp"
#include "fakes/hid_descriptor_builder.hpp"
#include "imupose/core/angles.hpp"
#include "imupose/sensors/hub_report.hpp"
#include "sensors/clock.hpp"
#include "sensors/hid/hid_devices.hpp"
#include "sensors/hid/hid_source.hpp"
#include "support/hid_sensor_examples.hpp"

namespace imupose::sensors::hid {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

constexpr const char* kIncl = "/dev/hidraw0";
constexpr const char* kIncl2 = "/dev/hidraw2";
constexpr const char* kOrient = "/dev/hidraw1";
constexpr const char* kHub = "/dev/hidraw3";

fake_hid::FakeDevice device(const char* path, std::uint16_t pid, const wchar_t* serial, std::uint16_t page,
                            std::uint16_t usage, std::vector<std::uint8_t> desc) {
  fake_hid::FakeDevice d;
  d.path = path;
  d.vendor_id = 0x1209;
  d.product_id = pid;
  d.serial_number = serial;
  d.usage_page = page;
  d.usage = usage;
  d.report_descriptor = std::move(desc);
  return d;
}

class HidSourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fake_hid::reset();
    fake_hid::add_device(
        device(kIncl, 0x0001, L"INC1", 0x20, 0x01, fake_hid::inclinometer_3d_descriptor(1, -2)));
    fake_hid::add_device(
        device(kIncl2, 0x0001, L"INC2", 0x20, 0x01, fake_hid::inclinometer_3d_descriptor(1, -2)));
    fake_hid::add_device(
        device(kOrient, 0x0002, L"ORI1", 0x20, 0x8A, fake_hid::device_orientation_descriptor(2, -4)));
    fake_hid::add_device(
        device(kHub, 0x0003, L"HUB1", hub::kUsagePage, hub::kUsage, hub_report_descriptor(4)));
  }
  HidSourceConfig config(int site = 3) {
    HidSourceConfig c;
    c.sites = {site};
    c.clock = &clock_;
    return c;
  }
  static std::vector<std::uint8_t> tilt_report(std::int16_t x, std::int16_t y, std::int16_t z) {
    auto le = [](std::int16_t v, int byte) {
      return static_cast<std::uint8_t>((static_cast<std::uint16_t>(v) >> (8 * byte)) & 0xFF);
    };
    return {1, 2, 1, le(x, 0), le(x, 1), le(y, 0), le(y, 1), le(z, 0), le(z, 1)};
  }
  ManualClock clock_{1700000000000000};
};

TEST_F(HidSourceTest, AmbiguousSelectorIsRefusedNarrowOneOpensThatDevice) {
  HidSourceConfig c = config();
  c.selector.vendor_id = 0x1209;
  c.selector.product_id = 0x0001;
  HidSource ambiguous(c);
  try {
    ambiguous.open();
    FAIL() << "expected DeviceError";
  } catch (const DeviceError& e) {
    EXPECT_THAT(e.what(), HasSubstr("2 devices match (/dev/hidraw0, /dev/hidraw2)"));
  }
  c.selector.serial_number = "INC2";
  HidSource one(c);
  one.open();
  EXPECT_EQ(one.state(), SourceState::kOpen);
  EXPECT_EQ(one.open_info().device.path, kIncl2);
  EXPECT_EQ(one.fd(), -1);
  EXPECT_GT(one.poll_timeout_ms(), 0);
  EXPECT_EQ(fake_hid::open_handles(kIncl2), 1);
  EXPECT_EQ(fake_hid::open_handles(kIncl), 0);
  one.close();
  EXPECT_EQ(fake_hid::open_handles(kIncl2), 0);
}

TEST_F(HidSourceTest, EntriesSharingAPathAreOneDevice) {
  // hidapi 0.13 enumerates every top-level collection of a hidraw node as its own entry.
  fake_hid::FakeDevice combo =
      device("/dev/hidraw6", 0x0006, L"TWO", 0x20, 0x01, fake_hid::inclinometer_3d_descriptor());
  combo.more_usages = {{0x20, 0x8A}};
  fake_hid::add_device(combo);
  HidSourceConfig c = config();
  c.selector.serial_number = "TWO";
  EXPECT_EQ(select_hid_devices(c.selector, enumerate_hid_devices()).size(), 2U);
  HidSource s(c);
  s.open();
  EXPECT_EQ(s.open_info().device.path, "/dev/hidraw6");
  c.selector.usage = 0x8A;  // selecting by the second collection's usage finds the same node
  HidSource by_usage(c);
  by_usage.open();
  EXPECT_EQ(by_usage.open_info().device.path, "/dev/hidraw6");
  // The listing describes the node's descriptor once, under its first entry.
  fake_hid::reset();
  fake_hid::add_device(combo);
  const std::string text = format_hid_devices(enumerate_hid_devices(), default_descriptor_reader());
  const auto first = text.find("descriptor: ");
  ASSERT_NE(first, std::string::npos);
  EXPECT_EQ(text.find("descriptor: ", first + 1), std::string::npos) << text;
  EXPECT_LT(first, text.find("usage=0x008a"));
}

TEST_F(HidSourceTest, SelectsByUsageAndNeverOpensAnUnenumeratedPath) {
  HidSourceConfig c = config();
  c.selector.usage_page = 0x20;
  c.selector.usage = 0x8A;
  HidSource s(c);
  s.open();
  EXPECT_EQ(s.open_info().device.path, kOrient);
  EXPECT_EQ(s.open_info().sensor.kind, HidSensorLayout::Kind::kDeviceOrientation);

  HidSourceConfig bad = config();
  bad.selector.path = "/dev/hidraw9";
  HidSource missing(bad);
  EXPECT_THROW(missing.open(), DeviceError);
  EXPECT_EQ(fake_hid::unenumerated_opens(), 0);
}

TEST_F(HidSourceTest, WritesReportIntervalAndPowerStateKeepingOtherProperties) {
  // The device's current feature report: sensitivity 0x0102 in the last two bytes.
  fake_hid::set_feature_report(kIncl, {1, 0, 0, 0, 0, 100, 0, 0, 0, 0x02, 0x01});
  HidSourceConfig c = config();
  c.selector.serial_number = "INC1";
  c.report_interval_ms = 8;
  HidSource s(c);
  s.open();
  EXPECT_TRUE(s.open_info().configured);
  const auto sent = fake_hid::sent_feature_reports(kIncl);
  ASSERT_EQ(sent.size(), 1U);
  // id, connection type, reporting state = all events (1), power = D0 (1), sensor state, u32 interval 8 ms,
  // sensitivity kept.
  const std::vector<std::uint8_t> expected{1, 0, 1, 1, 0, 8, 0, 0, 0, 0x02, 0x01};
  EXPECT_EQ(sent[0], expected);
}

TEST_F(HidSourceTest, FeatureReportFailureFailsOpenAndClosesTheHandle) {
  fake_hid::fail_feature_reports(kOrient, true);
  HidSourceConfig c = config();
  c.selector.serial_number = "ORI1";
  HidSource s(c);
  try {
    s.open();
    FAIL() << "expected DeviceError";
  } catch (const DeviceError& e) {
    EXPECT_THAT(e.what(), HasSubstr("feature report 2"));
  }
  EXPECT_EQ(fake_hid::open_handles(kOrient), 0);
  EXPECT_EQ(s.state(), SourceState::kClosed);
}

TEST_F(HidSourceTest, InclinometerTiltBecomesYawPitchRoll) {
  HidSourceConfig c = config(2);
  c.selector.serial_number = "INC1";
  HidSource s(c);
  s.open();
  fake_hid::queue_input(kIncl, tilt_report(1000, -2000, 3000));  // 10°, -20°, 30°
  fake_hid::queue_input(kIncl, tilt_report(-18000, 4500, -100));
  std::vector<SiteSample> out;
  s.read_available(out);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out[0].site, 2);
  EXPECT_EQ(out[0].utime, clock_.now_us());
  EXPECT_NEAR(out[0].ypr(0), deg_to_rad(30.0), 1e-12);   // yaw = tilt Z
  EXPECT_NEAR(out[0].ypr(1), deg_to_rad(-20.0), 1e-12);  // pitch = tilt Y
  EXPECT_NEAR(out[0].ypr(2), deg_to_rad(10.0), 1e-12);   // roll = tilt X
  EXPECT_NEAR(out[1].ypr(0), deg_to_rad(-1.0), 1e-12);
  EXPECT_NEAR(out[1].ypr(1), deg_to_rad(45.0), 1e-12);
  EXPECT_NEAR(out[1].ypr(2), kPi, 1e-12);  // -180° wraps to +180°
  EXPECT_EQ(s.counters().packets, 2U);
  EXPECT_EQ(s.counters().bytes, 18U);
  EXPECT_EQ(fake_hid::nonzero_timeout_reads(), 0);  // never blocks the daemon loop
}

// The wake-up fd (a pipe standing in for the second hidraw file): the loop polls it instead of a timer,
// read_available drains it and reads the reports through hidapi, close() closes it. Without one (the
// fake's paths are not /dev/hidraw*) the source is polled every poll_timeout_ms.
TEST_F(HidSourceTest, WakeupFdReplacesPollingAndIsDrainedAndClosed) {
  HidSourceConfig polled = config(2);
  polled.selector.serial_number = "INC1";
  polled.poll_timeout_ms = 3;
  HidSource p(polled);
  p.open();
  EXPECT_EQ(p.fd(), -1);
  EXPECT_EQ(p.poll_timeout_ms(), 3);
  p.close();

  int pipe_fds[2] = {-1, -1};
  ASSERT_EQ(::pipe2(pipe_fds, O_NONBLOCK | O_CLOEXEC), 0);
  std::string opened;
  HidSourceConfig c = polled;
  c.wakeup_fd_opener = [&](const std::string& path) {
    opened = path;
    return pipe_fds[0];
  };
  HidSource s(c);
  s.open();
  EXPECT_EQ(opened, kIncl);  // the enumerated path
  EXPECT_EQ(s.fd(), pipe_fds[0]);
  EXPECT_EQ(s.poll_timeout_ms(), -1);  // no timer: the fd wakes the loop
  fake_hid::queue_input(kIncl, tilt_report(1000, -2000, 3000));
  const std::uint8_t wake[9] = {1, 2, 1, 0, 0, 0, 0, 0, 0};
  ASSERT_EQ(::write(pipe_fds[1], wake, sizeof wake), static_cast<ssize_t>(sizeof wake));
  pollfd pf{s.fd(), POLLIN, 0};
  ASSERT_EQ(::poll(&pf, 1, 0), 1);
  std::vector<SiteSample> out;
  s.read_available(out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_NEAR(out[0].ypr(2), deg_to_rad(10.0), 1e-12);
  EXPECT_EQ(::poll(&pf, 1, 0), 0);  // drained
  s.close();
  EXPECT_EQ(s.fd(), -1);
  EXPECT_EQ(::fcntl(pipe_fds[0], F_GETFD), -1);  // closed by the source
  ::close(pipe_fds[1]);
}

TEST_F(HidSourceTest, WindowsTiltAxesSwapPitchAndRoll) {
  HidSourceConfig c = config(2);
  c.selector.serial_number = "INC1";
  c.tilt_windows_axes = true;
  HidSource s(c);
  s.open();
  fake_hid::queue_input(kIncl, tilt_report(1000, -2000, 3000));
  std::vector<SiteSample> out;
  s.read_available(out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_NEAR(out[0].ypr(1), deg_to_rad(10.0), 1e-12);
  EXPECT_NEAR(out[0].ypr(2), deg_to_rad(-20.0), 1e-12);
}

TEST_F(HidSourceTest, DeviceOrientationQuaternionBecomesYawPitchRoll) {
  HidSourceConfig c = config(1);
  c.selector.serial_number = "ORI1";
  HidSource s(c);
  s.open();
  const Eigen::Quaterniond q = ypr_to_quaternion(0.7, -0.4, 1.2);
  auto le16 = [](double v, int byte) {
    const auto raw = static_cast<std::int16_t>(std::lround(v * 1e4));  // unit exponent -4
    return static_cast<std::uint8_t>((static_cast<std::uint16_t>(raw) >> (8 * byte)) & 0xFF);
  };
  std::vector<std::uint8_t> r{2, 2, 1};
  for (double v : {q.x(), q.y(), q.z(), q.w()}) {  // HID order X, Y, Z, W
    r.push_back(le16(v, 0));
    r.push_back(le16(v, 1));
  }
  fake_hid::queue_input(kOrient, r);
  std::vector<SiteSample> out;
  s.read_available(out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].site, 1);
  EXPECT_NEAR(out[0].ypr(0), 0.7, 5e-4);
  EXPECT_NEAR(out[0].ypr(1), -0.4, 5e-4);
  EXPECT_NEAR(out[0].ypr(2), 1.2, 5e-4);
}

TEST_F(HidSourceTest, ReportsNotMatchingTheDescriptorAreCountedAndSkipped) {
  HidSourceConfig c = config();
  c.selector.serial_number = "INC1";
  HidSource s(c);
  s.open();
  auto shorter = tilt_report(1, 2, 3);
  shorter.pop_back();
  auto longer = tilt_report(1, 2, 3);
  longer.push_back(0);
  auto unknown = tilt_report(1, 2, 3);
  unknown[0] = 7;  // no input report 7 in the descriptor
  fake_hid::queue_input(kIncl, shorter);
  fake_hid::queue_input(kIncl, longer);
  fake_hid::queue_input(kIncl, unknown);
  fake_hid::queue_input(kIncl, tilt_report(100, 200, 300));
  std::vector<SiteSample> out;
  s.read_available(out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_NEAR(out[0].ypr(0), deg_to_rad(3.0), 1e-12);
  EXPECT_EQ(s.counters().corrupt_packets, 3U);
  EXPECT_EQ(s.counters().packets, 1U);
  EXPECT_EQ(s.state(), SourceState::kOpen);
}

TEST_F(HidSourceTest, DisconnectGivesLostThenReopensAfterReconnect) {
  HidSourceConfig c = config();
  c.selector.serial_number = "INC1";
  HidSource s(c);
  s.open();
  fake_hid::disconnect(kIncl);
  std::vector<SiteSample> out;
  s.read_available(out);
  EXPECT_EQ(s.state(), SourceState::kLost);
  EXPECT_EQ(s.counters().read_errors, 1U);
  EXPECT_EQ(fake_hid::open_handles(kIncl), 0);
  s.read_available(out);  // lost: no further reads
  EXPECT_EQ(s.counters().read_errors, 1U);
  s.close();  // what the daemon does with a lost source before retrying
  EXPECT_EQ(s.state(), SourceState::kClosed);
  EXPECT_THROW(s.open(), DeviceError);  // gone from the enumeration: not opened at all
  EXPECT_EQ(fake_hid::unenumerated_opens(), 0);
  EXPECT_EQ(fake_hid::open_count(kIncl), 1);
  fake_hid::reconnect(kIncl);
  s.open();
  EXPECT_EQ(s.state(), SourceState::kOpen);
  EXPECT_EQ(s.counters().reconnects, 1U);
  EXPECT_EQ(fake_hid::sent_feature_reports(kIncl).size(), 2U);  // configured again
  fake_hid::queue_input(kIncl, tilt_report(0, 0, 4500));
  s.read_available(out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_NEAR(out[0].ypr(0), deg_to_rad(45.0), 1e-12);
}

TEST_F(HidSourceTest, MalformedDescriptorFailsOpenNamingTheItem) {
  fake_hid::add_device(
      device("/dev/hidraw7", 0x0007, L"BAD", 0x20, 0x01, {0x05, 0x20, 0x09, 0x86, 0xA1, 0x00, 0xB4}));
  HidSourceConfig c = config();
  c.selector.serial_number = "BAD";
  HidSource s(c);
  try {
    s.open();
    FAIL() << "expected DeviceError";
  } catch (const DeviceError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/dev/hidraw7"));
    EXPECT_THAT(e.what(), HasSubstr("at byte 6: Pop (0xB4)"));
  }
  EXPECT_EQ(fake_hid::open_count("/dev/hidraw7"), 0);
}

TEST_F(HidSourceTest, DescriptorWithoutOrientationSensorIsRefused) {
  fake_hid::add_device(
      device("/dev/hidraw8", 0x0008, L"MOUSE", 0x01, 0x02,
             {0x05, 0x01, 0x09, 0x02, 0xA1, 0x01, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02, 0xC0}));
  HidSourceConfig c = config();
  c.selector.serial_number = "MOUSE";
  HidSource s(c);
  try {
    s.open();
    FAIL() << "expected DeviceError";
  } catch (const DeviceError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no usable Inclinometer 3D (0x20:0x0086) or Device Orientation "
                                    "(0x20:0x008A) collection (it declares neither)"));
  }
}

TEST_F(HidSourceTest, RefusalNamesWhatTheOrientationCollectionLacks) {
  namespace ex = test::hid_examples;
  fake_hid::add_device(device("/dev/hidraw9", 0x0009, L"Q3", 0x20, 0x8A,
                              ex::cat({ex::sensor_begin(ex::kDeviceOrientation, 4),
                                       ex::sample_input_state_and_event(),
                                       ex::data_field_16(ex::kQuaternion, 3, 0x0E, ex::kArray),
                                       {0xC0}})));
  HidSourceConfig c = config();
  c.selector.serial_number = "Q3";
  HidSource s(c);
  try {
    s.open();
    FAIL() << "expected DeviceError";
  } catch (const DeviceError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("HID device /dev/hidraw9 (serial=Q3): its report descriptor has no usable"));
    EXPECT_THAT(e.what(),
                HasSubstr("; Device Orientation collection (0x20:0x008A) at descriptor byte 4: "
                          "quaternion field (0x20:0x0483) has report count 3, need 4 (input report 4"));
  }
  EXPECT_EQ(fake_hid::open_count("/dev/hidraw9"), 0);
}

TEST_F(HidSourceTest, OneBasedSelectorsAndIntervalClampedToTheDeviceMinimum) {
  // Selectors numbered from Logical Minimum 1; report interval accepted from 10 ms up.
  namespace ex = test::hid_examples;
  const char* path = "/dev/hidraw11";
  fake_hid::add_device(device(path, 0x000B, L"ONE", 0x20, 0x8A,
                              ex::cat({ex::sensor_begin(ex::kDeviceOrientation, 6),
                                       ex::sample_features(1, 10),
                                       ex::sample_input_state_and_event(),
                                       ex::data_field_16(ex::kQuaternion, 4, 0x0C, ex::kVariable),
                                       {0xC0}})));
  HidSourceConfig c = config();
  c.selector.serial_number = "ONE";
  c.report_interval_ms = 2;
  HidSource s(c);
  s.open();
  EXPECT_EQ(s.open_info().sensor.report_all.value, 2);  // "all events" is the 2nd enumerator: 1 + 1
  EXPECT_EQ(s.open_info().sensor.power_full.value, 2);  // D0 likewise
  const auto sent = fake_hid::sent_feature_reports(path);
  ASSERT_EQ(sent.size(), 1U);
  // id 6, connection type, reporting state 2, power state 2, sensor state, interval 10 (not 2), sensitivity.
  EXPECT_EQ(sent[0], (std::vector<std::uint8_t>{6, 0, 2, 2, 0, 10, 0, 0, 0, 0, 0}));
}

TEST_F(HidSourceTest, PublishedArrayQuaternionSampleStreamsAndIsConfigured) {
  // The HID Sensors Usages Device Orientation sample (no report ids, quaternion Data,Array,Abs).
  namespace ex = test::hid_examples;
  const char* path = "/dev/hidraw10";
  fake_hid::add_device(device(path, 0x000A, L"DEVOR", 0x20, 0x8A, ex::device_orientation_sample()));
  HidSourceConfig c = config(2);
  c.selector.serial_number = "DEVOR";
  c.report_interval_ms = 16;
  HidSource s(c);
  s.open();
  EXPECT_EQ(s.open_info().sensor.representation, HidSensorLayout::Representation::kQuaternion);
  // Feature report without id: buffer byte 0 is 0, then connection type, reporting state = all events
  // (1), power state = D0 (1), sensor state, interval = 16 ms (u32), sensitivity.
  const auto sent = fake_hid::sent_feature_reports(path);
  ASSERT_EQ(sent.size(), 1U);
  EXPECT_EQ(sent[0], (std::vector<std::uint8_t>{0, 0, 1, 1, 0, 16, 0, 0, 0, 0, 0}));
  // z = 0.6, w = 0.8 → yaw 2 atan2(0.6, 0.8); the report is 29 bytes, no id byte.
  fake_hid::queue_input(path, ex::sample_input_report(0, {0, 0, 60, 80, 0, 0, 0, 0, 0, 0, 0, 0, 0}));
  std::vector<SiteSample> out;
  s.read_available(out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].site, 2);
  EXPECT_NEAR(out[0].ypr(0), 1.2870022175865685, 1e-12);
  EXPECT_NEAR(out[0].ypr(1), 0.0, 1e-12);
  EXPECT_NEAR(out[0].ypr(2), 0.0, 1e-12);
  EXPECT_EQ(s.counters().corrupt_packets, 0U);
}

TEST_F(HidSourceTest, InjectedDescriptorReaderIsUsed) {
  HidSourceConfig c = config();
  c.selector.serial_number = "INC1";
  int calls = 0;
  c.descriptor_reader = [&](const std::string& path) {
    ++calls;
    EXPECT_EQ(path, kIncl);
    return fake_hid::device_orientation_descriptor(1, -4);  // pretend it is an orientation sensor
  };
  HidSource s(c);
  s.open();
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(s.open_info().sensor.kind, HidSensorLayout::Kind::kDeviceOrientation);
}

TEST_F(HidSourceTest, DescriptorWithoutReportIds) {
  // No Report ID item: input reports carry no id byte; hidapi's feature buffers still start with 0.
  fake_hid::add_device(
      device("/dev/hidraw9", 0x0009, L"NOID", 0x20, 0x01, fake_hid::inclinometer_3d_descriptor(0, -1)));
  HidSourceConfig c = config();
  c.selector.serial_number = "NOID";
  c.report_interval_ms = 20;
  HidSource s(c);
  s.open();
  EXPECT_EQ(s.open_info().sensor.input_wire_size, 8U);
  const auto sent = fake_hid::sent_feature_reports("/dev/hidraw9");
  ASSERT_EQ(sent.size(), 1U);
  const std::vector<std::uint8_t> expected{0, 0, 1, 1, 0, 20, 0, 0, 0, 0, 0};
  EXPECT_EQ(sent[0], expected);
  auto r = tilt_report(123, -456, 789);  // exponent -1: 12.3°, -45.6°, 78.9°
  r.erase(r.begin());
  fake_hid::queue_input("/dev/hidraw9", r);
  std::vector<SiteSample> out;
  s.read_available(out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_NEAR(out[0].ypr(0), deg_to_rad(78.9), 1e-12);
  EXPECT_NEAR(out[0].ypr(1), deg_to_rad(-45.6), 1e-12);
  EXPECT_NEAR(out[0].ypr(2), deg_to_rad(12.3), 1e-12);
}

TEST_F(HidSourceTest, SecondSensorOfAHubInterfaceAndOtherReportsSkipped) {
  // One interface with an inclinometer (report 1) and a device orientation sensor (report 2).
  fake_hid::DescriptorBuilder b;
  b.usage_page(0x20).usage(0x01).collection(0x01);
  const auto inc = fake_hid::inclinometer_3d_descriptor(1, -2);
  b.append(std::vector<std::uint8_t>(inc.begin() + 6, inc.end() - 1));
  const auto ori = fake_hid::device_orientation_descriptor(2, -4);
  b.usage_page(0x20).usage(0x8A).collection(0x00).append(
      std::vector<std::uint8_t>(ori.begin() + 6, ori.end()));
  b.end_collection();
  fake_hid::add_device(device("/dev/hidraw6", 0x0006, L"COMBO", 0x20, 0x01, b.bytes()));
  HidSourceConfig c = config(0);
  c.selector.serial_number = "COMBO";
  c.sensor_index = 1;
  HidSource s(c);
  s.open();
  EXPECT_EQ(s.open_info().sensor.kind, HidSensorLayout::Kind::kDeviceOrientation);
  EXPECT_EQ(s.open_info().sensor.input_report_id, 2);
  fake_hid::queue_input("/dev/hidraw6", tilt_report(1, 2, 3));  // the inclinometer's: declared, not ours
  fake_hid::queue_input("/dev/hidraw6", {2, 2, 1, 0, 0, 0, 0, 0, 0, 0x10, 0x27});  // W = 1.0
  std::vector<SiteSample> out;
  s.read_available(out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_NEAR(out[0].ypr.norm(), 0.0, 1e-12);
  EXPECT_EQ(s.counters().corrupt_packets, 0U);
  EXPECT_EQ(s.counters().skipped_bytes, 9U);
  HidSourceConfig bad = c;
  bad.sensor_index = 2;
  HidSource none(bad);
  EXPECT_THROW(none.open(), DeviceError);
}

TEST_F(HidSourceTest, HubFansOutSitesInConfiguredOrder) {
  HidSourceConfig c = config();
  c.selector.serial_number = "HUB1";
  c.sites = {2, 0, -1, 1};  // hub channel k → site
  c.report_interval_ms = 2.5;
  HidSource s(c);
  s.open();
  EXPECT_EQ(s.open_info().kind, HidDeviceKind::kHub);
  EXPECT_EQ(s.open_info().hub_sites, 4U);
  const auto sent = fake_hid::sent_feature_reports(kHub);
  ASSERT_EQ(sent.size(), 1U);
  const auto cfg = encode_hub_config(2500, true);
  EXPECT_EQ(sent[0], std::vector<std::uint8_t>(cfg.begin(), cfg.end()));

  HubReport r;
  r.site_count = 4;
  r.sequence = 10;
  for (std::size_t k = 0; k < 4; ++k) {
    const Eigen::Quaterniond q = ypr_to_quaternion(0.0, 0.1 * static_cast<double>(k + 1), -0.2);
    r.sites[k].set_quaternion(q.w(), q.x(), q.y(), q.z());
    r.sites[k].timestamp_us = 5000U + 100U * static_cast<std::uint32_t>(k);
    r.sites[k].status = hub::kSitePresent | hub::kSiteFresh;
  }
  r.sites[1].status |= hub::kSiteError;  // channel 1 (site 0) faulty: no sample
  fake_hid::queue_input(kHub, encode_hub_report(r));
  auto corrupt = encode_hub_report(r);
  corrupt[20] ^= 0x10U;
  fake_hid::queue_input(kHub, corrupt);
  std::vector<SiteSample> out;
  s.read_available(out);
  ASSERT_EQ(out.size(), 2U);  // channel 0 → site 2, channel 3 → site 1 (channel 2 ignored)
  EXPECT_EQ(out[0].site, 2);
  EXPECT_NEAR(out[0].ypr(1), 0.1, 1e-3);
  EXPECT_EQ(out[0].utime, clock_.now_us() - 300);  // 300 µs older than the newest (channel 3)
  EXPECT_EQ(out[1].site, 1);
  EXPECT_NEAR(out[1].ypr(1), 0.4, 1e-3);
  EXPECT_NEAR(out[1].ypr(2), -0.2, 1e-3);
  EXPECT_EQ(out[1].utime, clock_.now_us());
  EXPECT_EQ(s.counters().packets, 1U);
  EXPECT_EQ(s.counters().corrupt_packets, 1U);
  EXPECT_EQ(s.hub_counters().crc_errors, 1U);
}

TEST_F(HidSourceTest, HubKindRefusesASensorDevice) {
  HidSourceConfig c = config();
  c.selector.serial_number = "INC1";
  c.kind = HidDeviceKind::kHub;
  HidSource s(c);
  EXPECT_THROW(s.open(), DeviceError);
}

TEST_F(HidSourceTest, ListingShowsSelectorFields) {
  const auto entries = enumerate_hid_devices();
  ASSERT_EQ(entries.size(), 4U);
  const std::string text = format_hid_devices(entries);
  EXPECT_THAT(text, HasSubstr("/dev/hidraw0  1209:0001"));
  EXPECT_THAT(text, HasSubstr("serial=\"INC1\""));
  EXPECT_THAT(text, HasSubstr("usage_page=0x0020 usage=0x0001"));
  // Two devices share vid:pid, so their snippets add the serial; the hub's does not need it.
  EXPECT_THAT(text, HasSubstr("{ type: hid, vid: 0x1209, pid: 0x0001, serial: \"INC2\" }"));
  EXPECT_THAT(text, HasSubstr("{ type: hid, vid: 0x1209, pid: 0x0003 }"));
  EXPECT_THAT(text, HasSubstr("[imupose body hub?]"));
  EXPECT_THAT(text, Not(HasSubstr("descriptor:")));  // no reader given
  // With descriptors: what each node offers, once per node.
  const std::string described = format_hid_devices(entries, default_descriptor_reader());
  EXPECT_THAT(described,
              HasSubstr("      descriptor: sensor_index 0: Inclinometer 3D (0x20:0x0086), reads the tilt "
                        "(input report 1, 9 bytes)\n"));
  EXPECT_THAT(described,
              HasSubstr("      descriptor: sensor_index 0: Device Orientation (0x20:0x008A), reads the "
                        "quaternion (input report 2, "));
  EXPECT_THAT(
      described,
      HasSubstr("      descriptor: imupose body hub, 4 sites (kind: hub; input report 0x21, 64 bytes)\n"));
  fake_hid::reset();
  EXPECT_THAT(list_hid_devices(), HasSubstr("no HID devices found"));
}

TEST(HidConfig, ParsesKeysAndNamesBadOnes) {
  const auto c = hid_config_from_params({{"vid", "0x045e"},
                                         {"pid", "2834"},
                                         {"serial", "A1"},
                                         {"usage_page", "20"},
                                         {"interface", "1"},
                                         {"report_interval_ms", "2.5"},
                                         {"kind", "hub"},
                                         {"quaternion_order", "wxyz"}},
                                        {0, 1, -1, 3}, "cfg.yml: sensors[1]");
  EXPECT_EQ(*c.selector.vendor_id, 0x045e);
  EXPECT_EQ(*c.selector.product_id, 2834);  // decimal: what the YAML reader makes of an unquoted 0x0b12
  EXPECT_EQ(*c.selector.usage_page, 20);
  EXPECT_EQ(*c.selector.serial_number, "A1");
  EXPECT_EQ(*c.selector.interface_number, 1);
  EXPECT_DOUBLE_EQ(c.report_interval_ms, 2.5);
  EXPECT_EQ(c.kind, HidDeviceKind::kHub);
  EXPECT_TRUE(c.quaternion_wxyz);
  EXPECT_EQ(c.sites, (std::vector<int>{0, 1, -1, 3}));
  EXPECT_EQ(*hid_config_from_params({{"pid", "0b12"}}, {0}, "k").selector.product_id, 0x0b12);

  auto error = [](const std::map<std::string, std::string>& p, std::vector<int> sites) {
    try {
      (void)hid_config_from_params(p, std::move(sites), "cfg.yml: sensors[1]");
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error({{"vid", "0xZZ"}}, {0}), HasSubstr("cfg.yml: sensors[1].vid: '0xZZ' is not a number"));
  EXPECT_THAT(error({{"vid", "0x10000"}}, {0}), HasSubstr("sensors[1].vid: '0x10000' is out of range"));
  EXPECT_THAT(error({{"vendor", "1"}}, {0}), HasSubstr("sensors[1].vendor: unknown key for type 'hid'"));
  EXPECT_THAT(error({{"kind", "mouse"}}, {0}), HasSubstr("sensors[1].kind: 'mouse'"));
  EXPECT_THAT(error({}, {0}), HasSubstr("missing device selector"));
  EXPECT_THAT(error({{"vid", "1"}}, {}), HasSubstr("sensors[1].site: missing"));
  EXPECT_THAT(error({{"vid", "1"}, {"kind", "sensor"}}, {0, 1}), HasSubstr("exactly one site"));
  EXPECT_THAT(error({{"vid", "1"}, {"report_interval_ms", "-1"}}, {0}),
              HasSubstr("report_interval_ms: '-1' is out of range"));
}

}  // namespace
}  // namespace imupose::sensors::hid
