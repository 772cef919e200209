// Body-hub report: byte layout, CRC-16/CCITT-FALSE, encoder/decoder round trip, rejected reports
// (CRC, length, id, version, site count), sequence gaps, timestamps, quaternion → ypr.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "imupose/core/angles.hpp"
#include "imupose/sensors/hub_report.hpp"

namespace imupose {
namespace {

HubReport sample_report(std::uint16_t seq) {
  HubReport r;
  r.site_count = 4;
  r.sequence = seq;
  for (std::size_t k = 0; k < 4; ++k) {
    HubSite& s = r.sites[k];
    s.timestamp_us = 1000000U + 250U * static_cast<std::uint32_t>(k);
    const Eigen::Quaterniond q = ypr_to_quaternion(0.1 * static_cast<double>(k), -0.2, 0.3);
    s.set_quaternion(q.w(), q.x(), q.y(), q.z());
    s.status = hub::kSitePresent | hub::kSiteFresh | static_cast<std::uint8_t>(3U << hub::kSiteAccuracyShift);
  }
  return r;
}

std::vector<std::uint8_t> with_byte(std::vector<std::uint8_t> v, std::size_t i, std::uint8_t value) {
  v.at(i) = value;
  return v;
}

TEST(Crc16, CcittFalseCheckValue) {
  const char* check = "123456789";
  EXPECT_EQ(detail::crc16_ccitt_false(check, 9), 0x29B1);
  EXPECT_EQ(detail::crc16_ccitt_false(check + 4, 5, detail::crc16_ccitt_false(check, 4)), 0x29B1);
  EXPECT_EQ(detail::crc16_ccitt_false(check, 0), 0xFFFF);
}

TEST(HubReport, ByteLayoutIsAsSpecified) {
  HubReport r;
  r.site_count = 4;
  r.sequence = 0x1234;
  r.flags = hub::kFlagClockRestart;
  r.sites[1].timestamp_us = 0xA1B2C3D4U;
  r.sites[1].q14 = {16384, -1, 2, -16384};
  r.sites[1].status = 0x3B;
  const auto b = encode_hub_report(r);
  ASSERT_EQ(b.size(), 64U);
  EXPECT_EQ(b[0], 0x21);
  EXPECT_EQ(b[1], 1);
  EXPECT_EQ(b[2], 4);
  EXPECT_EQ(b[3], 0x01);
  EXPECT_EQ(b[4], 0x34);
  EXPECT_EQ(b[5], 0x12);
  const std::size_t s1 = 6 + 14;
  EXPECT_EQ(b[s1 + 0], 0xD4);
  EXPECT_EQ(b[s1 + 3], 0xA1);
  EXPECT_EQ(b[s1 + 4], 0x00);  // w = 16384 = 0x4000
  EXPECT_EQ(b[s1 + 5], 0x40);
  EXPECT_EQ(b[s1 + 6], 0xFF);  // x = -1
  EXPECT_EQ(b[s1 + 7], 0xFF);
  EXPECT_EQ(b[s1 + 10], 0x00);  // z = -16384 = 0xC000
  EXPECT_EQ(b[s1 + 11], 0xC0);
  EXPECT_EQ(b[s1 + 12], 0x3B);
  EXPECT_EQ(b[s1 + 13], 0x00);
  const std::uint16_t crc = detail::crc16_ccitt_false(b.data(), 62);
  EXPECT_EQ(b[62], crc & 0xFF);
  EXPECT_EQ(b[63], crc >> 8);
}

TEST(HubReport, RoundTrip) {
  const HubReport r = sample_report(7);
  const auto bytes = encode_hub_report(r);
  HubDecoder dec;
  HubReport out;
  ASSERT_TRUE(dec.decode(bytes, out));
  EXPECT_EQ(out.site_count, 4);
  EXPECT_EQ(out.sequence, 7);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(out.sites[k].timestamp_us, r.sites[k].timestamp_us);
    EXPECT_EQ(out.sites[k].q14, r.sites[k].q14);
    EXPECT_EQ(out.sites[k].status, r.sites[k].status);
    EXPECT_TRUE(out.sites[k].usable());
    EXPECT_EQ(out.sites[k].accuracy(), 3);
    Eigen::Vector3d ypr;
    ASSERT_TRUE(out.sites[k].ypr(ypr));
    // Q14 quantisation: 1/16384 per component → well under 1e-3 rad.
    EXPECT_NEAR(ypr(0), 0.1 * static_cast<double>(k), 1e-3);
    EXPECT_NEAR(ypr(1), -0.2, 1e-3);
    EXPECT_NEAR(ypr(2), 0.3, 1e-3);
  }
  EXPECT_EQ(dec.counters().reports, 1U);
  EXPECT_EQ(dec.counters().rejected(), 0U);
}

TEST(HubReport, EveryBitFlipIsACrcError) {
  const auto good = encode_hub_report(sample_report(1));
  HubDecoder dec;
  HubReport out;
  std::uint64_t rejected = 0;
  // Bytes 3.. (flags onward): flips in id/version/count are caught earlier by their own checks.
  for (std::size_t i = 3; i < good.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      auto bad = good;
      bad[i] = static_cast<std::uint8_t>(bad[i] ^ (1U << bit));
      EXPECT_FALSE(dec.decode(bad, out)) << "byte " << i << " bit " << bit;
      ++rejected;
    }
  }
  EXPECT_EQ(dec.counters().crc_errors, rejected);
  EXPECT_EQ(dec.counters().reports, 0U);
}

