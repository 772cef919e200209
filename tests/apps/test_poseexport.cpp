// poseexport as a user runs it, on an LCM log written here the way lcm-logger records poseserver
// (skeleton_t with the demo model's body at 1 Hz, pose_t at 30 Hz, other channels): the BVH reads back
// to the logged angles (<= 1e-9 rad) with the poses' frame time, the CSV holds them exactly; a log
// whose model changes, or without a skeleton, is refused with the reason. With
// IMUPOSE_PY_BODY_DIR=<folder> the log and the library's joint positions are also written there for
// the Python example's check (tests/peer/body_positions_check.py, ctest python_body_positions).
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "imupose/model/model_file.hpp"
#include "imupose/motion/body_skeleton.hpp"
#include "imupose/pose_t.hpp"
#include "imupose/skeleton_t.hpp"
#include "io/csv_table.hpp"
#include "server/body_message.hpp"
#include "support/run_tool.hpp"

namespace {

namespace fs = std::filesystem;
using namespace imupose;
using ::testing::HasSubstr;

using test_support::run_tool;

void write_bytes(lcm::LogFile& log, const std::string& channel, std::vector<std::uint8_t> buf,
                 std::int64_t utime) {
  lcm::LogEvent e{};
  e.timestamp = utime;
  e.channel = channel;
  e.datalen = static_cast<std::int32_t>(buf.size());
  e.data = buf.data();
  ASSERT_EQ(log.writeEvent(&e), 0);
}

template <typename Msg>
void write_event(lcm::LogFile& log, const std::string& channel, const Msg& msg, std::int64_t utime) {
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  write_bytes(log, channel, std::move(buf), utime);
}

// Smooth, large joint motion (up to ~70 deg) so that every segment moves.
Eigen::MatrixXd session_angles(int frames) {
  Eigen::MatrixXd a(frames, 35);
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < 35; ++j) a(f, j) = 1.2 * std::sin(0.07 * f + 0.9 * j) * (j % 3 == 0 ? 1.0 : 0.5);
  return a;
}

struct Session {
  Model model;
  Eigen::MatrixXd angles;
};

// skeleton_t at t = 0 and every 30 poses, pose_t every 33333 us, a status-like event on another channel
// and an older poseserver's status_t (which today's type cannot decode) on the status channel.
Session write_session(const std::string& path, const std::string& second_model_id = "") {
  Session s;
  s.model = load_model(std::string(IMUPOSE_SOURCE_DIR) + "/models/demo/demo.imp");
  s.angles = session_angles(90);
  lcm::LogFile log(path, "w");
  imupose::skeleton_t sk{};
  sk.model_id = "demo.imp crc32=test";
  sk.joint_names = s.model.metadata.joint_names;
  sk.num_joints = static_cast<std::int32_t>(sk.joint_names.size());
  sk.joint_units.assign(sk.joint_names.size(), "rad");
  for (const auto& g : s.model.activities) sk.activity_names.push_back(g.activity);
  sk.num_activities = static_cast<std::int32_t>(sk.activity_names.size());
  server::set_body(sk, s.model.body);
  const std::int64_t t0 = 1'700'000'000'000'000;
  for (int f = 0; f < s.angles.rows(); ++f) {
    const std::int64_t t = t0 + 33'333 * f;
    if (f % 30 == 0) {
      if (f == 60 && !second_model_id.empty()) sk.model_id = second_model_id;
      sk.utime = t;
      write_event(log, "IMUPOSE_SKELETON", sk, t);
    }
    imupose::pose_t p{};
    p.utime = t;
    p.seq = f;
    p.num_joints = 35;
    for (int j = 0; j < 35; ++j) p.joint_angles.push_back(s.angles(f, j));
    p.num_variance = 1;
    p.variance = {0.01};
    p.num_activities = sk.num_activities;
    p.activity_weights.assign(static_cast<std::size_t>(p.num_activities), 0.0);
    p.window_class = static_cast<std::int16_t>(f / 30);
    p.frame_class = p.window_class;
    write_event(log, "IMUPOSE_POSE", p, t);
    if (f % 10 == 0) {
      write_event(log, "OTHER", sk, t);
      // a status message of another status_t version (another fingerprint): not decodable as today's
      write_bytes(log, "IMUPOSE_STATUS", {0x5a, 0x17, 0x00, 0x42, 0x13, 0x37, 0x00, 0x01, 0, 0, 0, 0}, t);
    }
  }
  return s;
}

