// Bad inputs given to the tools as a user gives them: each fails early with exit 2 and a short,
// printable message, and leaves no file behind and every input as it was.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/csv_table.hpp"
#include "support/tool_process.hpp"

namespace {

namespace fs = std::filesystem;
using imupose::test::run_tool_process;
using imupose::test::ToolResult;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr double kDeadline = 60.0;

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string data_root() {
  const char* env = std::getenv("IMUPOSE_DATA_ROOT");
  return env != nullptr && *env != '\0' ? env : std::string(IMUPOSE_SOURCE_DIR) + "/../shared/data";
}

// Every byte printable ASCII, newline, tab or part of valid UTF-8 (the messages never echo binary).
bool printable(const std::string& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == '\n' || c == '\t' || (c >= 0x20 && c < 0x7F)) continue;
    if (c >= 0xC2 && c <= 0xF4 && i + 1 < s.size() && (static_cast<unsigned char>(s[i + 1]) & 0xC0) == 0x80) {
      ++i;
      while (i + 1 < s.size() && (static_cast<unsigned char>(s[i + 1]) & 0xC0) == 0x80) ++i;
      continue;
    }
    return false;
  }
  return true;
}

class ToolInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("imupose_inputs_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  ToolResult run(std::vector<std::string> argv) const {
    return run_tool_process(argv, kDeadline, dir_.string());
  }

  // Two activities with smooth targets (radians) of pitch/roll features.
  void write_csv(const std::string& name, int frames = 60) const {
    std::ofstream out(path(name));
    out << "sequence,activity,x:left_wrist.pitch,x:left_wrist.roll,y:j0,y:j1\n";
    for (int i = 0; i < frames; ++i) {
      const bool walk = (i / 10) % 2 == 0;
      const double a = (walk ? -0.5 : 0.5) + 0.2 * std::sin(0.3 * i), b = 0.3 * std::cos(0.2 * i);
      out << "s" << i / 10 << "," << (walk ? "walk" : "wave") << "," << a << "," << b << ","
          << std::sin(a) + b << "," << a * b << "\n";
    }
  }
  std::vector<std::string> train_model(const std::string& csv, const std::string& model) const {
    return {POSETRAIN_EXE, "--csv", path(csv), "--out", path(model), "--quiet", "--max-iterations", "20"};
  }
  fs::path dir_;
};

