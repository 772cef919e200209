// BVH reader: hierarchy, channels in any order, End Sites, units, line ends, and every error case
// with its line number.
#include "imupose/core/angles.hpp"
#include "imupose/motion/bvh.hpp"

#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace imupose {
namespace {

using ::testing::HasSubstr;

const char* const kSmall =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 0.0 0.0 0.0\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
    "  JOINT Left Leg\n"  // a name with a space
    "  {\n"
    "    OFFSET 1.5 -2 .25\n"
    "    CHANNELS 3 Xrotation Zrotation Yrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 -3 0\n"
    "    }\n"
    "  }\n"
    "  JOINT Chest\n"
    "  {\n"
    "    OFFSET 0 2 0\n"
    "    CHANNELS 6 Zrotation Xrotation Yrotation Xposition Yposition Zposition\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 3\n"
    "Frame Time: .0083333\n"
    "1 2 3 90 0 0 10 20 30 0 0 0 0 2 0\n"
    "+4 5 6 -180 0 0 1e1 2e1 3E1 1 2 3 4 5 6\n"
    "7 8 9 360 45 -45 0 0 0 0 0 0 0 2 0\n";

TEST(Bvh, ParsesHierarchyChannelsAndEndSites) {
  const Motion m = read_bvh(std::string_view(kSmall), "small.bvh");
  ASSERT_EQ(m.skeleton.num_joints(), 3);
  EXPECT_EQ(m.skeleton.num_channels(), 15);
  const Joint& leg = m.skeleton.joint(1);
  EXPECT_EQ(leg.name, "Left Leg");
  EXPECT_EQ(leg.parent, 0);
  EXPECT_EQ(leg.first_channel, 6);
  EXPECT_TRUE(leg.offset.isApprox(Eigen::Vector3d(1.5, -2, 0.25)));
  ASSERT_EQ(leg.channels.size(), 3u);
  EXPECT_EQ(leg.channels[0], ChannelType::kXrotation);
  EXPECT_EQ(leg.channels[1], ChannelType::kZrotation);
  EXPECT_EQ(leg.channels[2], ChannelType::kYrotation);
  ASSERT_EQ(leg.end_sites.size(), 1u);
  EXPECT_TRUE(leg.end_sites[0].isApprox(Eigen::Vector3d(0, -3, 0)));
  EXPECT_EQ(m.skeleton.joint(2).first_channel, 9);
  EXPECT_TRUE(m.skeleton.joint(2).has_position_channels());
  EXPECT_EQ(m.skeleton.joint(0).children, (std::vector<int>{1, 2}));
  EXPECT_EQ(m.skeleton.find_joint("Chest"), 2);
  EXPECT_EQ(m.skeleton.find_joint("chest"), -1);
  EXPECT_THROW(m.skeleton.joint_index("Head"), InvalidArgument);
  EXPECT_EQ(m.num_frames(), 3);
  EXPECT_DOUBLE_EQ(m.frame_time, 0.0083333);
  EXPECT_NEAR(m.frame_rate(), 120.0, 1e-3);
}

TEST(Bvh, RotationsInRadiansPositionsScaled) {
  BvhOptions opt;
  opt.length_scale = 0.01;
  const Motion m = read_bvh(std::string_view(kSmall), "small.bvh", opt);
  EXPECT_DOUBLE_EQ(m.length_scale, 0.01);
  EXPECT_DOUBLE_EQ(m.frames(0, 0), 0.01);                           // Xposition 1 -> 0.01 m
  EXPECT_DOUBLE_EQ(m.frames(1, 0), 0.04);                           // "+4"
  EXPECT_NEAR(m.frames(0, 3), 3.14159265358979 / 2, 1e-12);         // 90 deg
  EXPECT_NEAR(m.frames(1, 6), 10 * 3.14159265358979 / 180, 1e-12);  // "1e1" degrees
  EXPECT_DOUBLE_EQ(m.frames(1, 14), 0.06);  // Chest Zposition (a position channel after rotations)
  EXPECT_DOUBLE_EQ(m.frames(1, 9), 1 * imupose::kPi / 180);  // Chest Zrotation stays an angle
  EXPECT_TRUE(m.skeleton.joint(1).offset.isApprox(Eigen::Vector3d(0.015, -0.02, 0.0025)));
  EXPECT_TRUE(m.skeleton.joint(1).end_sites[0].isApprox(Eigen::Vector3d(0, -0.03, 0)));
  // frame() is the same row, without a copy.
  EXPECT_EQ(m.frame(1).size(), 15);
  EXPECT_DOUBLE_EQ(m.frame(1)[14], 0.06);
}

TEST(Bvh, CrlfTabsAndStreamGiveTheSameResult) {
  std::string crlf;
  for (const char* p = kSmall; *p; ++p) {
    if (*p == '\n') {
      crlf += "\r\n";
    } else if (*p == ' ') {
      crlf += "\t ";
    } else {
      crlf += *p;
    }
  }
  const Motion a = read_bvh(std::string_view(kSmall));
  const Motion b = read_bvh(std::string_view(crlf));
  std::istringstream in(crlf);
  const Motion c = read_bvh(in, "stream");
  EXPECT_EQ(b.skeleton.joint(1).name, "Left\t Leg");  // inner whitespace of a name is kept
  EXPECT_EQ(b.skeleton.joint(2).name, "Chest");
  EXPECT_TRUE(a.frames.isApprox(b.frames, 0));
  EXPECT_TRUE(a.frames.isApprox(c.frames, 0));
  EXPECT_EQ(c.source, "stream");
}

TEST(Bvh, WriteThenReadRoundTrips) {
  BvhOptions opt;
  opt.length_scale = 0.05644;
  const Motion a = read_bvh(std::string_view(kSmall), "small.bvh", opt);
  const Motion b = read_bvh(write_bvh(a), "rt", opt);
  ASSERT_EQ(b.skeleton.num_joints(), 3);
  EXPECT_EQ(b.skeleton.joint(1).name, "Left Leg");
  EXPECT_TRUE(b.skeleton.joint(1).offset.isApprox(a.skeleton.joint(1).offset, 1e-9));
  EXPECT_TRUE(b.frames.isApprox(a.frames, 1e-9));
  EXPECT_DOUBLE_EQ(b.frame_time, a.frame_time);
}

TEST(Bvh, LoadsFromPath) {
  const Motion m = load_bvh(std::string(IMUPOSE_SOURCE_DIR) + "/tests/data/bvh/two_joint_zup.bvh");
  EXPECT_EQ(m.num_frames(), 2);
  EXPECT_THAT(m.source, HasSubstr("two_joint_zup.bvh"));
  EXPECT_THROW(load_bvh("/nonexistent/x.bvh"), Error);
}

TEST(Bvh, ScaleLengthsScalesSkeletonAndPositionChannels) {
  Motion m = read_bvh(std::string_view(kSmall));
  scale_lengths(m, 2.0);
  EXPECT_DOUBLE_EQ(m.frames(1, 1), 10.0);
  EXPECT_DOUBLE_EQ(m.frames(1, 3), -imupose::kPi);  // rotation untouched
  EXPECT_DOUBLE_EQ(m.skeleton.joint(1).offset.x(), 3.0);
  EXPECT_DOUBLE_EQ(m.length_scale, 2.0);
  EXPECT_THROW(scale_lengths(m, 0.0), InvalidArgument);
}

// Replaces the first occurrence of `from` in kSmall.
std::string mutate(const std::string& from, const std::string& to) {
  std::string s = kSmall;
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

void expect_format_error(const std::string& text, const std::string& where, const std::string& what) {
  try {
    read_bvh(std::string_view(text), "bad.bvh");
    ADD_FAILURE() << "no FormatError for " << what;
  } catch (const FormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr(where)) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(what)) << e.what();
  }
}

