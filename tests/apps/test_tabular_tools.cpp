// posetrain --csv and posepredict as a user runs them: exit codes, outputs, nothing half-written.
#include <sys/wait.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "imupose/model/model_file.hpp"
#include "io/csv_table.hpp"
#include "support/emulator.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct ToolRun {
  int code = -1;
  std::string output;
};

ToolRun run(const std::string& cmd) {
  const std::string full = imupose::test::through_emulator(cmd) + " 2>&1";
  ToolRun r;
  FILE* pipe = ::popen(full.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int status = ::pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class TabularTools : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("imupose_tools_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // Two activities whose sensor features live in different regions and whose "joint angles" are smooth
  // functions of the features: the GP must fit them and the SVM must separate the activities.
  void write_two_activity_csv(const std::string& name, int frames_per_sequence, unsigned seed) const {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.01);
    std::ofstream out(path(name));
    out << "sequence,activity,x:a.pitch,x:a.roll,x:b.pitch,x:b.roll,y:j0,y:j1,y:j2\n";
    for (int s = 0; s < 4; ++s) {
      const std::string activity = s % 2 == 0 ? "walk" : "wave";
      const double offset = s % 2 == 0 ? -1.0 : 1.0;
      for (int f = 0; f < frames_per_sequence; ++f) {
        const double t = 0.2 * f + 0.7 * s;
        const double x0 = offset + 0.3 * std::sin(t);
        const double x1 = offset + 0.3 * std::cos(t);
        const double x2 = 0.5 * std::sin(0.5 * t);
        const double x3 = 0.2 * std::cos(1.5 * t);
        out << "s" << s << "," << activity << "," << x0 << "," << x1 << "," << x2 << "," << x3 << ","
            << std::sin(x0) + x2 + noise(rng) << "," << x1 * x3 + noise(rng) << ","
            << 0.3 * offset + noise(rng) << "\n";
      }
    }
  }

  fs::path dir_;
};

const std::string kTrain = POSETRAIN_EXE;
const std::string kPredict = POSEPREDICT_EXE;

TEST_F(TabularTools, HelpExitsZeroAndDescribesTheCsv) {
  const ToolRun t = run(kTrain + " --help");
  EXPECT_EQ(t.code, 0);
  EXPECT_THAT(t.output, HasSubstr("x:<name>"));
  const ToolRun p = run(kPredict + " --help");
  EXPECT_EQ(p.code, 0);
  EXPECT_THAT(p.output, HasSubstr("window_class"));
}

TEST_F(TabularTools, TrainThenPredictRecoversTargetsAndActivities) {
  write_two_activity_csv("train.csv", 60, 1);
  write_two_activity_csv("test.csv", 30, 2);
  const ToolRun t = run(kTrain + " --csv " + path("train.csv") + " --out " + path("m.imp") + " --report " +
                        path("r.json") + " --quiet");
  ASSERT_EQ(t.code, 0) << t.output;
  const imupose::Model model = imupose::load_model(path("m.imp"));
  ASSERT_EQ(model.activities.size(), 2U);
  EXPECT_TRUE(model.classifier.has_value());
  EXPECT_EQ(model.metadata.feature_representation, "pitch_roll");
  EXPECT_EQ(model.metadata.sensor_sites, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(model.metadata.joint_names, (std::vector<std::string>{"j0", "j1", "j2"}));
  std::ifstream report(path("r.json"));
  std::stringstream rs;
  rs << report.rdbuf();
  EXPECT_THAT(rs.str(), HasSubstr("\"chosen_C\""));
  EXPECT_THAT(rs.str(), HasSubstr("\"theta_standardised\""));

  const ToolRun p = run(kPredict + " --model " + path("m.imp") + " --csv " + path("test.csv") + " --out " +
                        path("p.csv") + " --variance");
  ASSERT_EQ(p.code, 0) << p.output;
  const auto truth = imupose::io::to_tabular(imupose::io::read_csv(path("test.csv")), true);
  const auto table = imupose::io::read_csv(path("p.csv"));
  EXPECT_EQ(table.header.front(), "sequence");
  ASSERT_GE(table.column("class"), 0);
  ASSERT_GE(table.column("w:walk"), 0);
  // posetrain stores per-joint factors: one variance column per joint, no shared one.
  EXPECT_TRUE(model.uncertainty.has_value());
  EXPECT_EQ(table.column("var"), -1);
  for (int j = 0; j < 3; ++j) ASSERT_GE(table.column("var:j" + std::to_string(j)), 0) << j;
  ASSERT_EQ(table.rows.size(), static_cast<std::size_t>(truth.x.rows()));
  double abs_err = 0;
  int correct = 0;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    for (int j = 0; j < 3; ++j)
      abs_err += std::abs(
          std::stod(table.rows[r][static_cast<std::size_t>(table.column("y:j" + std::to_string(j)))]) -
          truth.y(static_cast<Eigen::Index>(r), j));
    correct += table.rows[r][static_cast<std::size_t>(table.column("class"))] == truth.activity[r] ? 1 : 0;
    for (int j = 0; j < 3; ++j)
      EXPECT_GT(std::stod(table.rows[r][static_cast<std::size_t>(table.column("var:j" + std::to_string(j)))]),
                0.0);
  }
  EXPECT_LT(abs_err / (3.0 * static_cast<double>(table.rows.size())), 0.05);
  EXPECT_EQ(correct, static_cast<int>(table.rows.size()));
}

// --variance with a known activity: var:<joint> = s_j · the GP's shared variance (Eq. 4), which
// --shared-variance writes as the one column 'var' (the output of models without per-joint factors).
TEST_F(TabularTools, PerJointVarianceColumnsScaleTheSharedOne) {
  write_two_activity_csv("train.csv", 40, 4);
  ASSERT_EQ(run(kTrain + " -q --csv " + path("train.csv") + " --out " + path("m.imp")).code, 0);
  const imupose::Model model = imupose::load_model(path("m.imp"));
  ASSERT_TRUE(model.uncertainty.has_value());
  const std::string base = kPredict + " --model " + path("m.imp") + " --csv " + path("train.csv") +
                           " --activity walk --variance --out ";
  ASSERT_EQ(run(base + path("joint.csv")).code, 0);
  ASSERT_EQ(run(base + path("shared.csv") + " --shared-variance").code, 0);
  const auto joint = imupose::io::read_csv(path("joint.csv"));
  const auto shared = imupose::io::read_csv(path("shared.csv"));
  ASSERT_GE(shared.column("var"), 0);
  EXPECT_EQ(shared.column("var:j0"), -1);
  const Eigen::VectorXd s = model.uncertainty->at("walk").factor();
  ASSERT_EQ(joint.rows.size(), shared.rows.size());
  for (std::size_t r = 0; r < joint.rows.size(); ++r) {
    const double v = std::stod(shared.rows[r][static_cast<std::size_t>(shared.column("var"))]);
    for (int j = 0; j < 3; ++j) {
      const double vj =
          std::stod(joint.rows[r][static_cast<std::size_t>(joint.column("var:j" + std::to_string(j)))]);
      EXPECT_NEAR(vj, s(j) * v, 1e-12 * s(j) * v) << r << "," << j;
    }
  }
  // The factors differ between joints (j2 is a constant offset plus noise, j0 a smooth function).
  EXPECT_NE(s(0), s(2));
}

TEST_F(TabularTools, KnownActivityModeUsesOneGp) {
  write_two_activity_csv("train.csv", 40, 3);
  ASSERT_EQ(run(kTrain + " -q --no-classifier --csv " + path("train.csv") + " --out " + path("m.imp")).code,
            0);
  const ToolRun streaming =
      run(kPredict + " --model " + path("m.imp") + " --csv " + path("train.csv") + " --out " + path("p.csv"));
  EXPECT_EQ(streaming.code, 2);
  EXPECT_THAT(streaming.output, HasSubstr("no classifier: give --activity or --oracle"));
  EXPECT_EQ(run(kPredict + " --model " + path("m.imp") + " --csv " + path("train.csv") + " --out " +
                path("p.csv") + " --activity walk")
                .code,
            0);
  EXPECT_EQ(run(kPredict + " --model " + path("m.imp") + " --csv " + path("train.csv") + " --out " +
                path("o.csv") + " --oracle")
                .code,
            0);
  const ToolRun unknown = run(kPredict + " --model " + path("m.imp") + " --csv " + path("train.csv") +
                              " --out " + path("u.csv") + " --activity golf");
  EXPECT_EQ(unknown.code, 2);
  EXPECT_THAT(unknown.output, HasSubstr("'golf' is not in the model (activities: walk, wave)"));
}

TEST_F(TabularTools, BadCsvFailsWithLineAndColumnAndWritesNothing) {
  {
    std::ofstream out(path("bad.csv"));
    out << "x:a,y:b\n1,2\n3,oops\n";
  }
  const ToolRun t = run(kTrain + " --csv " + path("bad.csv") + " --out " + path("m.imp"));
  EXPECT_EQ(t.code, 2);
  EXPECT_THAT(t.output, HasSubstr("bad.csv:3: column 2 ('y:b'): expected a finite number, found 'oops'"));
  EXPECT_FALSE(fs::exists(path("m.imp")));

  write_two_activity_csv("train.csv", 20, 4);
  ASSERT_EQ(run(kTrain + " -q --csv " + path("train.csv") + " --out " + path("m.imp")).code, 0);
  {
    std::ofstream out(path("missing.csv"));
    out << "x:a.pitch,x:b.roll\n1,2\n";
  }
  const ToolRun p = run(kPredict + " --model " + path("m.imp") + " --csv " + path("missing.csv") + " --out " +
                        path("p.csv"));
  EXPECT_EQ(p.code, 2);
  EXPECT_THAT(p.output, HasSubstr("missing feature columns the model needs: x:a.roll, x:b.pitch"));
  EXPECT_FALSE(fs::exists(path("p.csv")));
}

TEST_F(TabularTools, CorruptModelIsABadInputNotACrash) {
  {
    std::ofstream out(path("junk.imp"), std::ios::binary);
    out << "not a model";
  }
  write_two_activity_csv("test.csv", 5, 5);
  const ToolRun p = run(kPredict + " --model " + path("junk.imp") + " --csv " + path("test.csv") + " --out " +
                        path("p.csv"));
  EXPECT_EQ(p.code, 2);
  EXPECT_THAT(p.output, HasSubstr("junk.imp"));
  EXPECT_FALSE(fs::exists(path("p.csv")));
}

TEST_F(TabularTools, UsageErrorsExitTwo) {
  EXPECT_EQ(run(kTrain).code, 2);
  EXPECT_EQ(run(kTrain + " --csv /nonexistent.csv --out x.imp").code, 2);
  EXPECT_EQ(run(kPredict + " --model").code, 2);
}

}  // namespace

