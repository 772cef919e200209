// HID report descriptor parser (Device Class Definition for HID 1.11, §6.2.2) and the locator of the
// HID Sensor Usage Tables fields poseserver reads (Inclinometer 3D, Device Orientation: quaternion,
// rotation matrix or tilt X/Y/Z).
//
// A report descriptor is a byte string of items. Short items: one prefix byte (bTag:4 bType:2 bSize:2,
// bSize 3 meaning 4 data bytes) then 0/1/2/4 little-endian data bytes. Long items: 0xFE, bDataSize,
// bLongItemTag, data (HID defines no long-item tags; they are skipped). Main items (Input, Output,
// Feature, Collection, End Collection) consume the global state (usage page, logical/physical range,
// unit, unit exponent, report size/count/id; Push/Pop save and restore it) and the local state (usages,
// usage ranges; cleared after every main item). The parser lays out every report the descriptor
// declares: per report kind and report id, the fields with their bit offset (relative to the report's
// data, i.e. after the report-id byte when the descriptor uses report ids), size, count, usages,
// logical range, unit and unit exponent, and the collection they sit in.
//
// Malformed input (truncated item, Pop without Push, End Collection without Collection, report size
// above 32 bits, report id 0, fields before the first Report ID, ...) throws FormatError
// "HID report descriptor at byte N: <item name> (0xPP): <problem>". Parsing runs once per device open,
// so it may allocate; reading values from reports (HidValueLocator::read) is noexcept and allocation-free.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "imupose/core/error.hpp"
#include "imupose/sensors/detail/hid_bits.hpp"

namespace imupose {

enum class HidReportKind : std::uint8_t { kInput = 0, kOutput = 1, kFeature = 2 };

inline const char* to_string(HidReportKind k) noexcept {
  switch (k) {
    case HidReportKind::kInput:
      return "Input";
    case HidReportKind::kOutput:
      return "Output";
    case HidReportKind::kFeature:
      return "Feature";
  }
  return "?";
}

/// Extended (32-bit) usage: usage page in the high 16 bits, usage id in the low 16 bits.
constexpr std::uint32_t hid_usage(std::uint16_t page, std::uint16_t id) noexcept {
  return (static_cast<std::uint32_t>(page) << 16U) | id;
}

/// "0x20:0x0483": an extended usage as page:id, the way messages and listings name usages.
std::string hid_usage_text(std::uint32_t usage);

/// Main-item data bits of Input/Output/Feature items (HID 1.11 §6.2.2.5).
namespace hid_flags {
inline constexpr std::uint32_t kConstant = 1U << 0U;  ///< else Data
inline constexpr std::uint32_t kVariable = 1U << 1U;  ///< else Array
inline constexpr std::uint32_t kRelative = 1U << 2U;  ///< else Absolute
inline constexpr std::uint32_t kWrap = 1U << 3U;
inline constexpr std::uint32_t kNonLinear = 1U << 4U;
inline constexpr std::uint32_t kNoPreferred = 1U << 5U;
inline constexpr std::uint32_t kNullState = 1U << 6U;
inline constexpr std::uint32_t kVolatile = 1U << 7U;
inline constexpr std::uint32_t kBufferedBytes = 1U << 8U;
}  // namespace hid_flags

struct HidCollection {
  std::uint32_t usage = 0;  ///< extended usage (0 when the collection had none)
  std::uint8_t type = 0;    ///< 0 physical, 1 application, 2 logical, 3 report, ... (§6.2.2.6)
  int parent = -1;          ///< index into HidDescriptor::collections(), -1 at top level
  std::size_t offset = 0;   ///< byte offset of the Collection item
};

/// Inclusive range of extended usages; a single Usage item is a range with min == max.
struct HidUsageRange {
  std::uint32_t min = 0;
  std::uint32_t max = 0;
};

/// One Input/Output/Feature main item: `count` elements of `bit_size` bits each.
struct HidField {
  HidReportKind kind = HidReportKind::kInput;
  std::uint8_t report_id = 0;    ///< 0 when the descriptor uses no report ids
  std::uint32_t bit_offset = 0;  ///< from the first data bit of the report (after the report-id byte)
  std::uint32_t bit_size = 0;    ///< Report Size
  std::uint32_t count = 0;       ///< Report Count
  std::uint32_t flags = 0;       ///< hid_flags bits
  std::int64_t logical_min = 0;  ///< 64-bit: an unsigned 32-bit Logical Maximum must fit
  std::int64_t logical_max = 0;
  std::int64_t physical_min = 0;
  std::int64_t physical_max = 0;
  std::uint32_t unit = 0;             ///< HID unit code (nibbles: system, length, mass, time, ...)
  int unit_exponent = 0;              ///< base-10 exponent, decoded from its 4-bit two's-complement form
  int collection = -1;                ///< innermost enclosing collection, index into collections()
  std::vector<HidUsageRange> usages;  ///< in declaration order; element i takes usage_at(i)
  std::size_t offset = 0;             ///< byte offset of the main item in the descriptor

