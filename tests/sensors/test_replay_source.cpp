// Replay timing on an injected clock (no timed tests), the sensor log CSV and LCM log loaders.
#include "sensors/replay_source.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <lcm/lcm-cpp.hpp>

#include "imupose/sensor_frame_t.hpp"

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "imupose/core/error.hpp"

namespace {

using namespace imupose;
using namespace imupose::sensors;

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

TEST(ReplaySource, AsFastAsPossibleKeepsRecordedTimes) {
  ManualClock clock(0);
  std::vector<ReplayRecord> many;
  for (int pass = 0; pass < 20; ++pass)
    for (auto r : records()) {
      r.utime += 60'000 * pass;
      many.push_back(r);
    }
  ReplaySource src("replay:test", many, 0.0, false, clock);
  src.open();
  EXPECT_EQ(src.poll_timeout_ms(), 0);
  std::vector<SiteSample> out;
  src.read_available(out);
  ASSERT_EQ(out.size(), ReplaySource::kBatch);  // bounded batch per call
  EXPECT_EQ(out[0].utime, 1'000'000);
  EXPECT_EQ(out[5].utime, 1'050'000);
  EXPECT_EQ(out[6].utime, 1'060'000);
  src.read_available(out);
  EXPECT_EQ(out.size(), many.size());
  EXPECT_TRUE(src.finished());
}

TEST(ReplaySource, LoopPassesContinueTheClock) {
  ManualClock clock(0);
  ReplaySource src("replay:test", records(), 1.0, true, clock);
  src.open();
  std::vector<SiteSample> out;
  clock.set(60'000);  // one pass = 50 ms of log + one mean period (10 ms)
  src.read_available(out);
  ASSERT_EQ(out.size(), 7u);
  EXPECT_EQ(out[6].utime, 60'000);  // the second pass starts one period after the last record
  EXPECT_DOUBLE_EQ(out[6].ypr[1], 0.0);
  EXPECT_FALSE(src.finished());
}

TEST(ReplaySource, LoopingHasAMinimumPeriod) {
  // A one-row log with loop used to repeat every microsecond: ~1.4 million samples per second.
  ManualClock clock(0);
  ReplaySource one("replay:one", {records()[0]}, 1.0, true, clock);
  one.open();
  std::vector<SiteSample> out;
  clock.set(1'000'000);
  one.read_available(out);
  EXPECT_EQ(out.size(), static_cast<std::size_t>(1'000'000 / ReplaySource::kMinLoopPassUs + 1));
  // At speed s the pass is stretched in log time so that it still lasts kMinLoopPassUs of host time.
  ReplaySource fast("replay:fast", {records()[0]}, 1000.0, true, clock);
  fast.open();
  out.clear();
  clock.advance(1'000'000);
  fast.read_available(out);
  EXPECT_EQ(out.size(), static_cast<std::size_t>(1'000'000 / ReplaySource::kMinLoopPassUs + 1));
  // Looping as fast as possible would never idle.
  EXPECT_THROW(ReplaySource("replay:spin", records(), 0.0, true, clock), InvalidArgument);
}

TEST(ReplaySource, RejectsBadInput) {
  ManualClock clock;
  EXPECT_THROW(ReplaySource("r", {}, 1.0, false, clock), InvalidArgument);
  EXPECT_THROW(ReplaySource("r", records(), -1.0, false, clock), InvalidArgument);
  auto r = records();
  std::swap(r[0], r[3]);
  EXPECT_THROW(ReplaySource("r", r, 1.0, false, clock), InvalidArgument);
}

/// The FormatError message of loading `path` for site "lfa", or "(no error)".
std::string load_error(const std::string& path) {
  try {
    (void)load_sensor_log_csv(path, {"lfa"});
  } catch (const FormatError& e) {
    return e.what();
  }
  return "(no error)";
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
  EXPECT_NE(load_error(path).find(":3:1 (utime): time goes backwards for site 'lfa'"), std::string::npos)
      << load_error(path);
  {
    std::ofstream f(path);
    f << "utime,site,yaw,pitch,roll\n1000,lfa,0.1,zz,0.3\n";
  }
  EXPECT_NE(load_error(path).find(":2:4 (pitch): expected a finite number, found 'zz'"), std::string::npos)
      << load_error(path);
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

TEST(SensorLogCsv, AConfiguredSiteWithoutRowsIsNamed) {
  // Used to publish nothing forever, logging only missing_mask=0xe.
  const std::string path =
      testing::TempDir() + "imupose_sensor_log_sites_" + std::to_string(getpid()) + ".csv";
  std::ofstream(path) << "utime,site,yaw,pitch,roll\n1000,lfa,0.1,0.2,0.3\n2000,rfa,0,0,0\n";
  try {
    (void)load_sensor_log_csv(path, {"lfa", "", "lsh"});  // "" = a site this entry does not serve
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": no rows for site 'lsh' (the log has sites lfa, rfa)");
  }
  EXPECT_EQ(load_sensor_log_csv(path, {"lfa", ""}).size(), 1U);
  std::remove(path.c_str());
}

TEST(LcmLogReplay, SensorFramesFromAnLcmLogBecomeSamples) {
  const std::string path =
      testing::TempDir() + "imupose_sensor_frames_" + std::to_string(getpid()) + ".lcmlog";
  {
    lcm::LogFile log(path, "w");
    ASSERT_TRUE(log.good());
    for (int k = 0; k < 5; ++k) {
      imupose::sensor_frame_t f;
      f.utime = 1000 + 10 * k;
      f.seq = k;
      f.num_sites = 2;
      f.site_names = {"b", "a"};
      f.yaw = {0.0, 0.1 * k};
      f.pitch = {0.2, 0.3};
      f.roll = {0.4, 0.5};
      // Site b is only new every other frame (held in between): must not be replayed twice.
      f.sample_utime = {1000 + 20 * (k / 2), 1000 + 10 * k};
      f.age_us = {0, 0};
      f.degraded_sites = 0;
      std::vector<std::uint8_t> buf(static_cast<std::size_t>(f.getEncodedSize()));
      f.encode(buf.data(), 0, static_cast<int>(buf.size()));
      lcm::LogEvent ev;
      ev.eventnum = k;
      ev.timestamp = f.utime;
      ev.channel = "IMUPOSE_SENSORS";
      ev.datalen = static_cast<int32_t>(buf.size());
      ev.data = buf.data();
      ASSERT_EQ(log.writeEvent(&ev), 0);
      ev.channel = "OTHER";  // other channels are ignored
      ASSERT_EQ(log.writeEvent(&ev), 0);
    }
  }
  const auto r = load_sensor_frames_lcm_log(path, "IMUPOSE_SENSORS", {"a", "b"});
  // a: 5 samples; b: sample times 1000, 1000, 1020, 1020, 1040 → 3 distinct.
  ASSERT_EQ(r.size(), 8u);
  int a = 0, b = 0;
  for (const auto& x : r) (x.site == 0 ? a : b)++;
  EXPECT_EQ(a, 5);
  EXPECT_EQ(b, 3);
  for (std::size_t i = 1; i < r.size(); ++i) EXPECT_GE(r[i].utime, r[i - 1].utime);
  EXPECT_DOUBLE_EQ(r.back().ypr[0], 0.4);  // a at k = 4: yaw 0.1 * 4
  EXPECT_THROW(load_sensor_frames_lcm_log(path, "NOTHING", {"a", "b"}), FormatError);
  try {
    (void)load_sensor_frames_lcm_log(path, "IMUPOSE_SENSORS", {"a", "b", "c"});
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(": no rows for site 'c'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_sensor_frames_lcm_log(path + ".missing", "IMUPOSE_SENSORS", {"a"}), FormatError);
  std::remove(path.c_str());
}

}  // namespace
