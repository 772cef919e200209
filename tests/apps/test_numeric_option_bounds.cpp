// Every numeric option of every tool, driven with boundary values outside its documented range (0
// where 0 is not allowed, -1, 1e300, nan, inf, a 30-digit integer, text): each run must exit 2 before
// any work (a generous deadline: a tool that starts working instead is killed and fails), name the
// option in its message, and leave no file behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <ostream>
#include <string>
#include <vector>

#include "support/tool_process.hpp"

namespace {

namespace fs = std::filesystem;
using imupose::test::run_tool_process;

struct NumericOption {
  std::string tool;               ///< executable path
  std::vector<std::string> base;  ///< a command line that is valid without the option
  std::string option;
  bool zero_allowed;  ///< 0 is inside the documented range
};

void PrintTo(const NumericOption& o, std::ostream* os) {
  *os << fs::path(o.tool).filename().string() << " " << o.option;
}

// Work would start within this deadline if an option were not checked at parse time (posetrain
// trains, poseeval loads recordings, posesub waits for messages forever).
constexpr double kDeadlineSeconds = 20.0;

class NumericOptionBounds : public ::testing::TestWithParam<NumericOption> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("imupose_bounds_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "work");
    std::ofstream csv(dir_ / "train.csv");
    csv << "activity,x:a.pitch,x:a.roll,y:j0\n";
    for (int i = 0; i < 40; ++i)
      csv << (i % 2 ? "walk" : "wave") << "," << 0.01 * i << "," << -0.02 * i << "," << 0.1 * i << "\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::vector<std::string> files_in_work() const {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir_ / "work")) out.push_back(e.path().string());
    return out;
  }
  fs::path dir_;
};

std::string substitute(const std::string& arg, const fs::path& dir) {
  if (arg == "@csv") return (dir / "train.csv").string();
  if (arg.rfind("@work/", 0) == 0) return (dir / "work" / arg.substr(6)).string();
  return arg;
}

TEST_P(NumericOptionBounds, OutOfRangeExitsTwoAtOnceNamingTheOptionAndWritesNothing) {
  const NumericOption& o = GetParam();
  std::vector<std::string> values{"-1",  "1e300", "nan", "inf", "-inf", "123456789012345678901234567890",
                                  "12x", ""};
  if (!o.zero_allowed) values.emplace_back("0");
  for (const std::string& v : values) {
    std::vector<std::string> argv{o.tool};
    for (const auto& a : o.base) argv.push_back(substitute(a, dir_));
    argv.push_back(o.option);
    argv.push_back(v);
    const auto r = run_tool_process(argv, kDeadlineSeconds, (dir_ / "work").string());
    SCOPED_TRACE(o.option + " '" + v + "'");
    EXPECT_FALSE(r.timed_out) << "still running after " << kDeadlineSeconds << " s: the value started work";
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(o.option), std::string::npos) << r.output;
    EXPECT_TRUE(files_in_work().empty()) << "a rejected run wrote " << files_in_work().front();
  }
}

const std::string kBvh = std::string(IMUPOSE_SOURCE_DIR) + "/tests/data/bvh/two_joint_zup.bvh";
const std::string kManifest = std::string(IMUPOSE_SOURCE_DIR) + "/models/manifests/cmu.yaml";

std::vector<NumericOption> all_numeric_options() {
  const std::vector<std::string> synth{"--bvh",         kBvh,           "--out",
                                       "@work/out.csv", "--sensor-log", "@work/log.csv"};
  const std::vector<std::string> train_csv{"--csv",       "@csv",     "--out",
                                           "@work/m.imp", "--report", "@work/r.json"};
  const std::vector<std::string> train_manifest{"--manifest", kManifest, "--actor",
                                                "07",         "--out",   "@work/m.imp"};
  const std::vector<std::string> eval{"--out", "@work/report", "--quick"};
  const std::vector<std::string> sub{"--url", "memq://"};
  std::vector<NumericOption> v{
      {POSESYNTH_EXE, synth, "--sensors", false},
      {POSESYNTH_EXE, synth, "--rate", false},
      {POSESYNTH_EXE, synth, "--seed", true},
      {POSESYNTH_EXE, synth, "--first-frame", true},
      {POSESYNTH_EXE, synth, "--last-frame", true},
      {POSESYNTH_EXE, synth, "--start-utime", true},
      {POSESYNTH_EXE, synth, "--max-offset", false},
      {POSETRAIN_EXE, train_csv, "--window-frames", false},
      {POSETRAIN_EXE, train_csv, "--min-gamma", true},
      {POSETRAIN_EXE, train_csv, "--min-gamma-fraction", true},
      {POSETRAIN_EXE, train_csv, "--max-iterations", false},
      {POSETRAIN_EXE, train_csv, "--restarts", true},
      {POSETRAIN_EXE, train_csv, "--max-frames", false},
      {POSETRAIN_EXE, train_csv, "--svm-folds", false},
      {POSETRAIN_EXE, train_csv, "--threads", false},
      {POSETRAIN_EXE, train_manifest, "--rate", false},
      {POSETRAIN_EXE, train_manifest, "--svm-frames", false},
      {POSETRAIN_EXE, train_manifest, "--seed", true},
      {POSEEVAL_EXE, eval, "--seed", true},
      {POSEEVAL_EXE, eval, "--rate", false},
      {POSEEVAL_EXE, eval, "--walking-rate", false},
      {POSEEVAL_EXE, eval, "--max-train-frames", false},
      {POSEEVAL_EXE, eval, "--svm-frames", false},
      {POSEEVAL_EXE, eval, "--window-frames", false},
      {POSEEVAL_EXE, eval, "--threads", false},
      {POSEEVAL_EXE, eval, "--max-folds", false},
      {POSESUB_EXE, sub, "--count", false},
      {POSESUB_EXE, sub, "--timeout", false},
  };
  return v;
}

std::string test_name(const ::testing::TestParamInfo<NumericOption>& info) {
  std::string name = fs::path(info.param.tool).filename().string() + "_";
  for (char ch : info.param.option) name += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  return name + "_" + std::to_string(info.index);
}

INSTANTIATE_TEST_SUITE_P(EveryTool, NumericOptionBounds, ::testing::ValuesIn(all_numeric_options()),
                         test_name);

}  // namespace