  [[nodiscard]] bool is_constant() const noexcept { return (flags & hid_flags::kConstant) != 0U; }
  [[nodiscard]] bool is_variable() const noexcept { return (flags & hid_flags::kVariable) != 0U; }
  /// HID: a field is signed when its logical minimum is negative (§6.2.2.7).
  [[nodiscard]] bool is_signed() const noexcept { return logical_min < 0; }
  [[nodiscard]] std::uint64_t total_bits() const noexcept {
    return static_cast<std::uint64_t>(bit_size) * count;
  }
  /// Usage of element i of a Variable field: the i-th listed usage, the last one repeating (§6.2.2.8).
  /// For an Array field this is the i-th usage the array may report. 0 when the field has no usage.
  [[nodiscard]] std::uint32_t usage_at(std::size_t i) const noexcept {
    std::uint32_t last = 0;
    for (const auto& r : usages) {
      const std::uint64_t n = static_cast<std::uint64_t>(r.max) - r.min + 1U;
      if (i < n) return r.min + static_cast<std::uint32_t>(i);
      i -= static_cast<std::size_t>(n);
      last = r.max;
    }
    return last;
  }
  /// Number of usages listed (ranges expanded).
  [[nodiscard]] std::uint64_t usage_count() const noexcept {
    std::uint64_t n = 0;
    for (const auto& r : usages) n += static_cast<std::uint64_t>(r.max) - r.min + 1U;
    return n;
  }
  /// Index of `usage` in the usage list, or -1.
  [[nodiscard]] std::int64_t usage_index(std::uint32_t usage) const noexcept {
    std::int64_t base = 0;
    for (const auto& r : usages) {
      if (usage >= r.min && usage <= r.max) return base + (usage - r.min);
      base += static_cast<std::int64_t>(r.max - r.min) + 1;
    }
    return -1;
  }
};

/// The layout of one report (kind + id).
struct HidReportLayout {
  HidReportKind kind = HidReportKind::kInput;
  std::uint8_t report_id = 0;
  std::uint32_t bit_size = 0;       ///< data bits, excluding the report-id byte
  std::vector<std::size_t> fields;  ///< indices into HidDescriptor::fields()
  /// Bytes on the wire as hidraw delivers them: report-id byte (when ids are used) + data bytes.
  [[nodiscard]] std::size_t wire_size(bool uses_report_ids) const noexcept {
    return (uses_report_ids ? 1U : 0U) + (bit_size + 7U) / 8U;
  }
};

/// Where one scalar value lives in a report and how to turn it into a physical number.
struct HidValueLocator {
  std::uint8_t report_id = 0;
  std::uint32_t bit_offset = 0;  ///< from the first data bit (after the report-id byte)
  std::uint32_t bit_size = 0;
  bool is_signed = false;
  std::int64_t logical_min = 0;
  std::int64_t logical_max = 0;
  int unit_exponent = 0;
  std::uint32_t unit = 0;

  [[nodiscard]] bool valid() const noexcept { return bit_size != 0; }
  /// Raw logical value from the report data (after the report-id byte); false if out of bounds.
  bool read_raw(const std::uint8_t* data, std::size_t size, std::int64_t& out) const noexcept {
    std::uint32_t bits = 0;
    if (!detail::hid_read_bits(data, size, bit_offset, bit_size, bits)) return false;
    out = is_signed ? static_cast<std::int64_t>(detail::hid_sign_extend(bits, bit_size))
                    : static_cast<std::int64_t>(bits);
    return true;
  }
  /// Value × 10^unit_exponent. HID Sensor devices scale the logical value by the unit exponent directly
  /// (HID Sensor Usages §1.5 / the Linux hid-sensor-hub convention), not through physical min/max.
  bool read(const std::uint8_t* data, std::size_t size, double& out) const noexcept {
    std::int64_t raw = 0;
    if (!read_raw(data, size, raw)) return false;
    out = static_cast<double>(raw) * scale();
    return true;
  }
  [[nodiscard]] double scale() const noexcept { return std::pow(10.0, unit_exponent); }
  bool write_raw(std::uint8_t* data, std::size_t size, std::int64_t value) const noexcept {
    return detail::hid_write_bits(data, size, bit_offset, bit_size, static_cast<std::uint32_t>(value));
  }
};

class HidDescriptor {
 public:
  /// Parses a report descriptor. Throws FormatError naming the item and its byte offset.
  static HidDescriptor parse(const std::uint8_t* data, std::size_t size);
  static HidDescriptor parse(const std::vector<std::uint8_t>& bytes) {
    return parse(bytes.data(), bytes.size());
  }

