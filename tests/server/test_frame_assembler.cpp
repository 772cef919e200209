// Frame assembly (ages, degraded, hold timeout) and the rate timer, on injected times (no timed tests).
#include "server/frame_assembler.hpp"

#include <gtest/gtest.h>

#include "imupose/core/error.hpp"

namespace {

using namespace imupose;
using namespace imupose::server;

SiteSample sample(int site, std::int64_t t, double pitch) {
  SiteSample s;
  s.site = site;
  s.utime = t;
  s.ypr = Eigen::Vector3d(0.1, pitch, -0.2);
  return s;
}

TEST(FrameAssembler, AgesDegradedAndHold) {
  FrameAssembler a(FrameAssembler::Settings{3, 50000, 200000});
  AssembledFrame f = a.make_frame();
  EXPECT_FALSE(a.assemble(1000, f));  // nothing yet: every site missing
  EXPECT_EQ(f.missing_mask, 0b111u);
  EXPECT_EQ(f.age_us[0], -1);

  a.add(sample(0, 1'000'000, 0.1), 1'000'100);
  a.add(sample(1, 1'010'000, 0.2), 1'010'050);
  a.add(sample(2, 1'020'000, 0.3), 1'020'070);
  ASSERT_TRUE(a.assemble(1'030'000, f));
  EXPECT_EQ(f.age_us[0], 30000);
  EXPECT_EQ(f.age_us[1], 20000);
  EXPECT_EQ(f.age_us[2], 10000);
  EXPECT_EQ(f.degraded_mask, 0u);
  EXPECT_EQ(f.held_mask, 0u);
  EXPECT_EQ(f.newest_utime, 1'020'000);
  EXPECT_EQ(f.newest_arrival, 1'020'070);
  EXPECT_DOUBLE_EQ(f.ypr(1, 2), 0.3);

  // Site 0 stops; 1 and 2 go on.
  a.add(sample(1, 1'060'000, 0.25), 0);
  a.add(sample(2, 1'060'000, 0.35), 0);
  ASSERT_TRUE(a.assemble(1'060'000, f));
  EXPECT_EQ(f.degraded_mask, 0b001u);  // age 60 ms > 50 ms
  EXPECT_EQ(f.held_mask, 0b001u);
  EXPECT_DOUBLE_EQ(f.ypr(1, 0), 0.1);     // held value
  ASSERT_TRUE(a.assemble(1'200'000, f));  // exactly at the hold bound: still held
  EXPECT_EQ(f.age_us[0], 200000);
  EXPECT_FALSE(a.assemble(1'200'001, f));  // beyond: missing, frame unusable
  EXPECT_EQ(f.missing_mask, 0b001u);
  EXPECT_EQ(f.degraded_mask, 0b111u);  // the others are now old too (140 ms)

  // An out-of-order (older) sample does not replace a newer one.
  a.add(sample(1, 1'050'000, 9.0), 0);
  a.assemble(1'060'000, f);
  EXPECT_DOUBLE_EQ(f.ypr(1, 1), 0.25);
  // Out-of-range site and NaN samples are ignored.
  a.add(sample(7, 2'000'000, 0.0), 0);
  SiteSample nan = sample(2, 2'000'000, std::nan(""));
  a.add(nan, 0);
  EXPECT_EQ(a.sample_utime(2), 1'060'000);
  a.clear();
  EXPECT_EQ(a.sample_utime(1), 0);
}

TEST(FrameAssembler, SampleAfterFrameTimeHasAgeZero) {
  FrameAssembler a(FrameAssembler::Settings{1, 1000, 2000});
  AssembledFrame f = a.make_frame();
  a.add(sample(0, 5000, 0.0), 5000);
  ASSERT_TRUE(a.assemble(4000, f));
  EXPECT_EQ(f.age_us[0], 0);
}

TEST(FrameAssembler, RejectsBadSettings) {
  EXPECT_THROW(FrameAssembler(FrameAssembler::Settings{0, 1, 2}), InvalidArgument);
  EXPECT_THROW(FrameAssembler(FrameAssembler::Settings{2, 100, 50}), InvalidArgument);
}

TEST(RateTimer, TicksAndSkipsWhenBehind) {
  RateTimer t(100.0, 0);
  EXPECT_EQ(t.period_us(), 10000);
  EXPECT_FALSE(t.due(9999));
  EXPECT_EQ(t.until_next(9999), 1);
  EXPECT_TRUE(t.due(10000));
  EXPECT_FALSE(t.due(10001));
  EXPECT_TRUE(t.due(45000));  // 20000, 30000, 40000 were due: one frame, two skipped
  EXPECT_EQ(t.skipped(), 2u);
  EXPECT_EQ(t.next(), 50000);
}

}  // namespace
