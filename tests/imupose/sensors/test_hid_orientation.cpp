// Orientation from HID Sensor input reports: descriptors written after the HID Sensors Usages samples
// (tests/support/hid_sensor_examples.hpp), one per accepted representation and flag combination,
// each report written by hand and decoded against hand-computed angles.
//
// The angles: a rotation by θ with cos(θ/2) = 0.8, sin(θ/2) = 0.6 about one axis is the quaternion
// (axis · 0.6, w = 0.8) and θ = 2 atan2(0.6, 0.8) = 1.2870022175865685 rad (73.74°); a matrix with
// cos θ = 0.8, sin θ = 0.6 is a rotation by atan2(0.6, 0.8) = 0.6435011087932844 rad (36.87°).
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "imupose/core/angles.hpp"
#include "imupose/sensors/hid_orientation.hpp"
#include "support/hid_sensor_examples.hpp"

namespace imupose {
namespace {

namespace ex = test::hid_examples;
using Rep = HidSensorLayout::Representation;
using Bytes = std::vector<std::uint8_t>;

constexpr double kHalfAngleRotation = 1.2870022175865685;  // 2 atan2(0.6, 0.8)
constexpr double kMatrixRotation = 0.6435011087932844;     // atan2(0.6, 0.8)
constexpr double kTol = 1e-12;

HidSensorLayout only_sensor(const std::vector<std::uint8_t>& descriptor) {
  const auto d = HidDescriptor::parse(descriptor);
  const auto search = search_hid_orientation_sensors(d);
  EXPECT_TRUE(search.refusals.empty()) << search.refusals.front();
  EXPECT_EQ(search.sensors.size(), 1U);
  return search.sensors.empty() ? HidSensorLayout{} : search.sensors.front();
}

/// Decodes a whole hidraw report (report-id byte first when `id` != 0).
Eigen::Vector3d decode(const HidSensorLayout& s, const std::vector<std::uint8_t>& report, std::uint8_t id,
                       HidOrientationOptions options = {}) {
  EXPECT_EQ(report.size(), s.input_wire_size);
  if (id != 0) {
    EXPECT_EQ(report[0], id);
  }
  Eigen::Vector3d ypr = Eigen::Vector3d::Constant(99.0);
  const std::size_t skip = id != 0 ? 1 : 0;
  EXPECT_TRUE(read_hid_orientation(s, report.data() + skip, report.size() - skip, options, ypr));
  return ypr;
}

void expect_ypr(const Eigen::Vector3d& got, double yaw, double pitch, double roll) {
  EXPECT_NEAR(got(0), yaw, kTol);
  EXPECT_NEAR(got(1), pitch, kTol);
  EXPECT_NEAR(got(2), roll, kTol);
}

TEST(HidOrientation, PublishedDeviceOrientationSampleReadsItsArrayQuaternion) {
  // Quaternion `Input (Data,Array,Abs)`, exponent -2, plus a rotation matrix: the quaternion is used.
  const HidSensorLayout s = only_sensor(ex::device_orientation_sample());
  EXPECT_EQ(s.kind, HidSensorLayout::Kind::kDeviceOrientation);
  EXPECT_EQ(s.representation, Rep::kQuaternion);
  EXPECT_EQ(s.input_report_id, 0);
  EXPECT_EQ(s.input_wire_size, 29U);  // state, event, 4 × 2, 9 × 2, accuracy
  EXPECT_EQ(s.quaternion[0].bit_offset, 16U);
  EXPECT_EQ(s.quaternion[3].bit_offset, 64U);
  EXPECT_EQ(s.quaternion[0].bit_size, 16U);
  EXPECT_EQ(s.quaternion[0].unit_exponent, -2);
  EXPECT_TRUE(s.quaternion[0].is_signed);
  EXPECT_EQ(s.feature_wire_size, ex::kSampleFeatureBytes);
  EXPECT_TRUE(s.report_interval.valid());
  EXPECT_EQ(s.power_full.value, 1);  // D0 is the second enumerator, logical minimum 0
  EXPECT_EQ(s.report_all.value, 1);
  // X, Y, Z, W = 0, 0, 0.60, 0.80 (raw 60, 80 at 10^-2): a yaw about z; the matrix is left at zero,
  // so reading it instead would fail.
  const auto report = ex::sample_input_report(0, {0, 0, 60, 80, 0, 0, 0, 0, 0, 0, 0, 0, 0});
  expect_ypr(decode(s, report, 0), kHalfAngleRotation, 0, 0);
  // The same bytes as W, X, Y, Z: 180° about (0, 0.6, 0.8), R = [-1 0 0; 0 -0.28 0.96; 0 0.96 0.28],
  // so yaw = ±π, pitch = 0, roll = atan2(0.96, 0.28) = 2 atan2(0.6, 0.8).
  const Eigen::Vector3d w_first = decode(s, report, 0, {true, false});
  EXPECT_NEAR(std::abs(w_first(0)), kPi, kTol);
  EXPECT_NEAR(w_first(1), 0.0, kTol);
  EXPECT_NEAR(w_first(2), kHalfAngleRotation, kTol);
}

TEST(HidOrientation, VariableQuaternionWithReportIdPitchAndRoll) {
  const HidSensorLayout s = only_sensor(ex::device_orientation_quaternion_variable(5));
  EXPECT_EQ(s.representation, Rep::kQuaternion);
  EXPECT_EQ(s.input_report_id, 5);
  EXPECT_EQ(s.input_wire_size, 12U);  // id, state, event, 4 × 2, accuracy
  EXPECT_EQ(s.quaternion[0].unit_exponent, -4);
  // 0.6 about y (raw 6000 at 10^-4) → pitch; about x → roll; about -z → negative yaw.
  expect_ypr(decode(s, ex::sample_input_report(5, {0, 6000, 0, 8000}), 5), 0, kHalfAngleRotation, 0);
  expect_ypr(decode(s, ex::sample_input_report(5, {6000, 0, 0, 8000}), 5), 0, 0, kHalfAngleRotation);
  expect_ypr(decode(s, ex::sample_input_report(5, {0, 0, -6000, 8000}), 5), -kHalfAngleRotation, 0, 0);
  // Not normalised on the wire: twice the unit quaternion is the same orientation.
  expect_ypr(decode(s, ex::sample_input_report(5, {0, 12000, 0, 16000}), 5), 0, kHalfAngleRotation, 0);
}

TEST(HidOrientation, RotationMatrixWhereNoQuaternionIsPresentArrayAndVariable) {
  for (const std::uint8_t flags : {ex::kArray, ex::kVariable}) {
    SCOPED_TRACE(flags == ex::kArray ? "Array" : "Variable");
    const HidSensorLayout s = only_sensor(ex::device_orientation_matrix_only(2, flags));
    EXPECT_EQ(s.representation, Rep::kRotationMatrix);
    EXPECT_EQ(s.input_report_id, 2);
    EXPECT_EQ(s.input_wire_size, 22U);  // id, state, event, 9 × 2, accuracy
    EXPECT_EQ(s.rotation_matrix[4].bit_offset, 16U + 4U * 16U);
    // Row-major Rz: [0.8 -0.6 0; 0.6 0.8 0; 0 0 1] (10^-2) → yaw +36.87°; read column-major it would
    // be -36.87°.
    expect_ypr(decode(s, ex::sample_input_report(2, {80, -60, 0, 60, 80, 0, 0, 0, 100}), 2), kMatrixRotation,
               0, 0);
    // Rx: [1 0 0; 0 0.8 -0.6; 0 0.6 0.8] → roll; Ry: [0.8 0 0.6; 0 1 0; -0.6 0 0.8] → pitch.
    expect_ypr(decode(s, ex::sample_input_report(2, {100, 0, 0, 0, 80, -60, 0, 60, 80}), 2), 0, 0,
               kMatrixRotation);
    expect_ypr(decode(s, ex::sample_input_report(2, {80, 0, 60, 0, 100, 0, -60, 0, 80}), 2), 0,
               kMatrixRotation, 0);
  }
}

TEST(HidOrientation, TiltOnlyDeviceOrientationAndInclinometerArrayAndVariable) {
  struct Case {
    const char* name;
    std::vector<std::uint8_t> descriptor;
    std::uint8_t id;
    HidSensorLayout::Kind kind;
  };
  const Case cases[] = {
      {"Device Orientation, tilt only, Variable", ex::tilt_sensor(ex::kDeviceOrientation, 3, ex::kVariable),
       3, HidSensorLayout::Kind::kDeviceOrientation},
      {"Device Orientation, tilt only, Array", ex::tilt_sensor(ex::kDeviceOrientation, 3, ex::kArray), 3,
       HidSensorLayout::Kind::kDeviceOrientation},
      {"Inclinometer 3D sample", ex::inclinometer_sample(), 0, HidSensorLayout::Kind::kInclinometer3D},
      {"Inclinometer 3D, Array, report id", ex::tilt_sensor(ex::kInclinometer3D, 9, ex::kArray), 9,
       HidSensorLayout::Kind::kInclinometer3D},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const HidSensorLayout s = only_sensor(c.descriptor);
    EXPECT_EQ(s.kind, c.kind);
    EXPECT_EQ(s.representation, Rep::kTilt);
    EXPECT_EQ(s.input_report_id, c.id);
    EXPECT_EQ(s.tilt[0].unit_exponent, -2);
    // Tilt X 10.00°, Y -20.00°, Z 30.00° (no Unit item: degrees) → roll 10°, pitch -20°, yaw 30°.
    const auto report = ex::sample_input_report(c.id, {1000, -2000, 3000});
    expect_ypr(decode(s, report, c.id), deg_to_rad(30.0), deg_to_rad(-20.0), deg_to_rad(10.0));
    expect_ypr(decode(s, report, c.id, {false, true}), deg_to_rad(30.0), deg_to_rad(10.0), deg_to_rad(-20.0));
  }
}

TEST(HidOrientation, TiltAsOneFieldListingThreeUsagesArrayAndVariable) {
  // Usage (Tilt X), Usage (Tilt Y), Usage (Tilt Z), Report Count 3: element k takes the k-th usage.
  for (const std::uint8_t flags : {ex::kArray, ex::kVariable}) {
    SCOPED_TRACE(flags == ex::kArray ? "Array" : "Variable");
    const auto descriptor =
        ex::cat({ex::sensor_begin(ex::kInclinometer3D, 4),
                 ex::sample_input_state_and_event(),
                 {0x0A, 0x7F, 0x04, 0x0A, 0x80, 0x04, 0x0A, 0x81, 0x04, 0x16, 0x01, 0x80, 0x26,
                  0xFF, 0x7F, 0x75, 0x10, 0x95, 0x03, 0x55, 0x0F, 0x65, 0x12, 0x81, flags},  // exponent -1,
                                                                                             // Unit (radians)
                 {0xC0}});
    const HidSensorLayout s = only_sensor(descriptor);
    EXPECT_EQ(s.representation, Rep::kTilt);
    EXPECT_EQ(s.tilt[1].bit_offset, s.tilt[0].bit_offset + 16U);
    EXPECT_EQ(s.tilt[2].bit_offset, s.tilt[0].bit_offset + 32U);
    // Radians at 10^-1: X = 0.5 → roll, Y = -0.3 → pitch, Z = 1.2 → yaw.
    Bytes report{4, 1, 3};
    ex::put16(report, 5);
    ex::put16(report, -3);
    ex::put16(report, 12);
    expect_ypr(decode(s, report, 4), 1.2, -0.3, 0.5);
  }
}

TEST(HidOrientation, PreferenceQuaternionThenMatrixThenTilt) {
  using ex::cat;
  const auto matrix_and_tilt = cat({ex::sensor_begin(ex::kDeviceOrientation, 1),
                                    ex::sample_input_state_and_event(),
                                    ex::data_field_16(ex::kTiltX, 1, 0x0E, ex::kVariable),
                                    ex::data_field_16(ex::kTiltY, 1, 0x0E, ex::kVariable),
                                    ex::data_field_16(ex::kTiltZ, 1, 0x0E, ex::kVariable),
                                    ex::data_field_16(ex::kRotationMatrix, 9, 0x0E, ex::kArray),
                                    {0xC0}});
  const HidSensorLayout m = only_sensor(matrix_and_tilt);
  EXPECT_EQ(m.representation, Rep::kRotationMatrix);
  EXPECT_EQ(m.rotation_matrix[0].bit_offset, 16U + 3U * 16U);
  const auto all_three = cat({ex::sensor_begin(ex::kInclinometer3D, 1),
                              ex::sample_input_state_and_event(),
                              ex::data_field_16(ex::kTiltX, 1, 0x0E, ex::kVariable),
                              ex::data_field_16(ex::kTiltY, 1, 0x0E, ex::kVariable),
                              ex::data_field_16(ex::kTiltZ, 1, 0x0E, ex::kVariable),
                              ex::data_field_16(ex::kRotationMatrix, 9, 0x0E, ex::kArray),
                              ex::data_field_16(ex::kQuaternion, 4, 0x0E, ex::kVariable),
                              {0xC0}});
  EXPECT_EQ(only_sensor(all_three).representation, Rep::kQuaternion);
}

TEST(HidOrientation, DegenerateOrTruncatedReportsAreRejected) {
  const HidSensorLayout s = only_sensor(ex::device_orientation_quaternion_variable(5));
  Eigen::Vector3d ypr = Eigen::Vector3d::Constant(7.0);
  const auto zero = ex::sample_input_report(5, {0, 0, 0, 0});
  EXPECT_FALSE(read_hid_orientation(s, zero.data() + 1, zero.size() - 1, {}, ypr));
  const auto good = ex::sample_input_report(5, {0, 0, 0, 8000});
  EXPECT_FALSE(read_hid_orientation(s, good.data() + 1, 8, {}, ypr));  // W lies beyond byte 8
  EXPECT_EQ(ypr, Eigen::Vector3d::Constant(7.0));
  const HidSensorLayout m = only_sensor(ex::device_orientation_matrix_only(2, ex::kArray));
  const auto zero_matrix = ex::sample_input_report(2, {0, 0, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_FALSE(read_hid_orientation(m, zero_matrix.data() + 1, zero_matrix.size() - 1, {}, ypr));
}

}  // namespace
}  // namespace imupose
