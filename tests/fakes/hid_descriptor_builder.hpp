// Builds HID report descriptors item by item with the shortest encodings (as descriptor tools and
// firmware macros emit them), and the HID Sensor descriptors the fake devices serve.
//
// The sensor descriptors are shaped like the HID Sensor Usages sample descriptors (and the sensor-hub
// descriptors of real laptops/tablets): per sensor a collection holding a feature report with the
// properties (connection type, reporting state, power state and sensor state as named arrays in Logical
// collections, report interval in ms, change sensitivity) and an input report with the sensor state and
// event named arrays followed by the data fields.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <vector>

namespace imupose::fake_hid {

class DescriptorBuilder {
 public:
  DescriptorBuilder& raw(std::initializer_list<std::uint8_t> b) {
    bytes_.insert(bytes_.end(), b.begin(), b.end());
    return *this;
  }
  DescriptorBuilder& usage_page(std::uint16_t p) { return unsigned_item(0x04, p); }
  DescriptorBuilder& usage(std::uint32_t u) { return unsigned_item(0x08, u); }
  /// 4-byte usage: page in the high 16 bits.
  DescriptorBuilder& usage_extended(std::uint32_t u) { return item(0x08, u, 4); }
  DescriptorBuilder& usage_min(std::uint32_t u) { return unsigned_item(0x18, u); }
  DescriptorBuilder& usage_max(std::uint32_t u) { return unsigned_item(0x28, u); }
  DescriptorBuilder& logical_min(std::int64_t v) { return signed_item(0x14, v); }
  DescriptorBuilder& logical_max(std::int64_t v) { return signed_item(0x24, v); }
  DescriptorBuilder& physical_min(std::int64_t v) { return signed_item(0x34, v); }
  DescriptorBuilder& physical_max(std::int64_t v) { return signed_item(0x44, v); }
  /// The spec's 4-bit two's-complement nibble (−2 → 0x0E).
  DescriptorBuilder& unit_exponent(int e) { return item(0x54, static_cast<std::uint32_t>(e) & 0xFU, 1); }
  DescriptorBuilder& unit(std::uint32_t u) { return unsigned_item(0x64, u); }
  DescriptorBuilder& report_size(std::uint32_t n) { return unsigned_item(0x74, n); }
  DescriptorBuilder& report_id(std::uint8_t id) { return item(0x84, id, 1); }
  DescriptorBuilder& report_count(std::uint32_t n) { return unsigned_item(0x94, n); }
  DescriptorBuilder& push() { return item(0xA4, 0, 0); }
  DescriptorBuilder& pop() { return item(0xB4, 0, 0); }
  DescriptorBuilder& input(std::uint32_t flags) { return unsigned_item(0x80, flags); }
  DescriptorBuilder& output(std::uint32_t flags) { return unsigned_item(0x90, flags); }
  DescriptorBuilder& feature(std::uint32_t flags) { return unsigned_item(0xB0, flags); }
  DescriptorBuilder& collection(std::uint8_t type) { return item(0xA0, type, 1); }
  DescriptorBuilder& end_collection() { return item(0xC0, 0, 0); }
  DescriptorBuilder& append(const std::vector<std::uint8_t>& other) {
    bytes_.insert(bytes_.end(), other.begin(), other.end());
    return *this;
  }
  [[nodiscard]] const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  DescriptorBuilder& item(std::uint8_t tag_type, std::uint32_t v, int size) {
    const std::uint8_t code = size == 4 ? 3 : static_cast<std::uint8_t>(size);
    bytes_.push_back(static_cast<std::uint8_t>(tag_type | code));
    for (int i = 0; i < size; ++i) bytes_.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFU));
    return *this;
  }
  DescriptorBuilder& unsigned_item(std::uint8_t tag_type, std::uint32_t v) {
    return item(tag_type, v, v <= 0xFFU ? 1 : v <= 0xFFFFU ? 2 : 4);
  }
  DescriptorBuilder& signed_item(std::uint8_t tag_type, std::int64_t v) {
    const int size = (v >= -128 && v <= 127) ? 1 : (v >= -32768 && v <= 32767) ? 2 : 4;
    return item(tag_type, static_cast<std::uint32_t>(v), size);
  }
  std::vector<std::uint8_t> bytes_;
};

