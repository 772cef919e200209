// Sensor log CSV: round trip, unit columns, and errors naming line and column.
#include "io/sensor_log.hpp"

#include "imupose/core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace imupose::io {
namespace {

using ::testing::HasSubstr;

SensorLog parse(const std::string& text) {
  std::istringstream in(text);
  return parse_sensor_log(in, "log.csv");
}

std::string error_of(const std::string& text) {
  try {
    (void)parse(text);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SensorLog, RoundTripIsBitExact) {
  SensorLog log;
  log.comments.push_back("made by a test");
  const int lw = log.add_site("left_wrist");
  const int rs = log.add_site("right_shin");
  for (int k = 0; k < 50; ++k) {
    log.samples.push_back({lw, 1000 + 10000 * k, Eigen::Vector3d(0.1 * k, 1.0 / 3.0, -2.0 + 1e-17 * k)});
    log.samples.push_back({rs, 1000 + 10000 * k + 3, Eigen::Vector3d(-0.7, 0.5 * std::sin(k), 3.1)});
  }
  const auto path = (std::filesystem::temp_directory_path() / "imupose_test_sensor_log.csv").string();
  write_sensor_log(path, log);
  const SensorLog back = read_sensor_log(path);
  std::remove(path.c_str());
  EXPECT_EQ(back.sites, log.sites);
  EXPECT_EQ(back.comments, log.comments);
  ASSERT_EQ(back.samples.size(), log.samples.size());
  for (std::size_t i = 0; i < log.samples.size(); ++i) {
    EXPECT_EQ(back.samples[i].site, log.samples[i].site);
    EXPECT_EQ(back.samples[i].utime, log.samples[i].utime);
    EXPECT_EQ(back.samples[i].ypr, log.samples[i].ypr);  // exact
  }
  Eigen::VectorXd t;
  Eigen::MatrixX3d ypr;
  back.site_track(rs, t, ypr);
  ASSERT_EQ(t.size(), 50);
  EXPECT_NEAR(t(1), 0.011003, 1e-15);
  EXPECT_DOUBLE_EQ(ypr(3, 2), 3.1);
}

TEST(SensorLog, HeaderVariantsAndDegrees) {
  const SensorLog a = parse("utime,site,yaw,pitch,roll\n5,s1,0.5,0.25,-1\n");
  EXPECT_EQ(a.samples[0].ypr, Eigen::Vector3d(0.5, 0.25, -1));
  // Columns in any order; degree columns converted; comments and blank lines, CRLF.
  const SensorLog b = parse("# hand-made\r\n\r\nsite,roll_deg,pitch_deg,yaw_deg,utime\r\nx,180,-90,90,7\r\n");
  EXPECT_NEAR(b.samples[0].ypr.x(), 0.5 * 3.141592653589793, 1e-15);
  EXPECT_NEAR(b.samples[0].ypr.y(), -0.5 * 3.141592653589793, 1e-15);
  EXPECT_EQ(b.samples[0].utime, 7);
  EXPECT_EQ(b.comments, std::vector<std::string>{"hand-made"});
}

TEST(SensorLog, StreamingReaderGrowsSites) {
  std::istringstream in("utime,site,yaw_rad,pitch_rad,roll_rad\n1,a,0,0,0\n2,b,0,0,0\n3,a,0,0,0\n");
  SensorLogReader r(in, "s");
  SiteSample s;
  ASSERT_TRUE(r.next(s));
  EXPECT_EQ(r.sites().size(), 1u);
  ASSERT_TRUE(r.next(s));
  EXPECT_EQ(s.site, 1);
  ASSERT_TRUE(r.next(s));
  EXPECT_EQ(s.site, 0);
  EXPECT_FALSE(r.next(s));
  EXPECT_EQ(r.line(), 4);
}

TEST(SensorLog, ErrorsNameLineAndColumn) {
  const std::string h = "utime,site,yaw_rad,pitch_rad,roll_rad\n";
  EXPECT_THAT(error_of(""), HasSubstr("empty sensor log"));
  EXPECT_THAT(error_of("utime,site,yaw_rad,pitch_rad\n"),
              HasSubstr("log.csv:1: sensor log header lacks column(s) roll_rad"));
  EXPECT_THAT(error_of(h + "1,a,0,0,0\n2,a,0,x,0\n"),
              HasSubstr("log.csv:3:4 (pitch): expected a finite number, found 'x'"));
  EXPECT_THAT(error_of(h + "1.5,a,0,0,0\n"), HasSubstr("log.csv:2:1 (utime): expected an integer"));
  EXPECT_THAT(error_of(h + "1,a,0,0\n"), HasSubstr("log.csv:2: expected 5 comma-separated cells"));
  EXPECT_THAT(error_of(h + "5,a,0,0,0\n4,a,0,0,0\n"),
              HasSubstr("log.csv:3:1 (utime): time goes backwards for site 'a'"));
  EXPECT_THAT(error_of(h + "1,,0,0,0\n"), HasSubstr("log.csv:2:2 (site)"));
  EXPECT_THAT(error_of(h + "1,a,0,45.0,0\n"),
              HasSubstr("log.csv:2:4 (pitch): pitch 45.0 is outside [-pi/2, pi/2]"));
  EXPECT_THAT(error_of(h + "1,a,0,0,nan\n"), HasSubstr("log.csv:2:5 (roll)"));
  EXPECT_THAT(error_of("utime,utime,site,yaw,pitch,roll\n"), HasSubstr("duplicate column 'utime'"));
  // Another site may go back in time relative to the first (per-site clocks).
  EXPECT_NO_THROW((void)parse(h + "5,a,0,0,0\n4,b,0,0,0\n"));
}

TEST(SensorLog, MissingFileAndBadSiteIndex) {
  EXPECT_THROW((void)read_sensor_log("/nonexistent/log.csv"), Error);
  SensorLog log;
  log.add_site("a");
  log.samples.push_back({3, 0, Eigen::Vector3d::Zero()});
  std::ostringstream out;
  EXPECT_THROW(write_sensor_log(out, log), InvalidArgument);
  EXPECT_THROW(write_sensor_log("/nonexistent/dir/log.csv", SensorLog{}), Error);
}

}  // namespace
}  // namespace imupose::io
