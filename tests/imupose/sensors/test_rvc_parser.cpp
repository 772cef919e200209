#include "imupose/sensors/rvc_parser.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

using imupose::encode_rvc;
using imupose::make_rvc_packet;
using imupose::RvcPacket;
using imupose::RvcParser;

RvcPacket sample_packet(std::uint8_t index) {
  RvcPacket p;
  p.index = index;
  p.yaw_cdeg = static_cast<std::int16_t>(-12345 + index);
  p.pitch_cdeg = static_cast<std::int16_t>(4321 - index);
  p.roll_cdeg = static_cast<std::int16_t>(-17999 + 3 * index);
  p.accel_mg = {static_cast<std::int16_t>(-5), 12, 1003};
  return p;
}

std::vector<RvcPacket> feed_all(RvcParser& parser, const std::vector<std::uint8_t>& bytes) {
  std::vector<RvcPacket> out;
  parser.feed(bytes.data(), bytes.size(), [&](const RvcPacket& p) { out.push_back(p); });
  return out;
}

void append(std::vector<std::uint8_t>& v, const RvcPacket& p) {
  const auto b = encode_rvc(p);
  v.insert(v.end(), b.begin(), b.end());
}

TEST(RvcParser, KnownBytesDecode) {
  // A packet written out by hand from the datasheet layout: index 0x2A, yaw 90.00 deg (9000 =
  // 0x2328), pitch -1.00 deg (-100 = 0xFF9C), roll 0.5 deg (50), accel (0, -1 mg, 1000 mg).
  std::vector<std::uint8_t> b = {0xAA, 0xAA, 0x2A, 0x28, 0x23, 0x9C, 0xFF, 0x32, 0x00,
                                 0x00, 0x00, 0xFF, 0xFF, 0xE8, 0x03, 0x00, 0x00, 0x00};
  unsigned sum = 0;
  for (std::size_t i = 2; i < 18; ++i) sum += b[i];
  b.push_back(static_cast<std::uint8_t>(sum & 0xFF));
  RvcParser parser;
  const auto got = feed_all(parser, b);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].index, 0x2A);
  EXPECT_EQ(got[0].yaw_cdeg, 9000);
  EXPECT_EQ(got[0].pitch_cdeg, -100);
  EXPECT_EQ(got[0].roll_cdeg, 50);
  EXPECT_EQ(got[0].accel_mg[1], -1);
  EXPECT_EQ(got[0].accel_mg[2], 1000);
  EXPECT_NEAR(got[0].ypr_rad()[0], EIGEN_PI / 2, 1e-15);
  EXPECT_NEAR(got[0].ypr_rad()[1], -1.0 * EIGEN_PI / 180, 1e-15);
  EXPECT_NEAR(got[0].accel_mps2()[2], 9.80665, 1e-12);
  // The encoder produces exactly these bytes.
  const auto enc = encode_rvc(got[0]);
  EXPECT_TRUE(std::equal(enc.begin(), enc.end(), b.begin()));
  EXPECT_EQ(parser.counters().packets, 1u);
  EXPECT_EQ(parser.counters().corrupt_packets, 0u);
  EXPECT_EQ(parser.counters().skipped_bytes, 0u);
}

TEST(RvcParser, StreamOfValidPackets) {
  std::vector<std::uint8_t> bytes;
  for (int i = 0; i < 300; ++i) append(bytes, sample_packet(static_cast<std::uint8_t>(i)));
  RvcParser parser;
  const auto got = feed_all(parser, bytes);
  ASSERT_EQ(got.size(), 300u);
  for (int i = 0; i < 300; ++i) {
    EXPECT_EQ(got[static_cast<std::size_t>(i)].index, static_cast<std::uint8_t>(i));
    EXPECT_EQ(got[static_cast<std::size_t>(i)].roll_cdeg,
              sample_packet(static_cast<std::uint8_t>(i)).roll_cdeg);
  }
  EXPECT_EQ(parser.counters().lost_packets, 0u);  // the index wraps 255 -> 0 without a gap
  EXPECT_EQ(parser.counters().bytes, bytes.size());
}

TEST(RvcParser, SplitAcrossReadsAtEveryOffset) {
  std::vector<std::uint8_t> bytes;
  for (int i = 0; i < 3; ++i) append(bytes, sample_packet(static_cast<std::uint8_t>(i)));
  for (std::size_t cut = 0; cut <= bytes.size(); ++cut) {
    RvcParser parser;
    std::vector<RvcPacket> got;
    parser.feed(bytes.data(), cut, [&](const RvcPacket& p) { got.push_back(p); });
    parser.feed(bytes.data() + cut, bytes.size() - cut, [&](const RvcPacket& p) { got.push_back(p); });
    ASSERT_EQ(got.size(), 3u) << "cut at " << cut;
    EXPECT_EQ(got[2].index, 2);
  }
}

TEST(RvcParser, ChecksumErrorIsCountedAndNextPacketKept) {
  std::vector<std::uint8_t> bytes;
  append(bytes, sample_packet(1));
  auto bad = encode_rvc(sample_packet(2));
  bad[18] ^= 0x01;
  bytes.insert(bytes.end(), bad.begin(), bad.end());
  append(bytes, sample_packet(3));
  RvcParser parser;
  const auto got = feed_all(parser, bytes);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].index, 1);
  EXPECT_EQ(got[1].index, 3);
  EXPECT_EQ(parser.counters().corrupt_packets, 1u);
  EXPECT_EQ(parser.counters().skipped_bytes, 19u);  // the whole corrupt packet
  EXPECT_EQ(parser.counters().lost_packets, 1u);    // index 2 never arrived
}

