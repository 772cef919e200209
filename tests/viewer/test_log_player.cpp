// The lcm-logger player: pace, end, pause, seek, the skeleton in force after a seek, bad files.
#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>

#include "imupose/core/error.hpp"
#include "support/chain_figure.hpp"
#include "support/e2e_util.hpp"
#include "support/viewer_messages.hpp"
#include "viewer/log_player.hpp"

namespace {

using namespace imupose::viewer;
using namespace imupose::viewer::test;
using imupose::e2e::wait_for;

constexpr std::int64_t kT0 = 1'700'000'000'000'000;

/// 100 poses at 100 Hz (seq = index), a skeleton at the start; the path is removed at the end.
struct RecordedLog {
  std::string path;
  RecordedLog() {
    char tmpl[] = "/tmp/imupose-viewer-log-XXXXXX";
    const int fd = mkstemp(tmpl);
    close(fd);
    path = tmpl;
    LogWriter w(path);
    w.write(kT0, "IMUPOSE_SKELETON", skeleton_message(2));
    for (int k = 0; k < 100; ++k) {
      const std::int64_t t = kT0 + 10'000 * k;
      w.write(t, "IMUPOSE_SENSORS", sensor_frame_message(k, t));
      w.write(t, "IMUPOSE_POSE", pose_message(k, {0.01 * k, 0.0}));
    }
  }
  ~RecordedLog() { std::remove(path.c_str()); }
};

struct Viewer {
  ViewModel model;
  MessageRouter router{model, {}, [](const imupose::skeleton_t& s, std::string&) {
                         return std::make_shared<ChainFigure>(s.num_joints);
                       }};
};

std::int64_t seq_now(const Viewer& v, const LogPlayer& p) {
  return v.model.snapshot(p.now_us()).seq;
}

TEST(LogPlayer, PlaysToTheEndAndPausesThere) {
  const RecordedLog log;
  Viewer v;
  LogPlayerOptions o;
  o.speed = 50;  // the 1 s recording in 20 ms
  LogPlayer player(log.path, v.model, v.router, o);
  EXPECT_EQ(player.first_us(), kT0);
  EXPECT_EQ(player.last_us(), kT0 + 990'000);
  ASSERT_TRUE(wait_for([&] { return player.info().ended; }, 20));
  const SourceInfo i = player.info();
  EXPECT_TRUE(i.paused);
  EXPECT_EQ(i.kind, "log");
  EXPECT_DOUBLE_EQ(i.duration_s, 0.99);
  EXPECT_DOUBLE_EQ(i.position_s, 0.99);
  EXPECT_EQ(seq_now(v, player), 99);
  EXPECT_EQ(v.model.snapshot(player.now_us()).points.size(), 3u);
}

TEST(LogPlayer, StartsPausedOnTheFirstPoseAndSeeks) {
  const RecordedLog log;
  Viewer v;
  LogPlayerOptions o;
  o.start_paused = true;
  LogPlayer player(log.path, v.model, v.router, o);
  ASSERT_TRUE(wait_for([&] { return seq_now(v, player) == 0; }, 20));
  EXPECT_TRUE(player.info().paused);
  std::string error;
  ASSERT_TRUE(player.seek(0.5, error));
  ASSERT_TRUE(wait_for([&] { return seq_now(v, player) == 50; }, 20));
  EXPECT_TRUE(player.info().paused);
  EXPECT_DOUBLE_EQ(player.info().position_s, 0.5);
  // the skeleton recorded before the target is in force again after the seek's reset
  EXPECT_EQ(v.model.snapshot(player.now_us()).points.size(), 3u);
  ASSERT_TRUE(player.seek(10.0, error));  // beyond the end: clamped to the last event
  ASSERT_TRUE(wait_for([&] { return seq_now(v, player) == 99; }, 20));
  ASSERT_TRUE(player.seek(0.0, error));
  ASSERT_TRUE(wait_for([&] { return seq_now(v, player) == 0; }, 20));
  EXPECT_FALSE(player.seek(std::nan(""), error));
  EXPECT_EQ(error, "seek position must be a number of seconds");
}

TEST(LogPlayer, ResumesAfterAPause) {
  const RecordedLog log;
  Viewer v;
  LogPlayerOptions o;
  o.start_paused = true;
  o.speed = 20;
  LogPlayer player(log.path, v.model, v.router, o);
  ASSERT_TRUE(wait_for([&] { return seq_now(v, player) == 0; }, 20));
  std::string error;
  ASSERT_TRUE(player.set_paused(false, error));
  ASSERT_TRUE(wait_for([&] { return player.info().ended; }, 20));
  EXPECT_EQ(seq_now(v, player), 99);
  // play after the end starts again from the first pose
  ASSERT_TRUE(player.set_paused(false, error));
  ASSERT_TRUE(player.set_paused(true, error));
  ASSERT_TRUE(wait_for([&] { return seq_now(v, player) < 99; }, 20));
}

TEST(LogPlayer, RefusesMissingAndForeignFiles) {
  Viewer v;
  EXPECT_THROW(LogPlayer("/nonexistent/x.lcmlog", v.model, v.router), imupose::FormatError);
  const std::string text = "/tmp/imupose-viewer-not-a-log.txt";
  std::ofstream(text) << "utime,site,yaw\n1,a,0\n";
  EXPECT_THROW(LogPlayer(text, v.model, v.router), imupose::FormatError);
  std::remove(text.c_str());
  const RecordedLog log;
  LogPlayerOptions o;
  o.speed = 0;
  EXPECT_THROW(LogPlayer(log.path, v.model, v.router, o), imupose::InvalidArgument);
}

}  // namespace
