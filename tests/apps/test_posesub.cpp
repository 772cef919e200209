// posesub as a process, fed from an LCM log file (file:// provider: no network): it reports the
// poses whose sequence numbers never arrived, in text and in --csv.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "imupose/pose_t.hpp"
#include "support/tool_process.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// A log of poses numbered `seqs`, as poseserver would have published them.
void write_pose_log(const std::string& path, const std::vector<std::int64_t>& seqs) {
  lcm::LCM log("file://" + path + "?mode=w");
  ASSERT_TRUE(log.good());
  for (std::int64_t s : seqs) {
    imupose::pose_t p{};
    p.utime = 1000 * s;
    p.seq = s;
    p.num_joints = 1;
    p.joint_angles = {0.5};
    p.frame_class = p.window_class = -1;
    log.publish("IMUPOSE_POSE", &p);
  }
}

class Posesub : public ::testing::Test {
 protected:
  void SetUp() override {
    log_ =
        (fs::temp_directory_path() / ("imupose_posesub_" + std::to_string(::getpid()) + ".lcmlog")).string();
  }
  void TearDown() override { fs::remove(log_); }
  std::string log_;
};

TEST_F(Posesub, PrintsSequenceGapsInCsvAndText) {
  write_pose_log(log_, {1, 2, 5, 6, 10});
  const std::string url = "file://" + log_;
  auto r = imupose::test::run_tool_process(
      {POSESUB_EXE, "--url", url, "--csv", "--count", "5", "--timeout", "20"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\ngap,2,5,2\npose,5,"));
  EXPECT_THAT(r.output, HasSubstr("\ngap,6,10,3\npose,10,"));
  EXPECT_THAT(r.output, HasSubstr("posesub: 5 poses, 2 sequence gaps (5 poses missed)"));
  r = imupose::test::run_tool_process({POSESUB_EXE, "--url", url, "--count", "5", "--timeout", "20"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("seq 5  (gap: 2 missed)  activity"));
  EXPECT_THAT(r.output, Not(HasSubstr("seq 2  (gap")));
}

TEST_F(Posesub, NoGapsInAnUnbrokenSequence) {
  write_pose_log(log_, {7, 8, 9});
  const auto r = imupose::test::run_tool_process(
      {POSESUB_EXE, "--url", "file://" + log_, "--csv", "--count", "3", "--timeout", "20"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, Not(HasSubstr("gap,")));
  EXPECT_THAT(r.output, HasSubstr("posesub: 3 poses, 0 sequence gaps (0 poses missed)"));
}

}  // namespace

namespace {

// Per-joint variance and the low-confidence bit: --csv appends num_variance and every variance after
// the angles (the first variance stays in its old column); the text shows each joint's σ and the flag.
TEST_F(Posesub, PrintsPerJointVarianceAndLowConfidence) {
  {
    lcm::LCM log("file://" + log_ + "?mode=w");
    ASSERT_TRUE(log.good());
    imupose::pose_t p{};
    p.seq = 1;
    p.num_joints = 2;
    p.joint_angles = {0.5, -0.25};
    p.num_variance = 2;
    p.variance = {0.0004, 0.01};  // σ 0.02 and 0.1 rad
    p.frame_class = p.window_class = -1;
    p.status = imupose::pose_t::STATUS_LOW_CONFIDENCE;
    log.publish("IMUPOSE_POSE", &p);
  }
  const std::string url = "file://" + log_;
  auto r = imupose::test::run_tool_process(
      {POSESUB_EXE, "--url", url, "--csv", "--count", "1", "--timeout", "20"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(
      r.output,
      HasSubstr("pose,1,0,16,0,-1,-1,0,0.00040000000000000002,2,0.5,-0.25,2,0.00040000000000000002,0.01\n"));
  r = imupose::test::run_tool_process({POSESUB_EXE, "--url", url, "--count", "1", "--timeout", "20"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("LOW_CONFIDENCE"));
  EXPECT_THAT(r.output, HasSubstr("j0=28.6deg±1.1 j1=-14.3deg±5.7"));  // σ of each joint, degrees
}

}  // namespace