TEST(RvcParser, TruncatedPacketResyncsOnNextHeader) {
  // A packet cut after 10 bytes (sensor reset mid-packet), then a good one: the candidate that spans
  // both fails its checksum and the parser finds the real header inside it.
  std::vector<std::uint8_t> bytes;
  const auto a = encode_rvc(sample_packet(7));
  bytes.insert(bytes.end(), a.begin(), a.begin() + 10);
  append(bytes, sample_packet(8));
  append(bytes, sample_packet(9));
  RvcParser parser;
  const auto got = feed_all(parser, bytes);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].index, 8);
  EXPECT_EQ(got[1].index, 9);
  EXPECT_EQ(parser.counters().corrupt_packets, 1u);
  EXPECT_EQ(parser.counters().skipped_bytes, 10u);
}

TEST(RvcParser, GarbageBetweenPacketsIsSkippedAndCounted) {
  std::vector<std::uint8_t> bytes = {0x00, 0x13, 0xAA, 0x55, 0xFF};
  append(bytes, sample_packet(1));
  for (std::uint8_t g : {0x01, 0x02, 0x03}) bytes.push_back(g);
  append(bytes, sample_packet(2));
  RvcParser parser;
  const auto got = feed_all(parser, bytes);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(parser.counters().skipped_bytes, 8u);
  EXPECT_EQ(parser.counters().corrupt_packets, 0u);
}

TEST(RvcParser, RunOfHeaderBytesBeforePacket) {
  std::vector<std::uint8_t> bytes = {0xAA, 0xAA, 0xAA, 0xAA, 0xAA};
  append(bytes, sample_packet(5));
  RvcParser parser;
  const auto got = feed_all(parser, bytes);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].index, 5);
  EXPECT_EQ(parser.counters().skipped_bytes, 5u);
}

TEST(RvcParser, OutOfRangeAngleWithValidChecksumIsRejected) {
  RvcPacket p = sample_packet(1);
  p.pitch_cdeg = 9001;  // beyond +90 deg: not a reading the sensor can produce
  std::vector<std::uint8_t> bytes;
  append(bytes, p);
  append(bytes, sample_packet(2));
  RvcParser parser;
  const auto got = feed_all(parser, bytes);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].index, 2);
  EXPECT_EQ(parser.counters().corrupt_packets, 1u);
}

TEST(RvcParser, RandomGarbageNeverCrashesAndRecovers) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<std::uint8_t> bytes;
  for (int i = 0; i < 20000; ++i) bytes.push_back(static_cast<std::uint8_t>(byte(rng)));
  RvcParser parser;
  std::size_t garbage_packets = 0;
  parser.feed(bytes.data(), bytes.size(), [&](const RvcPacket&) { ++garbage_packets; });
  // Only a few random candidates can pass an 8-bit checksum plus the range check.
  EXPECT_LT(garbage_packets, 20u);
  EXPECT_EQ(parser.counters().bytes, bytes.size());
  std::vector<std::uint8_t> good;
  for (int i = 0; i < 5; ++i) append(good, sample_packet(static_cast<std::uint8_t>(100 + i)));
  std::vector<RvcPacket> got;
  parser.feed(good.data(), good.size(), [&](const RvcPacket& p) { got.push_back(p); });
  ASSERT_GE(got.size(), 4u);  // at most the first one can be eaten by a trailing garbage candidate
  EXPECT_EQ(got.back().index, 104);
}

TEST(RvcParser, ResetDropsPartialCandidateAndIndexHistory) {
  RvcParser parser;
  const auto a = encode_rvc(sample_packet(1));
  parser.feed(a.data(), a.size(), [](const RvcPacket&) {});
  parser.feed(a.data(), 7, [](const RvcPacket&) {});
  EXPECT_EQ(parser.pending(), 7u);
  parser.reset();
  EXPECT_EQ(parser.pending(), 0u);
  const auto b = encode_rvc(sample_packet(50));
  std::size_t n = parser.feed(b.data(), b.size(), [](const RvcPacket&) {});
  EXPECT_EQ(n, 1u);
  EXPECT_EQ(parser.counters().lost_packets, 0u);
  EXPECT_EQ(parser.counters().skipped_bytes, 7u);
}

TEST(RvcEncoder, RadiansRoundToCentidegreesAndClamp) {
  const RvcPacket p = make_rvc_packet(3, Eigen::Vector3d(0.1, -0.2, 3.5), Eigen::Vector3d(0, 0, 9.80665));
  EXPECT_EQ(p.index, 3);
  EXPECT_EQ(p.yaw_cdeg, std::lround(0.1 * 18000 / EIGEN_PI));
  EXPECT_EQ(p.pitch_cdeg, std::lround(-0.2 * 18000 / EIGEN_PI));
  // 3.5 rad wraps to 3.5 - 2 pi.
  EXPECT_EQ(p.roll_cdeg, std::lround((3.5 - 2 * EIGEN_PI) * 18000 / EIGEN_PI));
  EXPECT_EQ(p.accel_mg[2], 1000);
  const RvcPacket q = make_rvc_packet(0, Eigen::Vector3d(0, 2.0, 0));
  EXPECT_EQ(q.pitch_cdeg, 9000);  // pitch clamped to +90 deg
}

}  // namespace
