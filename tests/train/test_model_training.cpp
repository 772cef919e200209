// train::train_model: the frame caps per activity reach the GPs and the classifier.
#include "train/model_training.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

using namespace imupose;

// Two activities of 90 and 50 frames in 3 sequences each, separable in x.
train::TrainingFrames two_activities() {
  train::TrainingFrames f;
  const int counts[2] = {90, 50};
  const Eigen::Index n = counts[0] + counts[1];
  f.x.resize(n, 2);
  f.y.resize(n, 3);
  Eigen::Index row = 0;
  for (int a = 0; a < 2; ++a)
    for (int k = 0; k < counts[a]; ++k, ++row) {
      const double t = 0.1 * k;
      f.x.row(row) << std::sin(t) + 3.0 * a, std::cos(t);
      f.y.row(row) << std::sin(t), std::cos(t), 0.5 * a;
      f.activity.push_back(a == 0 ? "walk" : "run");
      f.sequence.push_back((a == 0 ? "w" : "r") + std::to_string(k * 3 / counts[a]));
    }
  return f;
}

train::TrainOptions fast_options() {
  train::TrainOptions o;
  o.gp.optimize = false;
  o.gp.initial = SeKernelParams::isotropic(1.0, 1.0, 0.1);
  o.svm.c_grid = {10.0};
  o.svm.gamma_grid = {0.5};
  o.svm.folds = 3;
  o.threads = 1;
  o.svm.threads = 1;
  return o;
}

TEST(ModelTraining, SvmFrameCapIsAppliedPerActivity) {
  train::TrainOptions o = fast_options();
  o.max_frames_per_activity = 40;
  o.max_svm_frames_per_activity = 30;
  const train::TrainResult r = train::train_model(two_activities(), ModelMetadata{}, o);
  ASSERT_EQ(r.model.activities.size(), 2U);
  EXPECT_EQ(r.model.activities[0].num_train(), 40);
  EXPECT_EQ(r.model.activities[1].num_train(), 40);
  ASSERT_TRUE(r.report.classifier.has_value());
  EXPECT_EQ(r.report.classifier->frames_per_class, (std::vector<Eigen::Index>{30, 30}));
}

TEST(ModelTraining, NoCapUsesEveryFrame) {
  const train::TrainResult r = train::train_model(two_activities(), ModelMetadata{}, fast_options());
  EXPECT_EQ(r.model.activities[0].num_train(), 90);
  EXPECT_EQ(r.model.activities[1].num_train(), 50);
  ASSERT_TRUE(r.report.classifier.has_value());
  EXPECT_EQ(r.report.classifier->frames_per_class, (std::vector<Eigen::Index>{90, 50}));
}

/// The InvalidArgument message of training on `f`, or "(trained)".
std::string training_error(const train::TrainingFrames& f, const ModelMetadata& md = {}) {
  try {
    (void)train::train_model(f, md, fast_options());
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "(trained)";
}

TEST(ModelTraining, DegenerateDataIsRefusedBeforeAnyFit) {
  // These trained silently to gamma = 1e-14 and a classifier below chance, or failed after seconds.
  train::TrainingFrames constant = two_activities();
  constant.x.col(1).setConstant(0.25);
  ModelMetadata md;
  md.feature_names = {"left_wrist.pitch", "left_wrist.roll"};
  EXPECT_EQ(training_error(constant, md),
            "training data: feature 'left_wrist.roll' has the same value 0.25 in all 140 frames; a constant "
            "input carries no information (dead sensor or wrong column?)");
  train::TrainingFrames identical = two_activities();
  for (Eigen::Index r = 0; r < 90; ++r) identical.x.row(r) << 0.5, -0.5;  // every walk frame the same
  EXPECT_EQ(training_error(identical),
            "training data: activity 'walk': all 90 frames have identical features; its GP would have "
            "nothing to learn");
  train::TrainingFrames huge = two_activities();
  huge.x(17, 0) = 1e300;
  EXPECT_EQ(training_error(huge),
            "training data: row 17, feature column 0 is 1e+300; features must be finite with |x| <= 1e100");
  train::TrainingFrames none = two_activities();
  none.x.resize(0, 2);
  none.y.resize(0, 3);
  none.activity.clear();
  none.sequence.clear();
  EXPECT_EQ(training_error(none), "training data: no frames");
}

}  // namespace