TEST(Bvh, ErrorsNameFileLineAndProblem) {
  expect_format_error(
      mutate("    CHANNELS 3 Xrotation Zrotation Yrotation", "    CHANNELS 3 Xrotation Qrotation Yrotation"),
      "bad.bvh:9:", "unknown channel 'Qrotation'");
  expect_format_error(mutate("0 0 0 0 2 0\n+4", "0 0 0 2 0\n+4"),
                      "bad.bvh:24:", "has 14 values; expected 15");
  expect_format_error(mutate("1 2 3 4 5 6\n", "1 2 3 4 5 6 7\n"), "bad.bvh:25:", "has 16 values");
  expect_format_error(mutate("2e1 3E1", "2e1 abc"), "bad.bvh:25:", "'abc' is not a finite number");
  expect_format_error(mutate("2e1 3E1", "2e1 nan"), "bad.bvh:25:", "not a finite number");
  expect_format_error(mutate("2e1 3E1", "2e1 3E1x"), "bad.bvh:25:", "not a finite number");
  expect_format_error(mutate("Frames: 3", "Frames: 4"), "bad.bvh:", "'Frames: 4' declared but 3 frame lines");
  expect_format_error(mutate("Frames: 3", "Frames: 2"), "bad.bvh:26:", "more frames than the 2 declared");
  expect_format_error(mutate("MOTION\n", ""), "bad.bvh:", "expected ROOT or MOTION");
  expect_format_error(std::string(kSmall).substr(0, std::string(kSmall).find("MOTION")),
                      "bad.bvh:", "expected MOTION");
  // Unbalanced braces: a missing '}' makes MOTION appear inside the root; an extra one is unexpected.
  expect_format_error(mutate("    }\n  }\n  JOINT Chest", "    }\n  JOINT Chest"),
                      "bad.bvh:", "expected JOINT, End Site or '}'");
  expect_format_error(mutate("}\nMOTION", "}\n}\nMOTION"), "bad.bvh:21:", "unbalanced braces");
  expect_format_error(mutate("OFFSET 1.5 -2 .25", "OFFSET 1.5 -2"),
                      "bad.bvh:", "expected an OFFSET coordinate");
  expect_format_error(mutate("OFFSET 1.5 -2 .25", "OFFSET 1.5 x .25"),
                      "bad.bvh:8:", "'x' is not a finite number");
  expect_format_error(mutate("HIERARCHY", "HIERARCHIE"), "bad.bvh:1:", "expected 'HIERARCHY'");
  expect_format_error(mutate("Frame Time: .0083333", "Frame Time: 0"), "bad.bvh:23:", "expected > 0");
  expect_format_error(mutate("CHANNELS 3 X", "CHANNELS 3.5 X"), "bad.bvh:9:", "not an integer");
  expect_format_error(mutate("JOINT Chest", "JOINT Left Leg"), "bad.bvh:", "duplicate joint name 'Left Leg'");
  expect_format_error("", "bad.bvh:1:", "expected 'HIERARCHY'");
}

TEST(Bvh, EmptyMotionAndZeroFrames) {
  const std::string s = mutate("Frames: 3", "Frames: 0");
  expect_format_error(s, "bad.bvh:", "more frames than the 0 declared");
  std::string header = std::string(kSmall).substr(0, std::string(kSmall).find("1 2 3 90"));
  header = header.replace(header.find("Frames: 3"), 9, "Frames: 0");
  const Motion m = read_bvh(std::string_view(header));
  EXPECT_EQ(m.num_frames(), 0);
  EXPECT_EQ(m.frames.cols(), 15);
}

TEST(Bvh, TrailingBlankLinesAreFine) {
  const Motion m = read_bvh(std::string(kSmall) + "\n  \r\n\n");
  EXPECT_EQ(m.num_frames(), 3);
}

}  // namespace
}  // namespace imupose
