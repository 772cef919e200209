#include "imupose/model/detail/binary_io.hpp"
#include "imupose/model/detail/crc32.hpp"

#include <gtest/gtest.h>

#include <string>

namespace imupose::detail {
namespace {

TEST(Crc32, MatchesTheStandardCheckValue) {
  const std::string check = "123456789";
  EXPECT_EQ(crc32(check.data(), check.size()), 0xCBF43926U);
  EXPECT_EQ(crc32(nullptr, 0), 0U);
}

TEST(Crc32, ContinuesAcrossChunks) {
  const std::string a = "12345";
  const std::string b = "6789";
  EXPECT_EQ(crc32(b.data(), b.size(), crc32(a.data(), a.size())), 0xCBF43926U);
}

TEST(ByteIo, RoundTripsEveryType) {
  ByteWriter w;
  w.u8(7);
  w.u16(0xBEEF);
  w.u32(0xDEADBEEF);
  w.i64(-5);
  w.f64(-0.125);
  w.str("walk");
  w.strings({"a", "bc"});
  Eigen::MatrixXd m(2, 3);
  m << 1, 2, 3, 4, 5, 6;
  w.matrix(m);
  w.vector(Eigen::Vector2d(9, 10));
  ByteReader r(w.bytes().data(), w.size(), "test");
  EXPECT_EQ(r.u8(), 7);
  EXPECT_EQ(r.u16(), 0xBEEF);
  EXPECT_EQ(r.u32(), 0xDEADBEEFU);
  EXPECT_EQ(r.i64(), -5);
  EXPECT_EQ(r.f64(), -0.125);
  EXPECT_EQ(r.str(), "walk");
  EXPECT_EQ(r.strings(), (std::vector<std::string>{"a", "bc"}));
  EXPECT_EQ(r.matrix("m", 2, 3), m);
  EXPECT_EQ(r.vector("v", 2), Eigen::Vector2d(9, 10));
  EXPECT_TRUE(r.at_end());
}

TEST(ByteIo, LittleEndianOnTheWire) {
  ByteWriter w;
  w.u32(0x01020304);
  ASSERT_EQ(w.size(), 4U);
  EXPECT_EQ(w.bytes()[0], 0x04);
  EXPECT_EQ(w.bytes()[3], 0x01);
}

TEST(ByteIo, TruncationNamesContextAndOffset) {
  ByteWriter w;
  w.u16(1);
  ByteReader r(w.bytes().data(), w.size(), "section GP0", 100);
  r.u8();
  try {
    r.u32();
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("section GP0 at byte 101"), std::string::npos) << e.what();
  }
}

TEST(ByteIo, RefusesMatrixLargerThanTheBuffer) {
  ByteWriter w;
  w.u32(100000);
  w.u32(100000);  // 10^10 doubles claimed, 0 present: must fail before allocating
  ByteReader r(w.bytes().data(), w.size(), "x");
  EXPECT_THROW(r.matrix("K"), FormatError);
}

TEST(ByteIo, RejectsNonFiniteValues) {
  ByteWriter w;
  w.vector(Eigen::Vector2d(1, std::numeric_limits<double>::quiet_NaN()));
  ByteReader r(w.bytes().data(), w.size(), "x");
  EXPECT_THROW(r.vector("v"), FormatError);
}

TEST(ByteIo, RejectsWrongDimensions) {
  ByteWriter w;
  w.matrix(Eigen::MatrixXd::Zero(2, 2));
  ByteReader r(w.bytes().data(), w.size(), "x");
  EXPECT_THROW(r.matrix("m", 3, 2), FormatError);
}

}  // namespace
}  // namespace imupose::detail