  [[nodiscard]] bool uses_report_ids() const noexcept { return uses_report_ids_; }
  [[nodiscard]] const std::vector<HidField>& fields() const noexcept { return fields_; }
  [[nodiscard]] const std::vector<HidCollection>& collections() const noexcept { return collections_; }
  [[nodiscard]] const std::vector<HidReportLayout>& reports() const noexcept { return reports_; }
  [[nodiscard]] const HidReportLayout* find_report(HidReportKind kind, std::uint8_t id) const noexcept {
    for (const auto& r : reports_)
      if (r.kind == kind && r.report_id == id) return &r;
    return nullptr;
  }
  /// Usage of the top-level (first) application collection, as hidraw reports it (0 when none).
  [[nodiscard]] std::uint32_t top_level_usage() const noexcept {
    for (const auto& c : collections_)
      if (c.parent < 0) return c.usage;
    return 0;
  }
  /// True when collection `index` is `ancestor` or nested inside it.
  [[nodiscard]] bool is_within(int index, int ancestor) const noexcept {
    for (int c = index; c >= 0; c = collections_[static_cast<std::size_t>(c)].parent)
      if (c == ancestor) return true;
    return false;
  }
  /// Locator of element `element` of `field`.
  [[nodiscard]] static HidValueLocator locator(const HidField& f, std::uint32_t element = 0) noexcept {
    HidValueLocator l;
    l.report_id = f.report_id;
    l.bit_offset = f.bit_offset + element * f.bit_size;
    l.bit_size = f.bit_size;
    l.is_signed = f.is_signed();
    l.logical_min = f.logical_min;
    l.logical_max = f.logical_max;
    l.unit_exponent = f.unit_exponent;
    l.unit = f.unit;
    return l;
  }
  /// First element (of any non-constant field of `kind`, inside collection `within` if >= 0) whose
  /// usage is `usage`. Variable fields are matched element-wise; an Array/named-array field is matched
  /// through the usage of its enclosing Logical collection (HID Sensor "selector" properties).
  [[nodiscard]] std::optional<HidValueLocator> find_value(HidReportKind kind, std::uint32_t usage,
                                                          int within = -1) const noexcept;
  /// The field (not element) holding `usage` as above, for array selectors; nullptr when none.
  [[nodiscard]] const HidField* find_field(HidReportKind kind, std::uint32_t usage,
                                           int within = -1) const noexcept;

