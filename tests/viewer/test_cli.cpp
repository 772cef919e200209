// poseview's command line: usage errors exit 2 with a message before anything is served.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "viewer/cli.hpp"

namespace {

int run(std::vector<std::string> args) {
  args.insert(args.begin(), "poseview");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return imupose::viewer::poseview_main(static_cast<int>(argv.size()), argv.data(), {});
}

TEST(PoseviewCli, HelpNamesDefaultsAndExitsZero) {
  testing::internal::CaptureStdout();
  EXPECT_EQ(run({"--help"}), 0);
  const std::string help = testing::internal::GetCapturedStdout();
  EXPECT_NE(help.find("127.0.0.1:8080"), std::string::npos);
  EXPECT_NE(help.find("--lcm-log"), std::string::npos);
  EXPECT_NE(help.find("1..60"), std::string::npos);
}

TEST(PoseviewCli, NonLoopbackWithoutTokenIsAUsageError) {
  testing::internal::CaptureStderr();
  EXPECT_EQ(run({"--listen", "0.0.0.0:8080"}), 2);
  EXPECT_NE(testing::internal::GetCapturedStderr().find("give --token-file"), std::string::npos);
}

TEST(PoseviewCli, BadValuesAreUsageErrors) {
  testing::internal::CaptureStderr();
  EXPECT_EQ(run({"--listen", "0.0.0.0:8080", "--token", "short"}), 2);
  EXPECT_EQ(run({"--listen", "localhost:8080"}), 2);
  EXPECT_EQ(run({"--rate", "120"}), 2);
  EXPECT_EQ(run({"--speed", "0", "--lcm-log", "/nonexistent.lcmlog"}), 2);
  EXPECT_EQ(run({"--lcm-log", "/nonexistent.lcmlog"}), 2);
  EXPECT_EQ(run({"--token", "abcdefghijklmnopq", "--token-file", "/x"}), 2);
  EXPECT_EQ(run({"--token-file", "/nonexistent/token"}), 2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("/nonexistent.lcmlog: cannot open as an lcm-logger file"), std::string::npos);
  EXPECT_NE(err.find("a token must have 16 to 256 characters"), std::string::npos);
}

}  // namespace