namespace detail {
// Named array selector inside a Logical collection: Usage(property), range 0..n-1, 8 bits, then the
// enumerator usages [first, first+n) and a Data/Array/Absolute main item.
inline void named_array(DescriptorBuilder& b, std::uint16_t property, std::uint16_t first, int n,
                        bool feature) {
  b.usage(property).logical_min(0).logical_max(n - 1).report_size(8).report_count(1).collection(0x02);
  for (int i = 0; i < n; ++i) b.usage(static_cast<std::uint16_t>(first + i));
  if (feature) {
    b.feature(0x00);
  } else {
    b.input(0x00);
  }
  b.end_collection();
}
inline void sensor_properties(DescriptorBuilder& b) {
  named_array(b, 0x309, 0x830, 3, true);  // connection type: integrated / attached / external
  named_array(b, 0x316, 0x840, 6, true);  // reporting state: no events .. wake on threshold
  named_array(b, 0x319, 0x850, 6, true);  // power state: undefined, D0 full .. D4 off
  named_array(b, 0x201, 0x800, 7, true);  // sensor state
  b.usage(0x30E).logical_min(0).raw({0x27, 0xFF, 0xFF, 0xFF, 0xFF});  // Logical Maximum 0xFFFFFFFF (4 bytes)
  b.report_size(32).report_count(1).unit_exponent(0).feature(0x02);   // report interval, ms
}
inline void sensor_events(DescriptorBuilder& b) {
  named_array(b, 0x201, 0x800, 7, false);  // sensor state
  named_array(b, 0x202, 0x810, 6, false);  // sensor event
}
}  // namespace detail

/// An Inclinometer 3D inside a top-level Sensor (0x20/0x01) application collection, as sensor hubs
/// expose it. Input report `id`: id, sensor state, event, tilt X/Y/Z int16 in degrees × 10^exponent.
/// Feature report `id`: id, connection type, reporting state, power state, sensor state, u32 interval,
/// int16 change sensitivity → 9 + 2 bytes. `id` 0: no Report ID item (reports carry no id byte).
inline std::vector<std::uint8_t> inclinometer_3d_descriptor(std::uint8_t id = 1, int exponent = -2) {
  DescriptorBuilder b;
  b.usage_page(0x20).usage(0x01).collection(0x01);  // Sensor, Application
  b.usage(0x86).collection(0x00);                   // Inclinometer 3D, Physical
  if (id != 0) b.report_id(id);
  detail::sensor_properties(b);
  b.usage(0x147E)
      .logical_min(0)
      .logical_max(0xFFFF)
      .report_size(16)
      .report_count(1)
      .unit_exponent(-2)
      .feature(0x02);
  detail::sensor_events(b);
  for (std::uint16_t axis : {0x47F, 0x480, 0x481}) {
    b.usage(axis).logical_min(-32767).logical_max(32767).report_size(16).report_count(1).unit(0x14);
    b.unit_exponent(exponent).input(0x02);
  }
  b.end_collection().end_collection();
  return b.bytes();
}

/// A Device Orientation sensor as its own top-level application collection (0x20/0x8A), input report
/// `id`: id, sensor state, event, quaternion X, Y, Z, W as int16 × 10^exponent (one field, count 4).
inline std::vector<std::uint8_t> device_orientation_descriptor(std::uint8_t id = 2, int exponent = -4) {
  DescriptorBuilder b;
  b.usage_page(0x20).usage(0x8A).collection(0x01);  // Device Orientation, Application
  b.report_id(id);
  detail::sensor_properties(b);
  detail::sensor_events(b);
  b.usage(0x483).logical_min(-32767).logical_max(32767).report_size(16).report_count(4);
  b.unit_exponent(exponent).input(0x02);
  b.end_collection();
  return b.bytes();
}

}  // namespace imupose::fake_hid