 private:
  bool uses_report_ids_ = false;
  std::vector<HidField> fields_;
  std::vector<HidCollection> collections_;
  std::vector<HidReportLayout> reports_;
};

// ---------------------------------------------------------------------------------------------------
// HID Sensor Usage Tables (usage page 0x20). Ids checked against the HID Sensor Usages document and the
// Linux kernel's include/linux/hid-sensor-ids.h.
namespace hid_sensor {
inline constexpr std::uint16_t kPage = 0x20;
inline constexpr std::uint32_t kInclinometer3D = hid_usage(kPage, 0x86);
inline constexpr std::uint32_t kDeviceOrientation = hid_usage(kPage, 0x8A);
inline constexpr std::uint32_t kTiltX = hid_usage(kPage, 0x47F);  ///< Data field: Tilt X axis
inline constexpr std::uint32_t kTiltY = hid_usage(kPage, 0x480);
inline constexpr std::uint32_t kTiltZ = hid_usage(kPage, 0x481);
inline constexpr std::uint32_t kRotationMatrix = hid_usage(kPage, 0x482);  ///< 9 values, row-major
inline constexpr std::uint32_t kQuaternion = hid_usage(kPage, 0x483);      ///< 4 values: X, Y, Z, W
inline constexpr std::uint32_t kReportInterval = hid_usage(kPage, 0x30E);  ///< property, milliseconds
inline constexpr std::uint32_t kReportState = hid_usage(kPage, 0x316);
inline constexpr std::uint32_t kPowerState = hid_usage(kPage, 0x319);
inline constexpr std::uint32_t kReportStateNoEvents = hid_usage(kPage, 0x840);
inline constexpr std::uint32_t kReportStateAllEvents = hid_usage(kPage, 0x841);
inline constexpr std::uint32_t kPowerStateD0Full = hid_usage(kPage, 0x851);
inline constexpr std::uint32_t kPowerStateD4Off = hid_usage(kPage, 0x855);
inline constexpr std::uint32_t kUnitDegrees = 0x14;  ///< English rotation, degrees (HID unit code)
inline constexpr std::uint32_t kUnitRadians = 0x12;  ///< SI rotation, radians
}  // namespace hid_sensor

/// A property to set through a feature report: where it is and which logical value means what we want.
struct HidPropertyWrite {
  HidValueLocator where;
  std::int64_t value = 0;  ///< logical value to write
  [[nodiscard]] bool valid() const noexcept { return where.valid(); }
};

/// The HID Sensor fields of one orientation sensor collection.
struct HidSensorLayout {
  /// The sensor collection's usage.
  enum class Kind : std::uint8_t { kInclinometer3D, kDeviceOrientation };
  /// Which data fields the orientation is read from. When a collection has several, the most complete
  /// one wins: quaternion, then rotation matrix, then tilt (which loses nothing only for yaw-free use).
  enum class Representation : std::uint8_t { kQuaternion, kRotationMatrix, kTilt };
  Kind kind = Kind::kInclinometer3D;
  Representation representation = Representation::kTilt;
  int collection = -1;                 ///< the sensor's physical collection
  std::uint8_t input_report_id = 0;    ///< report id of the input report holding the data fields
  std::size_t input_wire_size = 0;     ///< bytes hidraw delivers for it (with the id byte when used)
  HidValueLocator tilt[3];             ///< kTilt: tilt X, Y, Z
  HidValueLocator quaternion[4];       ///< kQuaternion: X, Y, Z, W (HID order)
  HidValueLocator rotation_matrix[9];  ///< kRotationMatrix: M11, M12, M13, M21, ..., M33 (row-major)
  // Feature-report properties (absent → !valid()); all share one feature report in practice.
  std::uint8_t feature_report_id = 0;
  std::size_t feature_wire_size = 0;
  HidValueLocator report_interval;  ///< milliseconds × 10^exponent
  HidPropertyWrite power_full;      ///< power state → D0 full power
  HidPropertyWrite report_all;      ///< report state → all events
};

inline const char* to_string(HidSensorLayout::Kind k) noexcept {
  return k == HidSensorLayout::Kind::kInclinometer3D ? "Inclinometer 3D" : "Device Orientation";
}
inline const char* to_string(HidSensorLayout::Representation r) noexcept {
  switch (r) {
    case HidSensorLayout::Representation::kQuaternion:
      return "quaternion";
    case HidSensorLayout::Representation::kRotationMatrix:
      return "rotation matrix";
    case HidSensorLayout::Representation::kTilt:
      return "tilt";
  }
  return "?";
}

/// Every orientation collection of a descriptor: the usable ones, and for each one that is not, what it
/// lacks, e.g. "Device Orientation collection (0x20:0x008A) at descriptor byte 0: quaternion field
/// (0x20:0x0483) has report count 3, need 4 (input report 1, descriptor byte 57)".
struct HidOrientationSearch {
  std::vector<HidSensorLayout> sensors;  ///< in descriptor order
  std::vector<std::string> refusals;     ///< one line per unusable orientation collection
};

/// Locates the orientation data of every Inclinometer 3D / Device Orientation collection by usage, as
/// the Linux hid-sensor-hub driver and Android's dynamic-sensor HAL do: a Data input field is taken
/// whether it is declared Variable or Array (the HID Sensor Usages examples declare the quaternion
/// `Input (Data,Array,Abs)`); Constant or Relative fields are refused and named.
HidOrientationSearch search_hid_orientation_sensors(const HidDescriptor& d);

/// The usable sensors of search_hid_orientation_sensors (empty when the descriptor has none).
std::vector<HidSensorLayout> locate_hid_orientation_sensors(const HidDescriptor& d);

}  // namespace imupose

#include "imupose/sensors/detail/hid_descriptor_impl.hpp"