TEST_F(ToolInputs, PosetrainOutEqualToCsvIsRefusedAndTheInputKept) {
  write_csv("train.csv");
  const std::string before = read_all(path("train.csv"));
  const auto r = run({POSETRAIN_EXE, "--csv", path("train.csv"), "--out", path("./train.csv")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--out"));
  EXPECT_THAT(r.output, HasSubstr("is the input file given as --csv"));
  EXPECT_EQ(read_all(path("train.csv")), before);
}

TEST_F(ToolInputs, PosetrainUnwritableOutOrReportFailsBeforeTrainingAndWritesNothing) {
  write_csv("train.csv");
  // A folder that does not exist: detected at start (no "frames, features" line: training never began).
  auto r = run({POSETRAIN_EXE, "--csv", path("train.csv"), "--out", path("missing/m.imp")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("does not exist"));
  EXPECT_THAT(r.output, Not(HasSubstr("frames,")));
  // --report into a "folder" that is a file: the model is not written either.
  std::ofstream(path("afile")) << "x";
  r = run(
      {POSETRAIN_EXE, "--csv", path("train.csv"), "--out", path("m.imp"), "--report", path("afile/r.json")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--report"));
  EXPECT_FALSE(fs::exists(path("m.imp")));
  // --out and --report naming one file.
  r = run({POSETRAIN_EXE, "--csv", path("train.csv"), "--out", path("m.imp"), "--report", path("m.imp")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("name the same file"));
  EXPECT_FALSE(fs::exists(path("m.imp")));
}

TEST_F(ToolInputs, PosetrainBoundsTheValuesThatMadeItRunForever) {
  write_csv("train.csv");
  auto r = run({POSETRAIN_EXE, "--csv", path("train.csv"), "--out", path("m.imp"), "--min-gamma", "1e200"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--min-gamma: got '1e200', expected a number in [0, 3.14159] rad"));
  r = run({POSETRAIN_EXE, "--csv", path("train.csv"), "--out", path("m.imp"), "--window-frames", "1e9"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--window-frames: got '1e9', expected an integer in [1, 1000] frames"));
  EXPECT_FALSE(fs::exists(path("m.imp")));
}

TEST_F(ToolInputs, PosetrainMaxFramesSpellsAllAndShowsItsDefault) {
  auto r = run({POSETRAIN_EXE, "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("--max-frames INT|all=500 with --manifest, all with --csv"));
  write_csv("train.csv");
  r = run({POSETRAIN_EXE, "--csv", path("train.csv"), "--out", path("m.imp"), "--max-frames", "-1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("expected an integer in [1, 20000] frames, or 'all' (every frame)"));
  r = run({POSETRAIN_EXE, "--csv", path("train.csv"), "--out", path("m.imp"), "--max-frames", "all",
           "--max-iterations", "20"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(path("m.imp")));
}

TEST_F(ToolInputs, PosetrainOptimizerIsBfgsOrTheCgOfThePaper) {
  write_csv("train.csv");
  auto r = run({POSETRAIN_EXE, "--help"});
  EXPECT_THAT(r.output, HasSubstr("--optimizer TEXT:{bfgs,cg}=bfgs"));
  for (const std::string optimizer : {"cg", "bfgs"}) {
    r = run({POSETRAIN_EXE, "--csv", path("train.csv"), "--out", path("m.imp"), "--report", path("r.json"),
             "--optimizer", optimizer, "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(read_all(path("r.json")), HasSubstr("\"optimizer\": \"" + optimizer + "\""));
  }
  r = run({POSETRAIN_EXE, "--csv", path("train.csv"), "--out", path("n.imp"), "--optimizer", "newton"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--optimizer"));
  EXPECT_FALSE(fs::exists(path("n.imp")));
}

TEST_F(ToolInputs, PosetrainProgressInALogIsOneLinePerFinishedStage) {
  write_csv("train.csv");
  const auto r =
      run({POSETRAIN_EXE, "--csv", path("train.csv"), "--out", path("m.imp"), "--max-iterations", "20"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, Not(HasSubstr("0/0")));
  EXPECT_THAT(r.output, Not(HasSubstr("\r")));
  EXPECT_THAT(r.output, HasSubstr("posetrain: gp finished in "));
  EXPECT_THAT(r.output, HasSubstr("posetrain: svm-cv finished in "));
}

TEST_F(ToolInputs, CsvCellOfTwentyMegabytesIsNotEchoed) {
  {
    std::ofstream out(path("big.csv"));
    out << "activity,x:a.pitch,y:j0\nwalk," << std::string(20 * 1000 * 1000, '7') << "x,0.5\n";
  }
  const auto r = run({POSETRAIN_EXE, "--csv", path("big.csv"), "--out", path("m.imp")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("big.csv:2: column 2 ('x:a.pitch'): expected a finite number, found '777"));
  EXPECT_THAT(r.output, HasSubstr("... (20000001 bytes)'"));
  EXPECT_LT(r.output.size(), 1000u) << r.output.substr(0, 400);
}

TEST_F(ToolInputs, PosepredictOutEqualToCsvIsRefusedAndTheInputKept) {
  write_csv("train.csv");
  ASSERT_EQ(run(train_model("train.csv", "m.imp")).exit_code, 0);
  const std::string before = read_all(path("train.csv"));
  const auto r = run(
      {POSEPREDICT_EXE, "--model", path("m.imp"), "--csv", path("train.csv"), "--out", path("train.csv")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("is the input file given as --csv"));
  EXPECT_EQ(read_all(path("train.csv")), before);
}

// Eq. 8 with the input's y: columns: the printed and reported error is the mean absolute wrapped
// difference between the written predictions and the truth, in degrees.
TEST_F(ToolInputs, PosepredictScoresPredictionsAgainstTheInputsTargets) {
  write_csv("train.csv");
  ASSERT_EQ(run(train_model("train.csv", "m.imp")).exit_code, 0);
  const auto r = run({POSEPREDICT_EXE, "--model", path("m.imp"), "--csv", path("train.csv"), "--out",
                      path("p.csv"), "--report", path("score.json")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("posepredict: Eq. 8 pose error over 60 frames: overall "));
  const auto truth = imupose::io::to_tabular(imupose::io::read_csv(path("train.csv")), true);
  const imupose::io::CsvTable pred = imupose::io::read_csv(path("p.csv"));
  const int j0 = pred.column("y:j0"), j1 = pred.column("y:j1");
  ASSERT_TRUE(j0 >= 0 && j1 >= 0);
  ASSERT_EQ(static_cast<Eigen::Index>(pred.rows.size()), truth.y.rows());
  double sum = 0;
  for (Eigen::Index i = 0; i < truth.y.rows(); ++i)
    for (int j = 0; j < 2; ++j) {
      const double p =
          std::stod(pred.rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j == 0 ? j0 : j1)]);
      sum += std::abs(std::remainder(p - truth.y(i, j), 2 * M_PI)) * 180.0 / M_PI;
    }
  const double want = sum / static_cast<double>(truth.y.size());
  const std::string report = read_all(path("score.json"));
  const auto at = report.find("\"overall_deg\": ");
  ASSERT_NE(at, std::string::npos) << report;
  EXPECT_NEAR(std::stod(report.substr(at + 15)), want, 1e-9 * (1 + want));
  // --report without y: columns is refused before anything is written.
  {
    std::ofstream out(path("x_only.csv"));
    out << "x:left_wrist.pitch,x:left_wrist.roll\n0.1,0.2\n";
  }
  const auto r2 = run({POSEPREDICT_EXE, "--model", path("m.imp"), "--csv", path("x_only.csv"), "--out",
                       path("p2.csv"), "--report", path("s2.json")});
  EXPECT_EQ(r2.exit_code, 2) << r2.output;
  EXPECT_FALSE(fs::exists(path("p2.csv")));
}

TEST_F(ToolInputs, PosesynthBvhThatIsAFolderOrBinaryGivesAShortPrintableError) {
  auto r = run({POSESYNTH_EXE, "--bvh", dir_.string(), "--out", path("o.csv")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--bvh"));
  EXPECT_THAT(r.output, Not(HasSubstr("basic_")));
  {
    std::ofstream out(path("binary.bvh"), std::ios::binary);
    for (int i = 0; i < 100000; ++i) out.put(static_cast<char>((i * 131 + 7) % 256));
  }
  r = run({POSESYNTH_EXE, "--bvh", path("binary.bvh"), "--out", path("o.csv")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("binary.bvh"));
  EXPECT_TRUE(printable(r.output)) << r.output;
  EXPECT_LT(r.output.size(), 2000u);
  EXPECT_FALSE(fs::exists(path("o.csv")));
}

TEST_F(ToolInputs, PosesynthRefusesUnboundedOrMeaninglessFrameRatesAndFrames) {
  const std::string bvh = std::string(IMUPOSE_SOURCE_DIR) + "/tests/data/bvh/two_joint_zup.bvh";
  for (const std::string rate : {"1e7", "1e-9"}) {
    const auto r = run({POSESYNTH_EXE, "--bvh", bvh, "--out", path("o.csv"), "--rate", rate});
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("--rate: got '" + rate + "', expected a number in [1, 1000] Hz"));
  }
  auto r = run({POSESYNTH_EXE, "--bvh", bvh, "--out", path("o.csv"), "--last-frame", "-5"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("or 'last'"));
  r = run({POSESYNTH_EXE, "--bvh", bvh, "--out", path("o.csv"), "--first-frame", "10", "--last-frame", "5"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--last-frame 5 is before --first-frame 10"));
  EXPECT_FALSE(fs::exists(path("o.csv")));
}

TEST_F(ToolInputs, PosesynthLeavesNoSensorLogWhenOutCannotBeWritten) {
  const std::string bvh = data_root() + "/cmu-mb/walking/07_01.bvh";
  if (!fs::exists(bvh)) GTEST_SKIP() << "no recordings at " << data_root();
  const auto r =
      run({POSESYNTH_EXE, "--bvh", bvh, "--out", path("missing/o.csv"), "--sensor-log", path("log.csv")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--out"));
  EXPECT_FALSE(fs::exists(path("log.csv")));
  // Both written together when both can be; the default features are the tool chain's (gravity).
  const auto ok = run({POSESYNTH_EXE, "--bvh", bvh, "--out", path("o.csv"), "--sensor-log", path("log.csv"),
                       "--last-frame", "60"});
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_TRUE(fs::exists(path("log.csv")));
  EXPECT_THAT(read_all(path("o.csv")).substr(0, 400), HasSubstr("x:left_wrist.gx"));
}

TEST_F(ToolInputs, PoseevalRejectsBadNumbersBeforeLoadingAndLeavesNoFolder) {
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"--max-train-frames", "0"},
                                              {"--max-train-frames", "-5"},
                                              {"--rate", "-30"},
                                              {"--window-frames", "0"},
                                              {"--window", "0"},
                                              {"--kernel", "iso"}}) {
    std::vector<std::string> argv{POSEEVAL_EXE, "--out", path("report")};
    argv.insert(argv.end(), bad.begin(), bad.end());
    const auto r = run_tool_process(argv, 20.0, dir_.string());
    EXPECT_FALSE(r.timed_out) << bad[0];
    EXPECT_EQ(r.exit_code, 2) << bad[0] << " " << bad[1] << ": " << r.output;
    EXPECT_FALSE(fs::exists(path("report")));
  }
}

// --render re-renders the markdown and plots only: the report.json it reads (here in the output
// folder itself) is an input and stays byte for byte as it was.
TEST_F(ToolInputs, PoseevalRenderKeepsItsInputReportJson) {
  fs::create_directories(path("out"));
  const std::string json = R"({"options":{"kernel":"isotropic"},"dataset":{"benchmark":"b"}})";
  std::ofstream(path("out/report.json")) << json;
  const auto r = run({POSEEVAL_EXE, "--render", path("out/report.json"), "--out", path("out")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_all(path("out/report.json")), json);
  EXPECT_THAT(read_all(path("out/report.md")), HasSubstr("kernel isotropic"));
}

TEST_F(ToolInputs, PoseevalRenderOfABrokenReportWritesNothing) {
  std::ofstream(path("report.json")) << "{\"options\": 3}";
  const auto r = run({POSEEVAL_EXE, "--render", path("report.json"), "--out", path("out")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("not a poseeval report.json"));
  EXPECT_FALSE(fs::exists(path("out")));
}

TEST_F(ToolInputs, EveryToolHasVersionAndDefaultsInHelp) {
  for (const std::string exe : {POSESYNTH_EXE, POSEEVAL_EXE, POSETRAIN_EXE, POSEPREDICT_EXE, POSESUB_EXE,
                                POSESERVER_EXE, POSEVIEW_EXE, POSEEXPORT_EXE}) {
    const auto v = run({exe, "--version"});
    EXPECT_EQ(v.exit_code, 0) << exe;
    EXPECT_THAT(v.output, HasSubstr(fs::path(exe).filename().string() + " " + IMUPOSE_VERSION)) << exe;
  }
  EXPECT_THAT(run({POSESYNTH_EXE, "--help"}).output,
              HasSubstr("--features TEXT:{pitch_roll,gravity}=gravity"));
  EXPECT_THAT(run({POSEEVAL_EXE, "--help"}).output, HasSubstr("--kernel TEXT:{isotropic,ard}=isotropic"));
  EXPECT_THAT(run({POSESUB_EXE, "--help"}).output, HasSubstr("--timeout FLOAT|none=none"));
}

TEST_F(ToolInputs, PosesubBadUrlIsAUsageError) {
  const auto r = run({POSESUB_EXE, "--url", "bogus://x", "--timeout", "1"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--url 'bogus://x'"));
}

TEST_F(ToolInputs, PoseserverConfigErrorsQuoteAShortExcerpt) {
  // A config value is input like any other: a 10 kB log_level must not come back whole.
  const std::string huge(10000, 'x');
  std::ofstream(path("server.yaml")) << "model: none.imp\nlog_level: " << huge << "\n";
  const auto r = run({POSESERVER_EXE, "--check-config", "--config", path("server.yaml")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("log_level"));
  EXPECT_LT(r.output.size(), 600u) << r.output;
}

}  // namespace