class PoseExport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("imupose_poseexport_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(PoseExport, BvhAndCsvOfTheSession) {
  const Session s = write_session(path("session.lcmlog"));
  std::string out;
  ASSERT_EQ(run_tool(std::string(POSEEXPORT_EXE) + " --lcm-log " + path("session.lcmlog") + " --bvh " +
                         path("s.bvh") + " --csv " + path("s.csv"),
                     &out),
            0)
      << out;
  const Motion m = load_bvh(path("s.bvh"));
  EXPECT_EQ(m.num_frames(), 90);
  EXPECT_NEAR(m.frame_time, 0.033333, 1e-12);
  const Eigen::MatrixXd back = extract_joint_angles(body_model_of(*s.model.body), m);
  EXPECT_LT((back - s.angles).cwiseAbs().maxCoeff(), 1e-9);
  const ForwardKinematics fk(m.skeleton);
  const BodyKinematics kin(*s.model.body);
  double worst = 0.0;
  for (int f = 0; f < m.num_frames(); ++f) {
    const Pose p = fk.compute(m, f);
    const BodyPose b = kin.compute(s.angles.row(f).transpose());
    for (std::size_t j = 0; j < b.position.size(); ++j)
      worst = std::max(worst, (p.global_position[j] - b.position[j]).norm());
  }
  EXPECT_LT(worst, 1e-9);

  const io::CsvTable csv = io::read_csv(path("s.csv"));
  ASSERT_EQ(csv.rows.size(), 90u);
  EXPECT_EQ(csv.header[0], "utime");
  EXPECT_EQ(csv.header[3], "y:" + s.model.metadata.joint_names[0]);
  EXPECT_EQ(csv.rows[31][1], "31");
  EXPECT_EQ(csv.rows[31][2], s.model.activities[1].activity);
  EXPECT_EQ(std::stod(csv.rows[45][3 + 7]), s.angles(45, 7));  // shortest round-trip formatting: exact

  if (const char* dir = std::getenv("IMUPOSE_PY_BODY_DIR")) {
    fs::copy_file(path("session.lcmlog"), fs::path(dir) / "session.lcmlog",
                  fs::copy_options::overwrite_existing);
    std::ofstream positions(fs::path(dir) / "positions.csv");
    positions.precision(17);
    positions << "seq,segment,x,y,z\n";
    for (int f = 0; f < s.angles.rows(); ++f) {
      const BodyPose b = kin.compute(s.angles.row(f).transpose());
      for (std::size_t j = 0; j < b.position.size(); ++j)
        positions << f << "," << s.model.body->segments[j].name << "," << b.position[j].x() << ","
                  << b.position[j].y() << "," << b.position[j].z() << "\n";
    }
  }
}

TEST_F(PoseExport, RefusesWhatItCannotExport) {
  (void)write_session(path("two_models.lcmlog"), "other.imp crc32=0");
  std::string out;
  EXPECT_EQ(run_tool(std::string(POSEEXPORT_EXE) + " --lcm-log " + path("two_models.lcmlog") + " --csv " +
                         path("s.csv"),
                     &out),
            2);
  EXPECT_THAT(out, HasSubstr("the model changes from 'demo.imp crc32=test' to 'other.imp crc32=0'"));
  EXPECT_FALSE(fs::exists(path("s.csv")));
  (void)write_session(path("session.lcmlog"));
  EXPECT_EQ(run_tool(std::string(POSEEXPORT_EXE) + " --lcm-log " + path("session.lcmlog") +
                         " --skeleton-channel NONE --bvh " + path("s.bvh"),
                     &out),
            2);
  EXPECT_THAT(out, HasSubstr("no skeleton_t on NONE"));
  EXPECT_EQ(run_tool(std::string(POSEEXPORT_EXE) + " --lcm-log " + path("session.lcmlog"), &out), 2);
  EXPECT_THAT(out, HasSubstr("--bvh or --csv"));
  EXPECT_EQ(run_tool(std::string(POSEEXPORT_EXE) + " --help", &out), 0);
  EXPECT_THAT(out, HasSubstr("IMUPOSE_SKELETON"));
  EXPECT_THAT(out, HasSubstr("--frame-time"));
}

}  // namespace
