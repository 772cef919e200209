// The production build of the HID source (imupose_hid, real hidapi-hidraw) on whatever machine runs
// the tests: enumeration and the listing must work with or without devices, a selector that matches
// nothing must fail open() with DeviceError before any hid_open_path, and the sysfs descriptor reader
// must refuse non-hidraw paths (hidapi 0.13.1 would crash on them in hid_open_path). Without hidapi's
// hid_get_report_descriptor (0.13.1) the default reader is the sysfs one.
#include <dlfcn.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "imupose/core/error.hpp"
#include "sensors/hid/hid_devices.hpp"
#include "sensors/hid/hid_source.hpp"

namespace imupose::sensors::hid {
namespace {

using ::testing::HasSubstr;

TEST(HidReal, ListingNeverThrows) {
  const std::string text = list_hid_devices();
  const auto devices = enumerate_hid_devices();
  if (devices.empty()) {
    EXPECT_THAT(text, HasSubstr("no HID devices found"));
  } else {
    EXPECT_THAT(text, HasSubstr(devices.front().path));
  }
}

TEST(HidReal, SelectorMatchingNothingFailsOpen) {
  HidSourceConfig c;
  c.selector.vendor_id = 0xFFFF;
  c.selector.product_id = 0xFFFE;
  c.selector.serial_number = "imupose-test-no-such-device";
  c.sites = {0};
  HidSource s(c);
  try {
    s.open();
    FAIL() << "expected DeviceError";
  } catch (const DeviceError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no enumerated device matches"));
  }
  EXPECT_EQ(s.state(), SourceState::kClosed);
}

TEST(HidReal, SysfsReaderRefusesNonHidrawAndMissingNodes) {
  EXPECT_THROW(read_sysfs_report_descriptor("/dev/ttyUSB0"), DeviceError);
  try {
    read_sysfs_report_descriptor("/dev/hidraw987");
    FAIL() << "expected DeviceError";
  } catch (const DeviceError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/sys/class/hidraw/hidraw987/device/report_descriptor"));
  }
}

TEST(HidReal, DescriptorReaderFollowsWhatTheLoadedHidapiOffers) {
  const bool has_api = dlsym(RTLD_DEFAULT, "hid_get_report_descriptor") != nullptr;
  // With hidapi 0.14+ the reader opens devices, which only enumerated paths may be: nothing to probe.
  if (has_api) GTEST_SKIP() << "the loaded hidapi has hid_get_report_descriptor";
  const DescriptorReader reader = default_descriptor_reader();
  try {
    read_hidapi_report_descriptor("/dev/hidraw987");
    FAIL() << "expected DeviceError";
  } catch (const DeviceError& e) {
    EXPECT_THAT(e.what(), HasSubstr("the loaded hidapi has no hid_get_report_descriptor"));
  }
  try {
    reader("/dev/ttyUSB0");
    FAIL() << "expected DeviceError";
  } catch (const DeviceError& e) {
    EXPECT_THAT(e.what(), HasSubstr("not a hidraw node"));
  }
}

}  // namespace
}  // namespace imupose::sensors::hid