namespace {

// posetrain from recordings: the shipped CMU manifest, one person (subject 07). Label "data" would be
// more precise, but this file's other tests are unit tests; it skips when the data are absent.
TEST_F(TabularTools, ManifestTrainingRecordsTheSensorLayout) {
  const char* root = std::getenv("IMUPOSE_DATA_ROOT");
  if (root == nullptr || !fs::exists(fs::path(root) / "cmu-mb" / "walking" / "07_01.bvh"))
    GTEST_SKIP() << "motion-capture data not found (IMUPOSE_DATA_ROOT=" << (root ? root : "unset") << ")";
  const std::string manifest = std::string(IMUPOSE_SOURCE_DIR) + "/models/manifests/cmu.yaml";
  const ToolRun t = run(kTrain + " -q --manifest " + manifest + " --data-root " + root +
                        " --actor 07 --max-frames 120 --features pitch_roll --noise white:1 --out " +
                        path("m.imp") + " --report " + path("r.json"));
  ASSERT_EQ(t.code, 0) << t.output;
  const imupose::Model model = imupose::load_model(path("m.imp"));
  ASSERT_EQ(model.activities.size(), 1U);
  EXPECT_EQ(model.activities[0].activity, "walk");
  EXPECT_EQ(model.activities[0].num_train(), 120);
  EXPECT_EQ(model.metadata.feature_representation, "pitch_roll");
  EXPECT_EQ(model.metadata.sensor_sites,
            (std::vector<std::string>{"left_wrist", "right_wrist", "left_shin", "right_shin"}));
  EXPECT_EQ(model.metadata.joint_names.size(), 35U);
  EXPECT_EQ(model.input_dim(), 8);
  EXPECT_TRUE(fs::exists(path("r.json")));

  const ToolRun bad = run(kTrain + " -q --manifest " + manifest + " --data-root " + root +
                          " --actor nobody --out " + path("n.imp"));
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_THAT(bad.output, HasSubstr("nobody"));
  EXPECT_FALSE(fs::exists(path("n.imp")));
}

}  // namespace