TEST(HubReport, WrongLengthIdVersionSiteCount) {
  const auto good = encode_hub_report(sample_report(1));
  HubDecoder dec;
  HubReport out;
  out.sequence = 999;
  auto shorter = good;
  shorter.pop_back();
  EXPECT_FALSE(dec.decode(shorter, out));
  auto longer = good;
  longer.push_back(0);
  EXPECT_FALSE(dec.decode(longer, out));
  EXPECT_FALSE(dec.decode(good.data(), 5, out));
  EXPECT_EQ(dec.counters().length_errors, 3U);
  const auto id = with_byte(good, 0, 0x20);
  EXPECT_FALSE(dec.decode(id, out));
  EXPECT_EQ(dec.counters().report_id_errors, 1U);
  const auto ver = with_byte(good, 1, 2);
  EXPECT_FALSE(dec.decode(ver, out));
  EXPECT_EQ(dec.counters().version_errors, 1U);
  const auto zero = with_byte(good, 2, 0);
  EXPECT_FALSE(dec.decode(zero, out));
  const auto nine = with_byte(good, 2, 9);
  EXPECT_FALSE(dec.decode(nine, out));
  EXPECT_EQ(dec.counters().site_count_errors, 2U);
  const auto three = with_byte(good, 2, 3);  // claims 3 sites in a 4-site-long report
  EXPECT_FALSE(dec.decode(three, out));
  EXPECT_EQ(dec.counters().length_errors, 4U);
  EXPECT_EQ(out.sequence, 999);  // untouched on failure
  EXPECT_EQ(dec.counters().reports, 0U);
}

TEST(HubReport, SequenceGapsCountLostReportsAcrossTheWrap) {
  HubDecoder dec;
  HubReport out;
  for (std::uint16_t seq : {65534, 65535, 0, 1, 5, 6})
    ASSERT_TRUE(dec.decode(encode_hub_report(sample_report(seq)), out));
  EXPECT_EQ(dec.counters().lost_reports, 3U);  // 2, 3, 4
  dec.reset_sequence();
  ASSERT_TRUE(dec.decode(encode_hub_report(sample_report(100)), out));
  EXPECT_EQ(dec.counters().lost_reports, 3U);
}

TEST(HubReport, OtherSiteCountsAndEncoderLimits) {
  HubReport r = sample_report(3);
  r.site_count = 1;
  const auto one = encode_hub_report(r);
  EXPECT_EQ(one.size(), hub::report_size(1));
  HubDecoder dec;
  HubReport out;
  ASSERT_TRUE(dec.decode(one, out));
  EXPECT_EQ(out.site_count, 1);
  EXPECT_EQ(out.sites[1].status, 0);  // sites beyond the count are cleared
  r.site_count = 0;
  EXPECT_THROW(encode_hub_report(r), InvalidArgument);
  std::uint8_t small[10];
  r.site_count = 4;
  EXPECT_EQ(encode_hub_report(r, small, sizeof small), 0U);
}

TEST(HubReport, StatusDecidesUsability) {
  HubSite s;
  s.status = hub::kSitePresent | hub::kSiteFresh;
  EXPECT_TRUE(s.usable());
  s.status = hub::kSitePresent;  // repeated sample
  EXPECT_FALSE(s.usable());
  s.status = hub::kSitePresent | hub::kSiteFresh | hub::kSiteError;
  EXPECT_FALSE(s.usable());
  s.status = hub::kSiteFresh;
  EXPECT_FALSE(s.usable());
  s.q14 = {0, 0, 0, 0};
  Eigen::Vector3d ypr(9, 9, 9);
  EXPECT_FALSE(s.ypr(ypr));
  EXPECT_EQ(ypr(0), 9);
}

TEST(HubReport, SiteTimesAreRelativeToTheNewestSampleAndSurviveClockWrap) {
  HubReport r;
  r.site_count = 3;
  r.sites[0].timestamp_us = 0xFFFFFF00U;  // 256 µs before the wrap
  r.sites[1].timestamp_us = 0x00000100U;  // newest: 256 µs after it
  r.sites[2].timestamp_us = 0x00000000U;
  for (auto& s : r.sites) s.status = hub::kSitePresent | hub::kSiteFresh;
  const std::int64_t host = 5000000;
  EXPECT_EQ(hub_site_utime(r, 1, host), host);
  EXPECT_EQ(hub_site_utime(r, 0, host), host - 512);
  EXPECT_EQ(hub_site_utime(r, 2, host), host - 256);
}

TEST(HubReport, ConfigFeatureReport) {
  const auto c = encode_hub_config(2500, true);
  const std::array<std::uint8_t, 7> expected{0x22, 0xC4, 0x09, 0x00, 0x00, 0x01, 0x00};
  EXPECT_EQ(c, expected);
}

}  // namespace
}  // namespace imupose
