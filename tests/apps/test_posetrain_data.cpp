// posetrain on degenerate or absurd training data, as a user runs it: each is refused before any
// training with exit 2, a message that names the file or the feature, and no model file. The library
// side of each case has its own unit test (io/csv_table, train/model_training, motion/virtual_sensor,
// learn/gp_training); this checks that the tool surfaces them as bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "support/e2e_util.hpp"

namespace {

namespace fs = std::filesystem;
using imupose::e2e::Child;
using imupose::e2e::read_file;

const std::string kTrain = POSETRAIN_EXE;

class PosetrainData : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("imupose_posetrain_data_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  /// Two activities, 40 frames each, features a.pitch, a.roll; a.roll constant when given, row 3 of
  /// a.pitch replaced when given.
  void write_csv(const std::string& name, double constant_roll = NAN, double huge_at_row_3 = NAN) const {
    std::ofstream out(path(name));
    out << "sequence,activity,x:a.pitch,x:a.roll,y:j0\n";
    for (int r = 0; r < 80; ++r) {
      const double t = 0.1 * r;
      const double pitch =
          r == 3 && !std::isnan(huge_at_row_3) ? huge_at_row_3 : std::sin(t) + (r < 40 ? -1 : 1);
      const double roll = std::isnan(constant_roll) ? std::cos(t) : constant_roll;
      out << "s" << r / 20 << "," << (r < 40 ? "walk" : "wave") << "," << pitch << "," << roll << ","
          << std::sin(pitch) << "\n";
    }
  }

  /// Runs posetrain with `args`; returns the exit code (-1: still running after `limit_s`).
  int train(const std::vector<std::string>& args, double limit_s = 60.0) {
    std::vector<std::string> argv{kTrain, "-q"};
    argv.insert(argv.end(), args.begin(), args.end());
    Child c(argv, path("out.txt"), path("err.txt"));
    return c.wait(limit_s);
  }
  std::string err() const { return read_file(path("err.txt")); }

  fs::path dir_;
};

TEST_F(PosetrainData, HeaderOnlyCsvNamesTheFile) {
  std::ofstream(path("empty.csv")) << "x:a.pitch,y:j0\n";
  EXPECT_EQ(train({"--csv", path("empty.csv"), "--out", path("m.imp")}), 2);
  EXPECT_NE(err().find(path("empty.csv") + ": no data rows after the header line"), std::string::npos)
      << err();
  EXPECT_FALSE(fs::exists(path("m.imp")));
}

TEST_F(PosetrainData, ConstantFeatureIsRefused) {
  write_csv("constant.csv", 0.5);
  EXPECT_EQ(train({"--csv", path("constant.csv"), "--out", path("m.imp")}), 2);
  EXPECT_NE(err().find("feature 'a.roll' has the same value 0.5 in all 80 frames"), std::string::npos)
      << err();
  EXPECT_FALSE(fs::exists(path("m.imp")));
}

TEST_F(PosetrainData, AbsurdFeatureIsRefusedBeforeTraining) {
  write_csv("huge.csv", NAN, 1e300);
  EXPECT_EQ(train({"--csv", path("huge.csv"), "--out", path("m.imp")}), 2);
  EXPECT_NE(err().find("row 3, feature 'a.pitch' is 1e+300"), std::string::npos) << err();
  EXPECT_FALSE(fs::exists(path("m.imp")));
}

TEST_F(PosetrainData, HugeGammaBoundEndsWithoutAModel) {
  // Used to run forever: gamma^2 overflowed, the jitter bound became inf and x10 never exceeded it.
  // The option's range refuses it before any work (the library's own refusal of an overflowing bound
  // is GpTraining.JitterLadderTerminatesForAnyOptions).
  write_csv("ok.csv");
  EXPECT_EQ(train({"--csv", path("ok.csv"), "--out", path("m.imp"), "--min-gamma", "1e200"}), 2) << err();
  EXPECT_NE(err().find("--min-gamma: got '1e200', expected a number in [0, 3.14159] rad"), std::string::npos)
      << err();
  EXPECT_FALSE(fs::exists(path("m.imp")));
}

TEST_F(PosetrainData, DuplicateSitesAreRefusedBeforeLoading) {
  // A model with a site twice can never be fed by poseserver; refused before the manifest is read.
  std::ofstream(path("m.yaml")) << "entries: []\n";
  EXPECT_EQ(train({"--manifest", path("m.yaml"), "--actor", "a", "--sites", "left_wrist,left_wrist", "--out",
                   path("m.imp")}),
            2);
  EXPECT_NE(err().find("site 'left_wrist' is listed twice"), std::string::npos) << err();
  EXPECT_FALSE(fs::exists(path("m.imp")));
}

}  // namespace
