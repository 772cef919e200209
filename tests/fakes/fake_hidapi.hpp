// Scripting API of the fake hidapi (fake_hidapi.cpp implements the hidapi C API of <hidapi.h> on top of
// it). Link a test against `imupose_fake_hidapi` instead of libhidapi-hidraw: the code under test calls
// hid_enumerate/hid_open_path/hid_read_timeout/... as usual and gets the scripted devices.
//
// Behaviour modelled on hidapi 0.13.1's hidraw backend: hid_read_timeout returns the bytes of one
// queued input report (report-id byte first when the descriptor uses ids), 0 when none is queued, -1
// once the device is disconnected; a disconnected device vanishes from hid_enumerate and re-appears
// on reconnect() (a handle opened before the disconnect stays dead, as a hidraw fd does).
// hid_open_path on a path that is not currently enumerated returns NULL and is recorded
// (unenumerated_opens()): the real 0.13.1 crashes there, so code must never do it.
//
// Devices may also be scripted from a file named by the environment variable IMUPOSE_FAKE_HID_SCRIPT
// (read at the first hid_init/hid_enumerate), for tests that drive a separate process:
//   device <path> <vid hex> <pid hex> <serial> <usage_page hex> <usage hex> <interface> <descriptor hex>
//   input <path> <report hex>          queued in file order
//   rate <path> <reports per second>   release queued inputs at this pace (0: all at once)
//
// `imupose_fake_hidapi_preload` is the same fake as a shared library that takes the place of the real
// libhidapi-hidraw in a production binary: `LD_PRELOAD=libimupose_fake_hidapi_preload.so poseserver ...`
// (its hid_get_report_descriptor serves the scripted descriptors, as hidapi 0.14's does sysfs').
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace imupose::fake_hid {

struct FakeDevice {
  std::string path;  ///< e.g. "/dev/hidraw3"
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
  std::wstring serial_number;
  std::wstring manufacturer = L"imupose fake";
  std::wstring product = L"fake HID device";
  std::uint16_t release_number = 0x0100;
  std::uint16_t usage_page = 0;  ///< of the top-level collection, as hidraw enumeration reports it
  std::uint16_t usage = 0;
  int interface_number = 0;
  std::vector<std::uint8_t> report_descriptor;
  /// Further top-level collections: hidapi 0.13 (hidraw) lists one entry per top-level usage, all with
  /// the same path.
  std::vector<std::pair<std::uint16_t, std::uint16_t>> more_usages;
};

/// Removes every device and resets all counters.
void reset();
void add_device(const FakeDevice& device);
/// Reads fail (-1) from now on, the device leaves the enumeration; queued inputs are dropped.
void disconnect(const std::string& path);
/// The device is enumerated again (a fresh handle must be opened).
void reconnect(const std::string& path);
void queue_input(const std::string& path, std::vector<std::uint8_t> report);
[[nodiscard]] std::size_t queued_inputs(const std::string& path);
/// Value returned by hid_get_feature_report for report `data[0]` (stored until overwritten by a send).
void set_feature_report(const std::string& path, std::vector<std::uint8_t> report);
/// Every buffer passed to hid_send_feature_report, in order.
[[nodiscard]] std::vector<std::vector<std::uint8_t>> sent_feature_reports(const std::string& path);
/// Make hid_send_feature_report fail (-1) on this device.
void fail_feature_reports(const std::string& path, bool fail);
[[nodiscard]] int open_count(const std::string& path);    ///< successful hid_open_path/hid_open calls
[[nodiscard]] int open_handles(const std::string& path);  ///< currently open (not closed) handles
[[nodiscard]] int unenumerated_opens();                   ///< hid_open_path on paths not enumerated
[[nodiscard]] int nonzero_timeout_reads();  ///< hid_read_timeout/hid_read calls that could block
/// The report descriptor of an enumerated device (what sysfs would show); empty when unknown.
[[nodiscard]] std::vector<std::uint8_t> report_descriptor(const std::string& path);

}  // namespace imupose::fake_hid

/// hidapi 0.14's descriptor call, which the fake also provides (0.13.1's header does not declare it).
extern "C" int hid_get_report_descriptor(struct hid_device_* dev, unsigned char* buf, std::size_t buf_size);

/// C entry for the HID source built as `imupose_hid_fake`: its default descriptor reader asks the fake
/// instead of sysfs. Returns the descriptor length, or -1 when `path` is unknown or `size` too small.
extern "C" int imupose_fake_hid_report_descriptor(const char* path, unsigned char* buf, std::size_t size);
