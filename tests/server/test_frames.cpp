// Frame assembly (ages, degraded, hold timeout), the rate timer, replay timing and mounting calibration,
// all on an injected clock (no timed tests).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "imupose/core/error.hpp"
#include "imupose/core/orientation.hpp"
#include "sensors/replay_source.hpp"
#include "server/calibration.hpp"
#include "server/frame_assembler.hpp"

namespace {

using namespace imupose;
using namespace imupose::server;
using namespace imupose::sensors;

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

std::vector<ReplayRecord> records() {
  std::vector<ReplayRecord> r;
  for (int i = 0; i < 6; ++i) {
    ReplayRecord x;
    x.utime = 1'000'000 + 10'000 * i;
    x.site = i % 2;
    x.ypr = Eigen::Vector3d(0, 0.01 * i, 0);
    r.push_back(x);
  }
  return r;
}

TEST(ReplaySource, RecordedSpeedFollowsTheClock) {
  ManualClock clock(500);
  ReplaySource src("replay:test", records(), 1.0, false, clock);
  src.open();
  std::vector<SiteSample> out;
  src.read_available(out);
  ASSERT_EQ(out.size(), 1u);  // record 0 is due at the open time
  EXPECT_EQ(out[0].utime, 500);
  EXPECT_EQ(src.poll_timeout_ms(), 10);
  clock.advance(9999);
  src.read_available(out);
  EXPECT_EQ(out.size(), 1u);
  EXPECT_EQ(src.poll_timeout_ms(), 1);
  clock.advance(1);
  src.read_available(out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].utime, 10500);
  EXPECT_EQ(out[1].site, 1);
  clock.advance(100000);
  src.read_available(out);
  EXPECT_EQ(out.size(), 6u);
  EXPECT_EQ(out[5].utime, 50500);  // stamped with its due time, not the (late) read time
  EXPECT_TRUE(src.finished());
  EXPECT_EQ(src.poll_timeout_ms(), -1);
  EXPECT_EQ(src.counters().packets, 6u);
}

TEST(ReplaySource, ScaledSpeed) {
  ManualClock clock(0);
  ReplaySource src("replay:test", records(), 4.0, false, clock);
  src.open();
  std::vector<SiteSample> out;
  clock.set(2500);  // record 1 (10 ms later in the log) is due 2.5 ms later at 4x
  src.read_available(out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].utime, 2500);
}

TEST(ReplaySource, AsFastAsPossibleKeepsRecordedTimesAndLoops) {
  ManualClock clock(0);
  ReplaySource src("replay:test", records(), 0.0, true, clock);
  src.open();
  EXPECT_EQ(src.poll_timeout_ms(), 0);
  std::vector<SiteSample> out;
  src.read_available(out);
  ASSERT_EQ(out.size(), ReplaySource::kBatch);  // bounded batch per call
  EXPECT_EQ(out[0].utime, 1'000'000);
  EXPECT_EQ(out[5].utime, 1'050'000);
  // The second pass continues after one mean period: times keep increasing.
  EXPECT_EQ(out[6].utime, 1'060'000);
  for (std::size_t i = 1; i < out.size(); ++i) EXPECT_GT(out[i].utime, out[i - 1].utime);
  EXPECT_FALSE(src.finished());
}

TEST(ReplaySource, RejectsBadInput) {
  ManualClock clock;
  EXPECT_THROW(ReplaySource("r", {}, 1.0, false, clock), InvalidArgument);
  EXPECT_THROW(ReplaySource("r", records(), -1.0, false, clock), InvalidArgument);
  auto r = records();
  std::swap(r[0], r[3]);
  EXPECT_THROW(ReplaySource("r", r, 1.0, false, clock), InvalidArgument);
}

TEST(SensorLogCsv, ReadsKnownSitesAndNamesBadLines) {
  const std::string path = testing::TempDir() + "imupose_sensor_log_" + std::to_string(getpid()) + ".csv";
  {
    std::ofstream f(path);
    f << "utime,site,yaw,pitch,roll\n1000,lfa,0.1,0.2,0.3\n1000,other,0,0,0\n2000,rsh,-0.1,-0.2,-0.3\n";
  }
  const auto r = load_sensor_log_csv(path, {"rsh", "lfa"});
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].site, 1);
  EXPECT_DOUBLE_EQ(r[0].ypr[2], 0.3);
  EXPECT_EQ(r[1].site, 0);
  EXPECT_EQ(r[1].utime, 2000);
  {
    std::ofstream f(path);
    f << "utime,site,yaw,pitch,roll\n1000,lfa,0.1,0.2,0.3\n900,lfa,0.1,x,0.3\n";
  }
  try {
    (void)load_sensor_log_csv(path, {"lfa"});
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(":3:1 (utime): time goes backwards for site 'lfa'"),
              std::string::npos)
        << e.what();
  }
  {
    std::ofstream f(path);
    f << "utime,site,yaw,pitch,roll\n1000,lfa,0.1,zz,0.3\n";
  }
  try {
    (void)load_sensor_log_csv(path, {"lfa"});
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(":2:4 (pitch): expected a finite number, found 'zz'"),
              std::string::npos)
        << e.what();
  }
  {
    // What posesynth writes: unit-named columns and a comment line.
    std::ofstream f(path);
    f << "# posesynth\nutime,site,yaw_rad,pitch_rad,roll_rad\n1000,lfa,0.1,0.2,0.3\n2000,lfa,0.2,0.3,0.4\n";
  }
  const auto synth = load_sensor_log_csv(path, {"lfa"});
  ASSERT_EQ(synth.size(), 2u);
  EXPECT_DOUBLE_EQ(synth[1].ypr[0], 0.2);
  std::remove(path.c_str());
}

