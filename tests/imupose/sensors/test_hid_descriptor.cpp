// HID report descriptor parser: real-world-shaped descriptors (boot mouse, HID Sensor inclinometer,
// device orientation, a two-sensor hub) and malformed ones (the error names the item and byte offset).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "fakes/hid_descriptor_builder.hpp"
#include "imupose/sensors/hid_descriptor.hpp"
#include "imupose/sensors/hub_report.hpp"
#include "support/hid_sensor_examples.hpp"

namespace imupose {
namespace {

using fake_hid::DescriptorBuilder;
using ::testing::HasSubstr;
using ::testing::Not;

std::string parse_error(const std::vector<std::uint8_t>& bytes) {
  try {
    (void)HidDescriptor::parse(bytes);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "no error";
}

TEST(HidBits, ReadsLittleEndianBitFieldsAcrossBytes) {
  const std::uint8_t data[] = {0xA5, 0x3C, 0xF0, 0x0F, 0x81};
  std::uint32_t v = 0;
  ASSERT_TRUE(detail::hid_read_bits(data, sizeof data, 0, 8, v));
  EXPECT_EQ(v, 0xA5U);
  ASSERT_TRUE(detail::hid_read_bits(data, sizeof data, 4, 8, v));
  EXPECT_EQ(v, 0xCAU);  // high nibble of 0xA5, low nibble of 0x3C
  ASSERT_TRUE(detail::hid_read_bits(data, sizeof data, 3, 32, v));
  EXPECT_EQ(v, ((0x810FF03CA5ULL >> 3U) & 0xFFFFFFFFULL));
  EXPECT_FALSE(detail::hid_read_bits(data, sizeof data, 9, 32, v));  // ends past the buffer
  EXPECT_EQ(detail::hid_sign_extend(0xFFFFU, 16), -1);
  EXPECT_EQ(detail::hid_sign_extend(0x8001U, 16), -32767);
  EXPECT_EQ(detail::hid_sign_extend(0x7U, 4), 7);
  EXPECT_EQ(detail::hid_sign_extend(0x8U, 4), -8);
  std::uint8_t out[3] = {0xFF, 0x00, 0xFF};
  ASSERT_TRUE(detail::hid_write_bits(out, sizeof out, 4, 12, 0xABC));
  EXPECT_EQ(out[0], 0xCF);
  EXPECT_EQ(out[1], 0xAB);
  EXPECT_EQ(out[2], 0xFF);
}

TEST(HidDescriptor, BootMouseNestedCollectionsAndPadding) {
  // The HID 1.11 Appendix E.10 boot mouse, byte for byte.
  const std::vector<std::uint8_t> mouse = {
      0x05, 0x01, 0x09, 0x02, 0xA1, 0x01, 0x09, 0x01, 0xA1, 0x00, 0x05, 0x09, 0x19, 0x01, 0x29, 0x03, 0x15,
      0x00, 0x25, 0x01, 0x95, 0x03, 0x75, 0x01, 0x81, 0x02, 0x95, 0x01, 0x75, 0x05, 0x81, 0x01, 0x05, 0x01,
      0x09, 0x30, 0x09, 0x31, 0x15, 0x81, 0x25, 0x7F, 0x75, 0x08, 0x95, 0x02, 0x81, 0x06, 0xC0, 0xC0};
  const auto d = HidDescriptor::parse(mouse);
  EXPECT_FALSE(d.uses_report_ids());
  ASSERT_EQ(d.collections().size(), 2U);
  EXPECT_EQ(d.collections()[0].usage, hid_usage(0x01, 0x02));
  EXPECT_EQ(d.collections()[0].type, 1);
  EXPECT_EQ(d.collections()[1].usage, hid_usage(0x01, 0x01));
  EXPECT_EQ(d.collections()[1].parent, 0);
  EXPECT_EQ(d.top_level_usage(), hid_usage(0x01, 0x02));
  ASSERT_EQ(d.fields().size(), 3U);
  const HidField& buttons = d.fields()[0];
  EXPECT_EQ(buttons.bit_offset, 0U);
  EXPECT_EQ(buttons.bit_size, 1U);
  EXPECT_EQ(buttons.count, 3U);
  EXPECT_EQ(buttons.usage_at(0), hid_usage(0x09, 1));
  EXPECT_EQ(buttons.usage_at(2), hid_usage(0x09, 3));
  EXPECT_EQ(buttons.collection, 1);
  EXPECT_TRUE(d.fields()[1].is_constant());
  EXPECT_EQ(d.fields()[1].bit_offset, 3U);
  const HidField& xy = d.fields()[2];
  EXPECT_EQ(xy.bit_offset, 8U);
  EXPECT_EQ(xy.logical_min, -127);
  EXPECT_EQ(xy.logical_max, 127);
  EXPECT_TRUE(xy.is_signed());
  EXPECT_EQ(xy.flags, hid_flags::kVariable | hid_flags::kRelative);
  EXPECT_EQ(xy.usage_at(0), hid_usage(0x01, 0x30));
  EXPECT_EQ(xy.usage_at(1), hid_usage(0x01, 0x31));
  const auto y = d.find_value(HidReportKind::kInput, hid_usage(0x01, 0x31));
  ASSERT_TRUE(y.has_value());
  EXPECT_EQ(y->bit_offset, 16U);
  const std::uint8_t report[] = {0x05, 0xFE, 0x03};
  std::int64_t raw = 0;
  ASSERT_TRUE(y->read_raw(report, sizeof report, raw));
  EXPECT_EQ(raw, 3);
  const auto x = d.find_value(HidReportKind::kInput, hid_usage(0x01, 0x30));
  ASSERT_TRUE(x->read_raw(report, sizeof report, raw));
  EXPECT_EQ(raw, -2);
  ASSERT_EQ(d.reports().size(), 1U);
  EXPECT_EQ(d.reports()[0].bit_size, 24U);
  EXPECT_EQ(d.reports()[0].wire_size(false), 3U);
}

TEST(HidDescriptor, InclinometerFieldsPropertiesAndUnitExponent) {
  const auto d = HidDescriptor::parse(fake_hid::inclinometer_3d_descriptor(5, -2));
  EXPECT_TRUE(d.uses_report_ids());
  EXPECT_EQ(d.top_level_usage(), hid_usage(0x20, 0x01));
  const auto sensors = locate_hid_orientation_sensors(d);
  ASSERT_EQ(sensors.size(), 1U);
  const HidSensorLayout& s = sensors[0];
  EXPECT_EQ(s.kind, HidSensorLayout::Kind::kInclinometer3D);
  EXPECT_EQ(d.collections()[static_cast<std::size_t>(s.collection)].usage, hid_sensor::kInclinometer3D);
  EXPECT_EQ(s.input_report_id, 5);
  EXPECT_EQ(s.input_wire_size, 9U);  // id + sensor state + event + 3 × int16
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(s.tilt[a].bit_offset, 16U + 16U * static_cast<unsigned>(a));
    EXPECT_EQ(s.tilt[a].bit_size, 16U);
    EXPECT_TRUE(s.tilt[a].is_signed);
    EXPECT_EQ(s.tilt[a].logical_min, -32767);
    EXPECT_EQ(s.tilt[a].logical_max, 32767);
    EXPECT_EQ(s.tilt[a].unit_exponent, -2);
    EXPECT_EQ(s.tilt[a].unit, hid_sensor::kUnitDegrees);
  }
  // Feature report: connection type, reporting state, power state, sensor state, u32 interval, sensitivity.
  EXPECT_EQ(s.feature_report_id, 5);
  EXPECT_EQ(s.feature_wire_size, 11U);
  EXPECT_EQ(s.report_interval.bit_offset, 32U);
  EXPECT_EQ(s.report_interval.bit_size, 32U);
  EXPECT_FALSE(s.report_interval.is_signed);
  EXPECT_EQ(s.report_interval.logical_max, 0xFFFFFFFFLL);  // 4-byte maximum read unsigned
  EXPECT_EQ(s.report_all.where.bit_offset, 8U);
  EXPECT_EQ(s.report_all.value, 1);  // index of 0x841 in 0x840..0x845, logical minimum 0
  EXPECT_EQ(s.power_full.where.bit_offset, 16U);
  EXPECT_EQ(s.power_full.value, 1);  // index of 0x851 in 0x850..0x855
  // A report: tilt X = 12.34 deg, Y = -0.05 deg, Z = 327.67 deg.
  const std::uint8_t payload[] = {0x01, 0x02, 0xD2, 0x04, 0xFB, 0xFF, 0xFF, 0x7F};
  double v = 0;
  ASSERT_TRUE(s.tilt[0].read(payload, sizeof payload, v));
  EXPECT_NEAR(v, 12.34, 1e-12);
  ASSERT_TRUE(s.tilt[1].read(payload, sizeof payload, v));
  EXPECT_NEAR(v, -0.05, 1e-12);
  ASSERT_TRUE(s.tilt[2].read(payload, sizeof payload, v));
  EXPECT_NEAR(v, 327.67, 1e-12);
}

TEST(HidDescriptor, DeviceOrientationQuaternionIsOneFieldOfFour) {
  const auto d = HidDescriptor::parse(fake_hid::device_orientation_descriptor(2, -4));
  EXPECT_EQ(d.top_level_usage(), hid_sensor::kDeviceOrientation);
  const auto sensors = locate_hid_orientation_sensors(d);
  ASSERT_EQ(sensors.size(), 1U);
  EXPECT_EQ(sensors[0].kind, HidSensorLayout::Kind::kDeviceOrientation);
  EXPECT_EQ(sensors[0].input_wire_size, 11U);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(sensors[0].quaternion[k].bit_offset, 16U + 16U * static_cast<unsigned>(k));
    EXPECT_EQ(sensors[0].quaternion[k].unit_exponent, -4);
  }
}

TEST(HidDescriptor, SensorHubWithTwoSensorsKeepsReportsApart) {
  // Two sensors in one Sensor application collection, each with its own report id.
  DescriptorBuilder b;
  b.usage_page(0x20).usage(0x01).collection(0x01);
  auto strip_app = [](std::vector<std::uint8_t> v, std::size_t head) {
    // inclinometer_3d_descriptor wraps itself in an application collection (6 bytes, 1 trailing End)
    return std::vector<std::uint8_t>(v.begin() + static_cast<std::ptrdiff_t>(head), v.end() - 1);
  };
  b.append(strip_app(fake_hid::inclinometer_3d_descriptor(1), 6));
  DescriptorBuilder orient;
  orient.usage_page(0x20).usage(0x8A).collection(0x00);
  const auto o = fake_hid::device_orientation_descriptor(2);
  orient.append(std::vector<std::uint8_t>(o.begin() + 6, o.end()));  // keeps its End Collection
  b.append(orient.bytes()).end_collection();
  const auto d = HidDescriptor::parse(b.bytes());
  const auto sensors = locate_hid_orientation_sensors(d);
  ASSERT_EQ(sensors.size(), 2U);
  EXPECT_EQ(sensors[0].kind, HidSensorLayout::Kind::kInclinometer3D);
  EXPECT_EQ(sensors[0].input_report_id, 1);
  EXPECT_EQ(sensors[1].kind, HidSensorLayout::Kind::kDeviceOrientation);
  EXPECT_EQ(sensors[1].input_report_id, 2);
  EXPECT_EQ(sensors[1].feature_report_id, 2);
  // Nested: both physical collections sit inside the one application collection.
  EXPECT_EQ(d.collections()[static_cast<std::size_t>(sensors[1].collection)].parent, 0);
  ASSERT_NE(d.find_report(HidReportKind::kInput, 1), nullptr);
  ASSERT_NE(d.find_report(HidReportKind::kInput, 2), nullptr);
  EXPECT_EQ(d.find_report(HidReportKind::kInput, 1)->wire_size(true), 9U);
  EXPECT_EQ(d.find_report(HidReportKind::kInput, 2)->wire_size(true), 11U);
}

TEST(HidDescriptor, UnitExponentNibbleAndFullByteEncodings) {
  for (const auto& [byte, expected] : std::vector<std::pair<std::uint8_t, int>>{
           {0x0E, -2}, {0x07, 7}, {0x08, -8}, {0x0F, -1}, {0x00, 0}, {0xFE, -2}, {0xF9, -7}}) {
    const std::vector<std::uint8_t> desc = {0x05, 0x20, 0x09, 0x01, 0x55, byte,
                                            0x75, 0x08, 0x95, 0x01, 0x81, 0x02};
    const auto d = HidDescriptor::parse(desc);
    ASSERT_EQ(d.fields().size(), 1U);
    EXPECT_EQ(d.fields()[0].unit_exponent, expected) << "byte 0x" << std::hex << int{byte};
  }
}

TEST(HidDescriptor, LogicalRangesSignedAndUnsignedShortForms) {
  DescriptorBuilder b;
  b.usage_page(0xFF00).usage(1).collection(1);
  b.usage(2).raw({0x15, 0x00, 0x25, 0xFF}).report_size(8).report_count(1).input(2);  // 0..255
  b.usage(3).raw({0x15, 0x80, 0x25, 0x7F}).input(2);                                 // -128..127
  b.usage(4).raw({0x16, 0x00, 0x80, 0x26, 0xFF, 0x7F}).report_size(16).input(2);     // -32768..32767
  b.usage(5).raw({0x15, 0x00, 0x26, 0xFF, 0xFF}).input(2);                           // 0..65535
  b.end_collection();
  const auto d = HidDescriptor::parse(b.bytes());
  ASSERT_EQ(d.fields().size(), 4U);
  EXPECT_EQ(d.fields()[0].logical_max, 255);
  EXPECT_FALSE(d.fields()[0].is_signed());
  EXPECT_EQ(d.fields()[1].logical_min, -128);
  EXPECT_TRUE(d.fields()[1].is_signed());
  EXPECT_EQ(d.fields()[2].logical_min, -32768);
  EXPECT_EQ(d.fields()[3].logical_max, 65535);
  const std::uint8_t r[] = {0xFF, 0xFF, 0x00, 0x80, 0xFF, 0xFF};
  std::int64_t v = 0;
  ASSERT_TRUE(HidDescriptor::locator(d.fields()[0]).read_raw(r, sizeof r, v));
  EXPECT_EQ(v, 255);
  ASSERT_TRUE(HidDescriptor::locator(d.fields()[1]).read_raw(r, sizeof r, v));
  EXPECT_EQ(v, -1);
  ASSERT_TRUE(HidDescriptor::locator(d.fields()[2]).read_raw(r, sizeof r, v));
  EXPECT_EQ(v, -32768);
  ASSERT_TRUE(HidDescriptor::locator(d.fields()[3]).read_raw(r, sizeof r, v));
  EXPECT_EQ(v, 65535);
}

TEST(HidDescriptor, PushPopRestoresGlobalState) {
  DescriptorBuilder b;
  b.usage_page(0x20).usage(0x01).collection(1).report_size(8).report_count(1).logical_min(0).logical_max(10);
  b.push().report_size(16).logical_min(-5).usage(2).input(2).pop();
  b.usage(3).input(2).end_collection();
  const auto d = HidDescriptor::parse(b.bytes());
  ASSERT_EQ(d.fields().size(), 2U);
  EXPECT_EQ(d.fields()[0].bit_size, 16U);
  EXPECT_EQ(d.fields()[0].logical_min, -5);
  EXPECT_EQ(d.fields()[1].bit_size, 8U);
  EXPECT_EQ(d.fields()[1].logical_min, 0);
  EXPECT_EQ(d.fields()[1].bit_offset, 16U);
}

TEST(HidDescriptor, ExtendedUsagesAndUsagePageAppliedAtTheMainItem) {
  DescriptorBuilder b;
  b.usage_page(0x20).usage(0x01).collection(1).report_size(8).report_count(2);
  b.usage_extended(hid_usage(0x01, 0x30));  // carries its own page
  b.usage(0x31);                            // 2-byte: takes the page in force at the Input item
  b.usage_page(0x01).input(2);
  b.usage_page(0x20).usage_min(0x47F).usage_max(0x481).report_count(3).report_size(16).input(2);
  b.end_collection();
  const auto d = HidDescriptor::parse(b.bytes());
  ASSERT_EQ(d.fields().size(), 2U);
  EXPECT_EQ(d.fields()[0].usage_at(0), hid_usage(0x01, 0x30));
  EXPECT_EQ(d.fields()[0].usage_at(1), hid_usage(0x01, 0x31));
  EXPECT_EQ(d.fields()[1].usage_at(0), hid_sensor::kTiltX);
  EXPECT_EQ(d.fields()[1].usage_at(2), hid_sensor::kTiltZ);
  EXPECT_EQ(d.fields()[1].usage_count(), 3U);
  const auto tz = d.find_value(HidReportKind::kInput, hid_sensor::kTiltZ);
  ASSERT_TRUE(tz.has_value());
  EXPECT_EQ(tz->bit_offset, 16U + 32U);
}

TEST(HidDescriptor, LongItemsAreSkipped) {
  const std::vector<std::uint8_t> desc = {0x05, 0x01, 0xFE, 0x02, 0xF0, 0xAA, 0xBB, 0x09,
                                          0x30, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02};
  const auto d = HidDescriptor::parse(desc);
  ASSERT_EQ(d.fields().size(), 1U);
  EXPECT_EQ(d.fields()[0].usage_at(0), hid_usage(0x01, 0x30));
}

TEST(HidDescriptor, HubDescriptorParses) {
  const auto d = HidDescriptor::parse(hub_report_descriptor(4));
  EXPECT_EQ(d.top_level_usage(), hid_usage(hub::kUsagePage, hub::kUsage));
  ASSERT_NE(d.find_report(HidReportKind::kInput, hub::kReportId), nullptr);
  EXPECT_EQ(d.find_report(HidReportKind::kInput, hub::kReportId)->wire_size(true), 64U);
  ASSERT_NE(d.find_report(HidReportKind::kFeature, hub::kConfigReportId), nullptr);
  EXPECT_EQ(d.find_report(HidReportKind::kFeature, hub::kConfigReportId)->wire_size(true), hub::kConfigBytes);
  EXPECT_EQ(HidDescriptor::parse(hub_report_descriptor(2))
                .find_report(HidReportKind::kInput, hub::kReportId)
                ->wire_size(true),
            hub::report_size(2));
}

// ---- malformed descriptors: the error names the item and its offset ----
TEST(HidDescriptorErrors, TruncatedItemData) {
  const std::string e = parse_error({0x05, 0x20, 0x26, 0xFF});
  EXPECT_THAT(e, HasSubstr("at byte 2"));
  EXPECT_THAT(e, HasSubstr("Logical Maximum (0x26)"));
  EXPECT_THAT(e, HasSubstr("truncated"));
}

TEST(HidDescriptorErrors, TruncatedLongItem) {
  EXPECT_THAT(parse_error({0x05, 0x20, 0xFE, 0x05, 0x00, 0x01}),
              HasSubstr("at byte 2: Long item (0xFE): truncated data"));
  EXPECT_THAT(parse_error({0xFE, 0x01}), HasSubstr("Long item (0xFE): truncated header"));
}

TEST(HidDescriptorErrors, PopWithoutPush) {
  EXPECT_THAT(parse_error({0x05, 0x01, 0xB4}),
              HasSubstr("at byte 2: Pop (0xB4): Pop without a matching Push"));
}

TEST(HidDescriptorErrors, CollectionsUnbalanced) {
  EXPECT_THAT(parse_error({0x05, 0x01, 0xC0}), HasSubstr("at byte 2: End Collection (0xC0)"));
  EXPECT_THAT(parse_error({0x05, 0x01, 0x09, 0x02, 0xA1, 0x01, 0xA1, 0x00, 0xC0}),
              HasSubstr("at byte 4: Collection (0xA1): not closed"));
}

TEST(HidDescriptorErrors, ReportSizeAbove32Bits) {
  EXPECT_THAT(parse_error({0x75, 0x40, 0x95, 0x01, 0x81, 0x02}),
              HasSubstr("at byte 4: Input (0x81): Report Size 64 exceeds 32 bits"));
}

TEST(HidDescriptorErrors, ReportIdRules) {
  EXPECT_THAT(parse_error({0x85, 0x00}), HasSubstr("at byte 0: Report ID (0x85): report ID 0"));
  EXPECT_THAT(parse_error({0x75, 0x08, 0x95, 0x01, 0x81, 0x02, 0x85, 0x01, 0x81, 0x02}),
              HasSubstr("at byte 6: Report ID (0x85): Report ID after main items that had none"));
}

TEST(HidDescriptorErrors, ReservedAndUnknownItems) {
  EXPECT_THAT(parse_error({0x0C}), HasSubstr("at byte 0: reserved item type (0x0C)"));
  EXPECT_THAT(parse_error({0x05, 0x01, 0xD5, 0x01}), HasSubstr("at byte 2: reserved global item (0xD5)"));
  EXPECT_THAT(parse_error({0x05, 0x01, 0x00}), HasSubstr("at byte 2: reserved main item (0x00)"));
}

TEST(HidDescriptorErrors, UsageRangeProblems) {
  EXPECT_THAT(parse_error({0x29, 0x03}),
              HasSubstr("Usage Maximum (0x29): Usage Maximum without a Usage Minimum"));
  EXPECT_THAT(parse_error({0x05, 0x09, 0x19, 0x05, 0x29, 0x01}), HasSubstr("below Usage Minimum"));
  EXPECT_THAT(parse_error({0x19, 0x01, 0x75, 0x01, 0x95, 0x01, 0x81, 0x02}),
              HasSubstr("Input (0x81): Usage Minimum without"));
}

TEST(HidDescriptorErrors, ReportTooLong) {
  // 0xFFFF × 32 bits: far above hidraw's 4096-byte report buffer.
  EXPECT_THAT(parse_error({0x75, 0x20, 0x96, 0xFF, 0xFF, 0x81, 0x02}),
              HasSubstr("at byte 5: Input (0x81): Input report 0 grows beyond"));
}

// ---- orientation collections that cannot be used: the refusal names what is missing ----------------

std::vector<std::string> refusals(const std::vector<std::uint8_t>& bytes) {
  const auto search = search_hid_orientation_sensors(HidDescriptor::parse(bytes));
  EXPECT_TRUE(search.sensors.empty());
  return search.refusals;
}

namespace ex = test::hid_examples;

std::vector<std::uint8_t> orientation_with(std::initializer_list<ex::Bytes> data_fields) {
  ex::Bytes b = ex::cat({ex::sensor_begin(ex::kDeviceOrientation, 1), ex::sample_input_state_and_event()});
  for (const auto& f : data_fields) b.insert(b.end(), f.begin(), f.end());
  b.push_back(0xC0);
  return b;
}

TEST(HidOrientationRefusal, QuaternionWithThreeValuesNamesCountAndReport) {
  const auto bytes = orientation_with({ex::data_field_16(ex::kQuaternion, 3, 0x0E, ex::kArray)});
  const auto r = refusals(bytes);
  ASSERT_EQ(r.size(), 1U);
  // Its Input item: after the 8-byte collection header, the 73 bytes of sensor state and event and the
  // field's 15 bytes of global items, at byte 8 + 73 + 15 = 96.
  EXPECT_EQ(
      r[0],
      "Device Orientation collection (0x20:0x008A) at descriptor byte 4: quaternion field (0x20:0x0483) has "
      "report count 3, need 4 (input report 1, descriptor byte 96)");
}

TEST(HidOrientationRefusal, ConstantRelativeAndSplitFieldsAreNamed) {
  EXPECT_THAT(refusals(orientation_with({ex::data_field_16(ex::kQuaternion, 4, 0x0E, 0x01)})).at(0),
              HasSubstr("quaternion field (0x20:0x0483) is Constant, need Data (input report 1"));
  EXPECT_THAT(refusals(orientation_with({ex::data_field_16(ex::kRotationMatrix, 9, 0x0E, 0x06)})).at(0),
              HasSubstr("rotation matrix field (0x20:0x0482) is Relative, need Absolute (input report 1"));
  EXPECT_THAT(refusals(orientation_with({ex::data_field_16(ex::kRotationMatrix, 6, 0x0E, ex::kArray)})).at(0),
              HasSubstr("rotation matrix field (0x20:0x0482) has report count 6, need 9"));
  // Tilt Y and Z moved to report 2.
  const auto split = orientation_with({ex::data_field_16(ex::kTiltX, 1, 0x0E, ex::kVariable),
                                       {0x85, 0x02},
                                       ex::data_field_16(ex::kTiltY, 1, 0x0E, ex::kVariable),
                                       ex::data_field_16(ex::kTiltZ, 1, 0x0E, ex::kVariable)});
  EXPECT_THAT(refusals(split).at(0),
              HasSubstr("tilt X/Y/Z fields are in input reports 1, 2, 2, need one report"));
  // Two quaternion fields of 2 values in different reports.
  const auto halves = orientation_with({ex::data_field_16(ex::kQuaternion, 2, 0x0E, ex::kArray),
                                        {0x85, 0x02},
                                        ex::data_field_16(ex::kQuaternion, 2, 0x0E, ex::kArray)});
  EXPECT_THAT(refusals(halves).at(0),
              HasSubstr("quaternion field (0x20:0x0483) values are split across input reports 1 and 2"));
  // Only tilt X and Y: tilt Z is named.
  const auto two_axes = orientation_with({ex::data_field_16(ex::kTiltX, 1, 0x0E, ex::kVariable),
                                          ex::data_field_16(ex::kTiltY, 1, 0x0E, ex::kVariable)});
  EXPECT_THAT(refusals(two_axes).at(0), HasSubstr(": no tilt Z (0x20:0x0481) input field"));
}

TEST(HidOrientationRefusal, NoDataFieldsAndTheBrokenRepresentationsAreListed) {
  EXPECT_THAT(refusals(orientation_with({})).at(0),
              HasSubstr(": no quaternion (0x20:0x0483), rotation matrix (0x20:0x0482) or tilt X/Y/Z "
                        "(0x20:0x047F..0x0481) input field"));
  // 0x0484 is Magnetic Flux, not a rotation matrix: nine values of it are no orientation.
  EXPECT_THAT(refusals(orientation_with({ex::data_field_16(0x0484, 9, 0x0E, ex::kArray)})).at(0),
              HasSubstr(": no quaternion (0x20:0x0483), rotation matrix (0x20:0x0482)"));
  const auto both_broken = orientation_with({ex::data_field_16(ex::kQuaternion, 3, 0x0E, ex::kArray),
                                             ex::data_field_16(ex::kRotationMatrix, 8, 0x0E, ex::kArray)});
  const std::string r = refusals(both_broken).at(0);
  EXPECT_THAT(r, HasSubstr("quaternion field (0x20:0x0483) has report count 3, need 4"));
  EXPECT_THAT(r, HasSubstr("; rotation matrix field (0x20:0x0482) has report count 8, need 9"));
  EXPECT_THAT(r, Not(HasSubstr("tilt")));
}

TEST(HidOrientationRefusal, AUsableSensorBesideABrokenOneIsKept) {
  // Two top-level sensors; the broken one gets report id 2 (byte 7 of its collection header).
  auto second = orientation_with({ex::data_field_16(ex::kQuaternion, 3, 0x0E, ex::kArray)});
  second[7] = 0x02;
  const auto search = search_hid_orientation_sensors(
      HidDescriptor::parse(ex::cat({ex::device_orientation_quaternion_variable(1), second})));
  ASSERT_EQ(search.sensors.size(), 1U);
  EXPECT_EQ(search.sensors[0].input_report_id, 1);
  ASSERT_EQ(search.refusals.size(), 1U);
  EXPECT_THAT(search.refusals[0], HasSubstr("(input report 2,"));
}

}  // namespace
}  // namespace imupose
