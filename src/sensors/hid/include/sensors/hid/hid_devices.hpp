// Which HID device a configured site reads: selectors over what hidapi enumerates, the listing that
// `poseserver --list-devices` prints, and the report-descriptor reader (sysfs on hidraw).
//
// Only paths hidapi has just enumerated are ever opened: hidapi 0.13.1 (hidraw backend) crashes in
// hid_open_path on a path that is not a hidraw node.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace imupose::sensors::hid {

/// One enumerated HID interface (hidapi's hid_device_info, strings converted to UTF-8).
struct HidDeviceEntry {
  std::string path;
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
  std::string serial_number;
  std::string manufacturer;
  std::string product;
  std::uint16_t release_number = 0;
  std::uint16_t usage_page = 0;  ///< top-level collection (hidraw)
  std::uint16_t usage = 0;
  int interface_number = -1;
};

/// Every field is optional; a device matches when all given fields are equal.
struct HidSelector {
  std::optional<std::uint16_t> vendor_id;
  std::optional<std::uint16_t> product_id;
  std::optional<std::string> serial_number;  ///< exact match
  std::optional<std::uint16_t> usage_page;
  std::optional<std::uint16_t> usage;
  std::optional<int> interface_number;
  std::optional<std::string> path;  ///< matched against enumerated paths only (hidraw numbers can change)

  [[nodiscard]] bool matches(const HidDeviceEntry& d) const noexcept;
  [[nodiscard]] bool empty() const noexcept;
  /// e.g. "vid=045e pid=0b12 serial=A1 usage=0020:008a interface=0"
  [[nodiscard]] std::string describe() const;
};

/// hid_enumerate(0, 0) as entries (calls hid_init once).
std::vector<HidDeviceEntry> enumerate_hid_devices();
/// Entries matching `s`, in enumeration order.
std::vector<HidDeviceEntry> select_hid_devices(const HidSelector& s, const std::vector<HidDeviceEntry>& all);

/// Human-readable table of the enumerated devices with, per device, a config snippet that selects
/// exactly it (for `poseserver --list-devices`). Never throws; an empty system gives a one-line note.
std::string list_hid_devices();
/// Same, from given entries (tests).
std::string format_hid_devices(const std::vector<HidDeviceEntry>& devices);

/// Reads the report descriptor of an enumerated device path. Throws DeviceError.
using DescriptorReader = std::function<std::vector<std::uint8_t>(const std::string& path)>;
/// /sys/class/hidraw/<basename of path>/device/report_descriptor (hidapi 0.13.1 has no
/// hid_get_report_descriptor).
std::vector<std::uint8_t> read_sysfs_report_descriptor(const std::string& path);
/// The reader a source uses when none is injected: sysfs for `imupose_hid`, the fake hidapi's scripted
/// descriptors for `imupose_hid_fake`.
DescriptorReader default_descriptor_reader();

}  // namespace imupose::sensors::hid