TEST(MountingCalibration, RecoversAKnownMountingOffset) {
  // Reference pose: site 0 should read pitch 90 deg roll 0; site 1 pitch 0 roll 0.
  Eigen::Matrix3Xd ref(3, 2);
  ref.col(0) = Eigen::Vector3d(0, EIGEN_PI / 2 - 0.05, 0);  // stay off the exact singularity
  ref.col(1) = Eigen::Vector3d(0, 0, 0);
  MountingCalibration cal(ref);
  EXPECT_FALSE(cal.calibrated());
  // The straps add a fixed sensor-frame rotation M_s: the sensor reports R_true * M_s^T.
  const Eigen::Quaterniond m0(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized()));
  const Eigen::Quaterniond m1(Eigen::AngleAxisd(-0.2, Eigen::Vector3d(1, 0.4, 0).normalized()));
  auto measured = [&](const Eigen::Vector3d& true0, const Eigen::Vector3d& true1) {
    Eigen::Matrix3Xd y(3, 2);
    y.col(0) = quaternion_to_ypr(ypr_to_quaternion(true0) * m0.conjugate());
    y.col(1) = quaternion_to_ypr(ypr_to_quaternion(true1) * m1.conjugate());
    return y;
  };
  cal.start(0, 1'000'000);
  EXPECT_TRUE(cal.active());
  bool done = false;
  for (std::int64_t t = 0; t <= 1'000'000; t += 100'000) {
    // Held pose, facing some direction (yaw 0.7): heading must not matter.
    const Eigen::Vector3d a(0.7, ref(1, 0), ref(2, 0)), b(0.7, 0.0, 0.0);
    done = cal.add(t, measured(a, b), 0);
  }
  ASSERT_TRUE(done);
  EXPECT_FALSE(cal.active());
  ASSERT_TRUE(cal.calibrated()) << cal.last_error();
  EXPECT_EQ(cal.sample_counts()[0], 11);
  // In the reference pose itself the corrected pitch/roll are the reference, whatever the strap.
  Eigen::Matrix3Xd corrected(3, 2);
  cal.apply(measured(Eigen::Vector3d(-2.0, ref(1, 0), ref(2, 0)), Eigen::Vector3d(-2.0, 0, 0)), corrected);
  EXPECT_NEAR(corrected(1, 0), ref(1, 0), 1e-9);
  EXPECT_NEAR(corrected(2, 0), ref(2, 0), 1e-9);
  // Site 1's strap is a tilt about a horizontal axis of its (level) reference pose: recovered exactly,
  // so any later orientation is corrected back to the truth.
  const Eigen::Vector3d t0(-1.0, 0.4, 0.3), t1(2.0, -0.5, 1.2);
  cal.apply(measured(t0, t1), corrected);
  EXPECT_NEAR(corrected(1, 1), t1.y(), 1e-9);
  EXPECT_NEAR(corrected(2, 1), t1.z(), 1e-9);
  EXPECT_NEAR(cal.offset(1).angularDistance(m1), 0.0, 1e-9);
  // Uncorrected, the strap error would be visible.
  EXPECT_GT(std::abs(measured(t0, t1)(1, 1) - t1.y()) + std::abs(measured(t0, t1)(2, 1) - t1.z()), 0.05);

  // Persisted and loaded back identically.
  const std::string path = testing::TempDir() + "imupose_cal_" + std::to_string(getpid()) + ".yaml";
  cal.save(path, {"a", "b"});
  MountingCalibration cal2(ref);
  cal2.load(path, {"a", "b"});
  ASSERT_TRUE(cal2.calibrated());
  EXPECT_NEAR(cal2.offset(1).angularDistance(cal.offset(1)), 0.0, 1e-12);
  EXPECT_THROW(cal2.load(path, {"a", "c"}), FormatError);
  std::remove(path.c_str());
}

TEST(MountingCalibration, SiteWithoutSamplesFailsAndKeepsOldOffsets) {
  Eigen::Matrix3Xd ref = Eigen::Matrix3Xd::Zero(3, 2);
  MountingCalibration cal(ref);
  cal.start(0, 10);
  Eigen::Matrix3Xd y = Eigen::Matrix3Xd::Zero(3, 2);
  EXPECT_TRUE(cal.add(20, y, 0b10));  // site 1 always skipped (degraded)
  EXPECT_FALSE(cal.calibrated());
  EXPECT_NE(cal.last_error().find("site 1"), std::string::npos);
  // Uncalibrated: apply passes values through unchanged.
  Eigen::Matrix3Xd in(3, 2), out(3, 2);
  in << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  cal.apply(in, out);
  EXPECT_EQ(out, in);
}

}  // namespace
