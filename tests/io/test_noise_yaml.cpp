// Noise parameters from YAML and the --noise option.
#include "io/noise_yaml.hpp"

#include "imupose/core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace imupose::io {
namespace {

using ::testing::HasSubstr;
constexpr double kDeg = kPi / 180.0;

std::string write_temp(const std::string& text) {
  const auto p =
      std::filesystem::temp_directory_path() / ("imupose_noise_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(p) << text;
  return p.string();
}

TEST(NoiseYaml, ReadsDegreesIntoRadiansOverBase) {
  const std::string p = write_temp("%YAML:1.0\n---\nbase: default\nwhite_sd_deg: 2\ndropout_rate_hz: 0\n");
  const NoiseParams n = load_noise_params(p);
  std::remove(p.c_str());
  EXPECT_DOUBLE_EQ(n.white_sd, 2 * kDeg);
  EXPECT_DOUBLE_EQ(n.dropout_rate, 0.0);
  EXPECT_DOUBLE_EQ(n.bias_sd, NoiseParams::defaults().bias_sd);  // from base
  EXPECT_DOUBLE_EQ(n.quantum, 0.01 * kDeg);
}

TEST(NoiseYaml, UnknownKeysAndBadValuesListed) {
  const std::string p = write_temp("%YAML:1.0\n---\nwhite_sd: 2\nbias_sd_deg: \"x\"\nbase: loud\n");
  try {
    (void)load_noise_params(p);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("3 problem(s)"));
    EXPECT_THAT(e.what(), HasSubstr("noise file " + p + ": "));
    EXPECT_THAT(e.what(), HasSubstr("white_sd: unknown key (expected one of: base, bias_sd_deg,"));
    EXPECT_THAT(e.what(), HasSubstr("bias_sd_deg: found the string 'x', expected a number"));
    EXPECT_THAT(e.what(), HasSubstr("base: found the string 'loud', expected 'none' or 'default'"));
  }
  // The top level must be a map.
  const std::string list = write_temp("%YAML:1.0\n---\n[1, 2]\n");
  try {
    (void)load_noise_params(list);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("noise file " + list + ": (top level): found a sequence of 2 items"));
  }
  std::remove(list.c_str());
  std::remove(p.c_str());
}

TEST(NoiseYaml, RangesNameTheKeyAndTheValueAsWritten) {
  // Used to be reported as "'white_sd' ... got -0.052360": another key's name, in radians.
  const std::string q = write_temp("white_sd_deg: -3\ndropout_rate_hz: 1e9\n");
  try {
    (void)load_noise_params(q);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("noise file " + q + ": 2 problem(s):"));
    EXPECT_THAT(e.what(), HasSubstr("white_sd_deg: value -3 out of range, expected 0 .. 180"));
    EXPECT_THAT(e.what(), HasSubstr("dropout_rate_hz: value 1e+09 out of range, expected 0 .. 1000"));
  }
  std::remove(q.c_str());
}

TEST(NoiseYaml, Spec) {
  EXPECT_TRUE(noise_from_spec("none").is_none());
  EXPECT_DOUBLE_EQ(noise_from_spec("white:1").white_sd, kDeg);
  EXPECT_THROW((void)noise_from_spec("/nonexistent/noise.yaml"), Error);
}

}  // namespace
}  // namespace imupose::io
