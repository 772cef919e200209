// HID Sensor report descriptors written byte by byte after the sample descriptors of the "HID Sensors
// Usages" document (Microsoft; the same samples are Android's dynamic-sensor HAL parser test vectors):
// a Physical collection per sensor, a feature report with the properties (connection type, reporting
// state, power state and sensor state as named arrays, report interval, change sensitivity) and an
// input report with the sensor state and event named arrays, then the data fields. The samples
// declare the data fields `Input (Data,Array,Abs)` and use no report ids; the variants below change
// one thing each (Variable flags, report ids, which data fields are present) so that every accepted
// representation and flag combination has a descriptor. Usage ids: HID Usage Tables, Sensor page 0x20.
// Not derived from the fake hidapi's descriptor builder: these are what other people's firmware sends.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <vector>

namespace imupose::test::hid_examples {

using Bytes = std::vector<std::uint8_t>;

inline Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

inline constexpr std::uint8_t kArray = 0x00;     // Input/Feature (Data,Array,Abs), as the samples
inline constexpr std::uint8_t kVariable = 0x02;  // (Data,Var,Abs)

/// Usage Page (Sensor), Usage (sensor type), Collection (Physical); with `report_id` != 0 a Report ID.
inline Bytes sensor_begin(std::uint8_t type, std::uint8_t report_id = 0) {
  Bytes b{0x05, 0x20, 0x09, type, 0xA1, 0x00};
  if (report_id != 0) b.insert(b.end(), {0x85, report_id});
  return b;
}

/// The samples' feature report: connection type, reporting state, power state, sensor state (8-bit
/// named arrays, Logical collections), report interval (32 bits, ms, exponent 0), change sensitivity
/// (16 bits, exponent -2). Firmware that numbers its selectors from 1 has `selector_min` 1 (each named
/// array's Logical range shifts with it); `interval_min` is the shortest report interval it accepts.
inline Bytes sample_features(std::uint8_t selector_min = 0, std::uint8_t interval_min = 0) {
  const auto lo = selector_min;
  const auto hi = [&](int n) { return static_cast<std::uint8_t>(selector_min + n - 1); };
  return {
      0x05, 0x20,                                                     // Usage Page (Sensor)
      0x0A, 0x09,         0x03,                                       // Usage (Sensor Connection Type)
      0x15, lo,           0x25, hi(3), 0x75, 0x08, 0x95, 0x01,        // Logical lo..lo+2, Size 8, Count 1
      0xA1, 0x02,                                                     // Collection (Logical)
      0x0A, 0x30,         0x08, 0x0A,  0x31, 0x08, 0x0A, 0x32, 0x08,  // PC integrated, attached, external
      0xB1, 0x00,                                                     // Feature (Data,Arr,Abs)
      0xC0,                                                           // End Collection
      0x0A, 0x16,         0x03,                                       // Usage (Reporting State)
      0x15, lo,           0x25, hi(6), 0x75, 0x08, 0x95, 0x01,        // Logical lo..lo+5
      0xA1, 0x02,                                                     // Collection (Logical)
      0x0A, 0x40,         0x08, 0x0A,  0x41, 0x08, 0x0A, 0x42, 0x08,  // no events, all events, threshold
      0x0A, 0x43,         0x08, 0x0A,  0x44, 0x08, 0x0A, 0x45, 0x08,  // ... wake variants
      0xB1, 0x00,         0xC0,                                 // Feature (Data,Arr,Abs), End Collection
      0x0A, 0x19,         0x03,                                 // Usage (Power State)
      0x15, lo,           0x25, hi(6), 0x75, 0x08, 0x95, 0x01,  // Logical lo..lo+5
      0xA1, 0x02,                                               // Collection (Logical)
      0x0A, 0x50,         0x08, 0x0A,  0x51, 0x08, 0x0A, 0x52, 0x08,  // undefined, D0 full power, D1
      0x0A, 0x53,         0x08, 0x0A,  0x54, 0x08, 0x0A, 0x55, 0x08,  // D2, D3, D4 power off
      0xB1, 0x00,         0xC0,                                 // Feature (Data,Arr,Abs), End Collection
      0x0A, 0x01,         0x02,                                 // Usage (Sensor State)
      0x15, lo,           0x25, hi(7), 0x75, 0x08, 0x95, 0x01,  // Logical lo..lo+6
      0xA1, 0x02,                                               // Collection (Logical)
      0x0A, 0x00,         0x08, 0x0A,  0x01, 0x08, 0x0A, 0x02, 0x08, 0x0A, 0x03, 0x08,  // unknown .. no data
      0x0A, 0x04,         0x08, 0x0A,  0x05, 0x08, 0x0A, 0x06, 0x08,                    // .. error
      0xB1, 0x00,         0xC0,                           // Feature, End Collection
      0x0A, 0x0E,         0x03,                           // Usage (Report Interval)
      0x15, interval_min, 0x27, 0xFF,  0xFF, 0xFF, 0xFF,  // Logical interval_min..0xFFFFFFFF
      0x75, 0x20,         0x95, 0x01,  0x55, 0x00,        // Size 32, Count 1, Unit Exponent 0
      0xB1, 0x02,                                         // Feature (Data,Var,Abs)
      0x0A, 0x0F,         0x03,                           // Usage (Change Sensitivity Absolute)
      0x15, 0x00,         0x26, 0xFF,  0xFF,              // Logical 0..65535
      0x75, 0x10,         0x95, 0x01,  0x55, 0x0E,        // Size 16, Count 1, Unit Exponent -2
      0xB1, 0x02,                                         // Feature (Data,Var,Abs)
  };
}
/// Feature data bytes of sample_features(): 4 selectors + interval (4) + sensitivity (2).
inline constexpr std::size_t kSampleFeatureBytes = 10;

/// The samples' input header: sensor state and sensor event named arrays, 8 bits each.
inline Bytes sample_input_state_and_event() {
  return {
      0x05, 0x20,                                                              // Usage Page (Sensor)
      0x0A, 0x01, 0x02,                                                        // Usage (Sensor State)
      0x15, 0x00, 0x25, 0x06, 0x75, 0x08, 0x95, 0x01,                          // Logical 0..6
      0xA1, 0x02,                                                              // Collection (Logical)
      0x0A, 0x00, 0x08, 0x0A, 0x01, 0x08, 0x0A, 0x02, 0x08, 0x0A, 0x03, 0x08,  // state selectors
      0x0A, 0x04, 0x08, 0x0A, 0x05, 0x08, 0x0A, 0x06, 0x08,                    //
      0x81, 0x00, 0xC0,                                      // Input (Data,Arr,Abs), End Collection
      0x0A, 0x02, 0x02,                                      // Usage (Sensor Event)
      0x15, 0x00, 0x25, 0x05, 0x75, 0x08, 0x95, 0x01,        // Logical 0..5
      0xA1, 0x02,                                            // Collection (Logical)
      0x0A, 0x10, 0x08, 0x0A, 0x11, 0x08, 0x0A, 0x12, 0x08,  // unknown, state/property changed
      0x0A, 0x13, 0x08, 0x0A, 0x14, 0x08, 0x0A, 0x15, 0x08,  // data updated, poll, sensitivity
      0x81, 0x00, 0xC0,                                      // Input (Data,Arr,Abs), End Collection
  };
}

/// `Usage (id on the sensor page)`, Logical -32767..32767, Size 16, Count `count`, Unit Exponent
/// `exponent_nibble`, Input(`flags`): the samples' 16-bit data field.
inline Bytes data_field_16(std::uint16_t id, std::uint8_t count, std::uint8_t exponent_nibble,
                           std::uint8_t flags) {
  return {0x0A,
          static_cast<std::uint8_t>(id & 0xFFU),
          static_cast<std::uint8_t>(id >> 8U),
          0x16,
          0x01,
          0x80,
          0x26,
          0xFF,
          0x7F,
          0x75,
          0x10,
          0x95,
          count,
          0x55,
          exponent_nibble,
          0x81,
          flags};
}

/// The samples' magnetometer accuracy named array (8 bits) and the sensor's End Collection.
inline Bytes sample_accuracy_and_end() {
  return {0x0A, 0x88, 0x04, 0x15, 0x00, 0x25, 0x02, 0x75, 0x08, 0x95, 0x01, 0xA1, 0x02,
          0x0A, 0xE0, 0x08, 0x0A, 0xE1, 0x08, 0x0A, 0xE2, 0x08, 0x81, 0x00, 0xC0, 0xC0};
}

inline constexpr std::uint8_t kInclinometer3D = 0x86;
inline constexpr std::uint8_t kDeviceOrientation = 0x8A;
inline constexpr std::uint16_t kTiltX = 0x047F;
inline constexpr std::uint16_t kTiltY = 0x0480;
inline constexpr std::uint16_t kTiltZ = 0x0481;
inline constexpr std::uint16_t kRotationMatrix = 0x0482;
inline constexpr std::uint16_t kQuaternion = 0x0483;

/// The Device Orientation sample as published: quaternion 4 × 16 bits, exponent -2, then the rotation
/// matrix 9 × 16 bits, exponent -1, both `Input (Data,Array,Abs)`; no report ids. Input data: state,
/// event, quaternion X Y Z W (bytes 2..9), matrix M11..M33 (bytes 10..27), accuracy (byte 28).
inline Bytes device_orientation_sample() {
  return cat({sensor_begin(kDeviceOrientation), sample_features(), sample_input_state_and_event(),
              data_field_16(kQuaternion, 4, 0x0E, kArray), data_field_16(kRotationMatrix, 9, 0x0F, kArray),
              sample_accuracy_and_end()});
}

/// Device Orientation with the quaternion `(Data,Var,Abs)` and report id `id`; input data: state,
/// event, X Y Z W (16 bits each, exponent -4), accuracy.
inline Bytes device_orientation_quaternion_variable(std::uint8_t id) {
  return cat({sensor_begin(kDeviceOrientation, id), sample_features(), sample_input_state_and_event(),
              data_field_16(kQuaternion, 4, 0x0C, kVariable), sample_accuracy_and_end()});
}

/// Device Orientation reporting only the rotation matrix (exponent -2, `flags`), report id `id`;
/// input data: state, event, M11..M33, accuracy.
inline Bytes device_orientation_matrix_only(std::uint8_t id, std::uint8_t flags) {
  return cat({sensor_begin(kDeviceOrientation, id), sample_features(), sample_input_state_and_event(),
              data_field_16(kRotationMatrix, 9, 0x0E, flags), sample_accuracy_and_end()});
}

/// Tilt X, Y, Z as three one-value fields (exponent -2, `flags`), the Inclinometer 3D sample's layout,
/// in a collection of usage `type`; input data: state, event, X, Y, Z, accuracy.
inline Bytes tilt_sensor(std::uint8_t type, std::uint8_t id, std::uint8_t flags) {
  return cat({sensor_begin(type, id), sample_features(), sample_input_state_and_event(),
              data_field_16(kTiltX, 1, 0x0E, flags), data_field_16(kTiltY, 1, 0x0E, flags),
              data_field_16(kTiltZ, 1, 0x0E, flags), sample_accuracy_and_end()});
}

/// The Inclinometer 3D sample as published (tilt fields `(Data,Var,Abs)`, no report ids).
inline Bytes inclinometer_sample() {
  return tilt_sensor(kInclinometer3D, 0, kVariable);
}

/// Little-endian int16 bytes, for writing reports by hand.
inline void put16(Bytes& b, std::int16_t v) {
  const auto u = static_cast<std::uint16_t>(v);
  b.push_back(static_cast<std::uint8_t>(u & 0xFFU));
  b.push_back(static_cast<std::uint8_t>(u >> 8U));
}

/// An input report of these sensors: [id,] state = ready (1), event = data updated (3), the 16-bit
/// values, accuracy = high (2).
inline Bytes sample_input_report(std::uint8_t id, const std::vector<std::int16_t>& values) {
  Bytes b;
  if (id != 0) b.push_back(id);
  b.push_back(1);
  b.push_back(3);
  for (auto v : values) put16(b, v);
  b.push_back(2);
  return b;
}

}  // namespace imupose::test::hid_examples
