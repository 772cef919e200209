// Cross-validated (C, gamma) selection and the one-call training API: folds, determinism across thread
// counts, progress, Platt fit, and input validation.
#include "imupose/learn/svm_cross_validation.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <set>

#include "support/svm_test_support.hpp"

namespace imupose {
namespace {

using test::make_clusters;
using ::testing::HasSubstr;

std::vector<std::string> names(int n) {
  return test::numbered_names("act", n);
}

SvmTrainOptions small_grid() {
  SvmTrainOptions o;
  o.c_grid = {1, 100};
  o.gamma_grid = {0.05, 0.5};
  o.folds = 3;
  o.threads = 1;
  return o;
}

TEST(LogGrid, SpansTheRangeInDecades) {
  const auto g = log_grid(0.01, 100, 5);
  ASSERT_EQ(g.size(), 5U);
  EXPECT_DOUBLE_EQ(g[0], 0.01);
  EXPECT_NEAR(g[2], 1.0, 1e-12);
  EXPECT_NEAR(g[4], 100.0, 1e-9);
  EXPECT_THROW(log_grid(0, 1, 3), InvalidArgument);
}

TEST(AssignFolds, StratifiedFoldsAreContiguousBlocksPerClass) {
  Eigen::VectorXi label(30);
  for (int i = 0; i < 30; ++i) label(i) = i < 12 ? 0 : (i < 27 ? 1 : 2);  // 12, 15, 3 frames
  Eigen::VectorXi fold;
  ASSERT_EQ(assign_folds(label, 3, {}, 3, fold), 3);
  for (int c = 0; c < 3; ++c) {
    std::vector<int> per_fold(3, 0);
    int last = -1;
    for (int i = 0; i < 30; ++i) {
      if (label(i) != c) continue;
      EXPECT_GE(fold(i), last) << "blocks follow the input order";
      last = fold(i);
      ++per_fold[static_cast<std::size_t>(fold(i))];
    }
    const int total = per_fold[0] + per_fold[1] + per_fold[2];
    for (int f = 0; f < 3; ++f) EXPECT_EQ(per_fold[static_cast<std::size_t>(f)], total / 3) << "class " << c;
  }
}

TEST(AssignFolds, GroupsAreNeverSplitAndFoldsAreBalanced) {
  std::vector<std::string> groups;
  Eigen::VectorXi label(60);
  const int sizes[] = {20, 10, 10, 8, 6, 6};
  int row = 0;
  for (int g = 0; g < 6; ++g)
    for (int k = 0; k < sizes[g]; ++k, ++row) {
      groups.push_back("seq" + std::to_string(g));
      label(row) = g % 2;
    }
  Eigen::VectorXi fold;
  ASSERT_EQ(assign_folds(label, 2, groups, 3, fold), 3);
  std::map<std::string, std::set<int>> folds_of_group;
  std::vector<int> load(3, 0);
  for (int i = 0; i < 60; ++i) {
    folds_of_group[groups[static_cast<std::size_t>(i)]].insert(fold(i));
    ++load[static_cast<std::size_t>(fold(i))];
  }
  for (const auto& [g, f] : folds_of_group) EXPECT_EQ(f.size(), 1U) << g;
  // Largest first to the lightest fold: 20 | 10 | 10, then 8 -> fold 1, 6 -> fold 2, 6 -> fold 2.
  EXPECT_EQ(load, (std::vector<int>{20, 18, 22}));
  // Fewer groups than folds: the fold count drops to the group count.
  std::vector<std::string> two(60, "a");
  for (int i = 30; i < 60; ++i) two[static_cast<std::size_t>(i)] = "b";
  EXPECT_EQ(assign_folds(label, 2, two, 5, fold), 2);
}

TEST(TrainSvm, SelectsAGoodPairAndReportsEverything) {
  const auto data = make_clusters(3, 60, 4, 0.8, 17);
  std::vector<CvProgress> seen;
  SvmTrainOptions o = small_grid();
  o.progress = [&](const CvProgress& p) { seen.push_back(p); };
  const SvmTrainResult r = train_svm(data.x, data.label, names(3), o);
  ASSERT_EQ(r.report.grid.size(), 4U);
  EXPECT_EQ(r.report.folds, 3);
  EXPECT_FALSE(r.report.grouped_folds);
  EXPECT_EQ(r.report.cv_frames, 180);
  double best = 0;
  for (const auto& p : r.report.grid) best = std::max(best, p.accuracy);
  EXPECT_EQ(r.report.cv_accuracy, best);
  EXPECT_GT(r.report.cv_accuracy, 0.9);
  ASSERT_EQ(seen.size(), 12U);  // 4 grid points x 3 folds
  EXPECT_EQ(seen.back().done, 12U);
  EXPECT_EQ(seen.back().total, 12U);
  EXPECT_EQ(seen.back().best_accuracy, best);
  EXPECT_EQ(r.report.support_vectors_per_class.size(), 3U);
  EXPECT_EQ(r.report.support_vectors_union, r.model.num_support_vectors());
  EXPECT_EQ(r.report.frames_per_class, (std::vector<Eigen::Index>{60, 60, 60}));
  EXPECT_TRUE(r.model.standardizer.enabled);
  EXPECT_EQ(r.model.c, r.report.chosen_c);
  EXPECT_EQ(r.model.gamma, r.report.chosen_gamma);
  EXPECT_FALSE(r.model.has_probability());
  EXPECT_GE(r.report.total_seconds, r.report.cv_seconds);
  // The trained model classifies its own (well separated) training frames.
  SvmWorkspace ws = r.model.workspace();
  int correct = 0;
  for (Eigen::Index i = 0; i < data.x.rows(); ++i)
    if (r.model.predict(data.x.row(i).transpose(), ws) == data.label(i)) ++correct;
  EXPECT_GT(correct, 0.95 * static_cast<double>(data.x.rows()));
}

TEST(TrainSvm, ThreadCountDoesNotChangeTheResult) {
  const auto data = make_clusters(3, 40, 3, 1.3, 2);
  SvmTrainOptions o = small_grid();
  o.probability = true;
  const SvmTrainResult one = train_svm(data.x, data.label, names(3), o);
  o.threads = 3;
  const SvmTrainResult many = train_svm(data.x, data.label, names(3), o);
  ASSERT_EQ(one.report.grid.size(), many.report.grid.size());
  for (std::size_t g = 0; g < one.report.grid.size(); ++g) {
    EXPECT_EQ(one.report.grid[g].accuracy, many.report.grid[g].accuracy);
    EXPECT_EQ(one.report.grid[g].iterations, many.report.grid[g].iterations);
  }
  EXPECT_EQ(one.model.coefficients, many.model.coefficients);
  EXPECT_EQ(one.model.bias, many.model.bias);
  EXPECT_EQ(one.model.platt_a, many.model.platt_a);
  EXPECT_EQ(one.model.platt_b, many.model.platt_b);
}

TEST(TrainSvm, SharedKernelTableDoesNotChangeTheResult) {
  const auto data = make_clusters(4, 70, 5, 1.1, 17);
  SvmTrainOptions o = small_grid();
  o.c_grid = {0.5, 20};
  o.gamma_grid = {0.1, 0.3, 1.0};
  o.threads = 2;
  o.probability = true;
  o.cv_kernel_table_bytes = 0;  // every SMO run computes its own kernel rows
  const SvmTrainResult computed = train_svm(data.x, data.label, names(4), o);
  o.cv_kernel_table_bytes = SvmTrainOptions{}.cv_kernel_table_bytes;
  const SvmTrainResult shared = train_svm(data.x, data.label, names(4), o);
  ASSERT_EQ(computed.report.grid.size(), 6U);
  ASSERT_EQ(shared.report.grid.size(), 6U);
  for (std::size_t g = 0; g < 6; ++g) {
    EXPECT_EQ(computed.report.grid[g].accuracy, shared.report.grid[g].accuracy) << g;
    EXPECT_EQ(computed.report.grid[g].iterations, shared.report.grid[g].iterations) << g;
  }
  EXPECT_EQ(computed.report.chosen_c, shared.report.chosen_c);
  EXPECT_EQ(computed.report.chosen_gamma, shared.report.chosen_gamma);
  ASSERT_EQ(computed.report.platt.size(), shared.report.platt.size());
  for (std::size_t k = 0; k < computed.report.platt.size(); ++k) {
    EXPECT_EQ(computed.report.platt[k].a, shared.report.platt[k].a);
    EXPECT_EQ(computed.report.platt[k].b, shared.report.platt[k].b);
  }
  EXPECT_TRUE(computed.model.support_vectors == shared.model.support_vectors);
  EXPECT_TRUE(computed.model.coefficients == shared.model.coefficients);
  EXPECT_TRUE(computed.model.bias == shared.model.bias);
  // The final machines read the table too (all 280 frames fit the budget), on the same iterations.
  EXPECT_EQ(computed.report.iterations_per_class, shared.report.iterations_per_class);
}

TEST(TrainSvm, PlattSigmoidsIncreaseWithTheDecisionValue) {
  const auto data = make_clusters(3, 50, 3, 1.0, 8);
  SvmTrainOptions o = small_grid();
  o.c_grid = {10};
  o.gamma_grid = {0.3};
  o.probability = true;  // a single pair still runs CV for held-out decision values
  const SvmTrainResult r = train_svm(data.x, data.label, names(3), o);
  ASSERT_TRUE(r.model.has_probability());
  ASSERT_EQ(r.report.platt.size(), 3U);
  EXPECT_EQ(r.report.grid.size(), 1U);
  for (Eigen::Index k = 0; k < 3; ++k) EXPECT_LT(r.model.platt_a(k), 0.0);
  SvmWorkspace ws = r.model.workspace();
  Eigen::VectorXd p(3);
  r.model.decision_values(data.x.row(0).transpose(), ws, ws.decision);
  r.model.probabilities(ws.decision, p);
  EXPECT_NEAR(p.sum(), 1.0, 1e-12);
  EXPECT_EQ(SvmModel::argmax(p), SvmModel::argmax(ws.decision));
}

TEST(TrainSvm, SinglePairWithoutProbabilitySkipsCrossValidation) {
  const auto data = make_clusters(2, 30, 2, 1.0, 8);
  SvmTrainOptions o;
  o.c_grid = {3};
  o.gamma_grid = {0.2};
  const SvmTrainResult r = train_svm(data.x, data.label, names(2), o);
  EXPECT_TRUE(r.report.grid.empty());
  EXPECT_TRUE(std::isnan(r.report.cv_accuracy));
  EXPECT_EQ(r.report.chosen_c, 3);
  EXPECT_EQ(r.report.chosen_gamma, 0.2);
}

TEST(TrainSvm, GroupedFoldsAndStringLabels) {
  const auto data = make_clusters(2, 60, 3, 1.0, 12);
  std::vector<std::string> activity;
  std::vector<std::string> groups;
  for (Eigen::Index i = 0; i < data.x.rows(); ++i) {
    activity.push_back(data.label(i) == 0 ? "walk" : "run");
    groups.push_back("seq" + std::to_string(i / 20));
  }
  SvmTrainOptions o = small_grid();
  const SvmTrainResult r = train_svm(data.x, activity, o, groups);
  EXPECT_EQ(r.model.class_names, (std::vector<std::string>{"walk", "run"}));  // first appearance
  EXPECT_TRUE(r.report.grouped_folds);
  EXPECT_EQ(r.report.folds, 3);
}

TEST(TrainSvm, CrossValidationSubsamplesLargeInputs) {
  const auto data = make_clusters(2, 100, 2, 1.0, 12);
  SvmTrainOptions o = small_grid();
  o.cv_max_frames = 50;
  const SvmTrainResult r = train_svm(data.x, data.label, names(2), o);
  EXPECT_EQ(r.report.cv_frames, 50);
  EXPECT_EQ(r.report.frames_per_class, (std::vector<Eigen::Index>{100, 100}));
}

void expect_invalid(const std::function<void()>& f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "no InvalidArgument; expected '" << fragment << "'";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr(fragment));
  }
}

