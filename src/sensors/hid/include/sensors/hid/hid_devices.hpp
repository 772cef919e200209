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

#include "imupose/sensors/hid_descriptor.hpp"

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

/// Reads the report descriptor of an enumerated device path. Throws DeviceError.
using DescriptorReader = std::function<std::vector<std::uint8_t>(const std::string& path)>;

/// Human-readable table of the enumerated devices with, per device, what its report descriptor offers
/// (describe_hid_descriptor) and a config snippet that selects exactly it (for `poseserver
/// --list-devices`). Never throws; an empty system gives a one-line note.
std::string list_hid_devices();
/// Same, from given entries; descriptors through `reader` (empty: no descriptor lines).
std::string format_hid_devices(const std::vector<HidDeviceEntry>& devices,
                               const DescriptorReader& reader = {});

/// The imupose body hub's descriptor: top-level usage 0xFF00:0x01 with input report 0x21.
bool is_hub_descriptor(const HidDescriptor& d);
/// One line per use poseserver can make of a descriptor: "imupose body hub, 4 sites (...)", per
/// orientation sensor "sensor_index 0: Device Orientation (0x20:0x008A), reads the quaternion (input
/// report 1, 9 bytes)", per unusable orientation collection "not usable: <what is missing>", or
/// "no orientation sensor collection". Throws FormatError when the descriptor does not parse.
std::vector<std::string> describe_hid_descriptor(const std::vector<std::uint8_t>& bytes);

/// /sys/class/hidraw/<basename of path>/device/report_descriptor.
std::vector<std::uint8_t> read_sysfs_report_descriptor(const std::string& path);
/// The descriptor through hidapi's own hid_get_report_descriptor (hidapi 0.14 and later; looked up at run
/// time, since 0.13.1 lacks it), on a short-lived handle of the enumerated `path`. Throws DeviceError,
/// also when the linked hidapi has no such function.
std::vector<std::uint8_t> read_hidapi_report_descriptor(const std::string& path);
/// The reader a source uses when none is injected. `imupose_hid`: hidapi's hid_get_report_descriptor
/// when the loaded hidapi provides it, else sysfs (hidapi 0.13.1). `imupose_hid_fake`: the fake hidapi's
/// scripted descriptors.
DescriptorReader default_descriptor_reader();

}  // namespace imupose::sensors::hid
