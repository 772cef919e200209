#include "cli/numeric_option.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

namespace imupose::cli {
namespace {

using ::testing::HasSubstr;

std::string error_of(CLI::App& app, std::vector<std::string> args) {
  std::reverse(args.begin(), args.end());  // CLI11 takes the vector in reverse order
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

TEST(NumericOption, RealInRangeIsStoredAndOutOfRangeNamesOptionValueAndRange) {
  CLI::App app;
  double rate = 30;
  add_real(app, "--rate", rate, {1, 1000, "Hz"}, "frame rate;");
  EXPECT_EQ(error_of(app, {"--rate", "1e3"}), "");
  EXPECT_EQ(rate, 1000.0);
  EXPECT_EQ(error_of(app, {"--rate", "1e7"}), "--rate: got '1e7', expected a number in [1, 1000] Hz");
  for (const char* bad : {"nan", "inf", "-1", "0.5", "1e999", "", "3x"})
    EXPECT_THAT(error_of(app, {"--rate", bad}), HasSubstr("expected a number in [1, 1000] Hz")) << bad;
  EXPECT_EQ(rate, 1000.0);  // a rejected value does not change the setting
}

TEST(NumericOption, IntegerAcceptsIntegralRealsAndRejectsFractionsAndOverflow) {
  CLI::App app;
  int frames = 15;
  add_integer(app, "-w,--window-frames", frames, {1, 1000, "frames"}, "window;");
  EXPECT_EQ(error_of(app, {"--window-frames", "2e2"}), "");
  EXPECT_EQ(frames, 200);
  EXPECT_EQ(error_of(app, {"-w", "1.5"}),
            "--window-frames: got '1.5', expected an integer in [1, 1000] frames");
  EXPECT_THAT(error_of(app, {"-w", "99999999999999999999999"}), HasSubstr("in [1, 1000] frames"));
  EXPECT_THAT(error_of(app, {"-w", "0"}), HasSubstr("got '0'"));
}

TEST(NumericOption, SentinelIsAWordAndNumbersOutsideTheRangeNameIt) {
  CLI::App app;
  std::optional<long> max_frames = 500;
  add_integer(app, "--max-frames", max_frames, {1, 100, ""}, {"all", "every frame"}, "cap;");
  EXPECT_EQ(error_of(app, {"--max-frames", "all"}), "");
  EXPECT_FALSE(max_frames.has_value());
  EXPECT_EQ(error_of(app, {"--max-frames", "-1"}),
            "--max-frames: got '-1', expected an integer in [1, 100], or 'all' (every frame)");
}

TEST(NumericOption, HelpShowsRangeAndDefault) {
  CLI::App app;
  double gamma = 0;
  std::optional<double> rate;
  add_real(app, "--min-gamma", gamma, {0, 3.14159, "rad"}, "noise bound;");
  add_real(app, "--rate", rate, {1, 1000, "Hz"}, {"file", "the file's rate"}, "rate;");
  const std::string help = app.help();
  EXPECT_THAT(help, HasSubstr("--min-gamma FLOAT=0"));
  EXPECT_THAT(help, HasSubstr("noise bound; range [0, 3.14159] rad"));
  EXPECT_THAT(help, HasSubstr("--rate FLOAT|file=file"));
  EXPECT_THAT(help, HasSubstr("rate; range [1, 1000] Hz, or file (the file's rate)"));
}

TEST(NumericOption, LongValuesAreShortenedInTheMessage) {
  CLI::App app;
  double v = 1;
  add_real(app, "--x", v, {0, 1, ""}, "x;");
  const std::string msg = error_of(app, {"--x", std::string(1000, '9') + "\x01"});
  EXPECT_LT(msg.size(), 200u);
  EXPECT_THAT(msg, HasSubstr("... (1001 bytes)"));
}

}  // namespace
}  // namespace imupose::cli