TEST(TrainSvm, BadInputsAreInvalidArguments) {
  const auto data = make_clusters(3, 10, 2, 1.0, 1);
  const SvmTrainOptions o = small_grid();
  expect_invalid([&] { train_svm(data.x, Eigen::VectorXi::Zero(30), {"walk"}, o); }, "1 class ('walk')");
  expect_invalid([&] { train_svm(data.x, data.label, names(4), o); }, "class 'act3' (index 3) has no frames");
  expect_invalid([&] { train_svm(data.x, data.label.head(29), names(3), o); }, "30 rows but labels 29");
  expect_invalid([&] { train_svm(data.x, data.label, names(3), o, std::vector<std::string>(5, "g")); },
                 "30 rows but groups 5");
  Eigen::MatrixXd nan_x = data.x;
  nan_x(4, 1) = std::nan("");
  expect_invalid([&] { train_svm(nan_x, data.label, names(3), o); }, "feature 1 of row 4 is not finite");
  Eigen::MatrixXd inf_x = data.x;
  inf_x(2, 0) = -std::numeric_limits<double>::infinity();
  expect_invalid([&] { train_svm(inf_x, data.label, names(3), o); }, "row 2 is not finite");
  Eigen::VectorXi bad = data.label;
  bad(3) = 7;
  expect_invalid([&] { train_svm(data.x, bad, names(3), o); }, "label 7 of row 3");
  SvmTrainOptions bad_grid = o;
  bad_grid.gamma_grid = {0.1, -1};
  expect_invalid([&] { train_svm(data.x, data.label, names(3), bad_grid); }, "gamma grid");
  SvmTrainOptions bad_folds = o;
  bad_folds.folds = 1;
  expect_invalid([&] { train_svm(data.x, data.label, names(3), bad_folds); }, "folds >= 2");
  expect_invalid([&] { train_svm(data.x, std::vector<std::string>(30, "walk"), o); }, "1 class ('walk')");
  std::vector<std::string> dup = {"a", "a", "b"};
  expect_invalid([&] { train_svm(data.x, data.label, dup, o); }, "unique");
}

}  // namespace
}  // namespace imupose
