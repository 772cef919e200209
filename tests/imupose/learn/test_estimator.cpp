// Estimator (Eq. 7): equals the hand-computed blend of the activity GPs with the window weights, in
// each window mode; evaluates only GPs with non-zero weight; allocation-free update; validation.
#include "support/alloc_counter.hpp"  // first: replaces operator new, enables Eigen's malloc check

#include "imupose/learn/estimator.hpp"
#include "imupose/learn/gp_training.hpp"
#include "imupose/learn/svm_training.hpp"

#include <gtest/gtest.h>

#include <random>

#include "support/svm_test_support.hpp"

namespace imupose {
namespace {

struct Fixture {
  std::vector<GpModel> gps;
  SvmModel svm;
  test::Clusters data;
};

// Three activities in 2-D feature space; each GP maps features to D = 3 outputs with its own function.
Fixture make_fixture(bool probability) {
  Fixture f;
  f.data = test::make_clusters(3, 30, 2, 0.6, 99);
  const char* names[] = {"walk", "run", "jump"};
  for (int a = 0; a < 3; ++a) {
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = 0; i < f.data.x.rows(); ++i)
      if (f.data.label(i) == a) rows.push_back(i);
    Eigen::MatrixXd x(static_cast<Eigen::Index>(rows.size()), 2);
    Eigen::MatrixXd y(x.rows(), 3);
    for (Eigen::Index r = 0; r < x.rows(); ++r) {
      x.row(r) = f.data.x.row(rows[static_cast<std::size_t>(r)]);
      y(r, 0) = std::sin(x(r, 0)) + a;
      y(r, 1) = x(r, 1) * (a + 1);
      y(r, 2) = 0.5 * x(r, 0) * x(r, 1) - a;
    }
    GpTrainOptions o;
    o.optimize = false;
    o.initial = SeKernelParams::isotropic(1.0, 1.0, 0.1);
    f.gps.push_back(train_gp(names[a], x, y, o).model);
  }
  // Classifier classes in a different order than the GPs: run, jump, walk.
  Eigen::VectorXi svm_label(f.data.label.size());
  for (Eigen::Index i = 0; i < svm_label.size(); ++i) svm_label(i) = (f.data.label(i) + 2) % 3;
  OneVsAllOptions o;
  o.c = 10;
  o.gamma = 0.5;
  f.svm = train_one_vs_all(f.data.x, svm_label, {"run", "jump", "walk"}, o);
  if (probability) {
    f.svm.platt_a = Eigen::Vector3d(-2.0, -1.5, -1.0);
    f.svm.platt_b = Eigen::Vector3d(0.1, -0.2, 0.0);
  }
  return f;
}

// A stream that walks, runs, then jumps, with noise so the SVM errs sometimes.
Eigen::MatrixXd stream(const Fixture& f, int per_activity) {
  Eigen::MatrixXd x(3 * per_activity, 2);
  std::mt19937 rng(1);
  std::normal_distribution<double> n01;
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    int count = 0;
    for (Eigen::Index i = 0; i < f.data.x.rows(); ++i)
      if (f.data.label(i) == a) {
        centre += f.data.x.row(i).transpose();
        ++count;
      }
    centre /= count;
    for (int t = 0; t < per_activity; ++t)
      x.row(a * per_activity + t) = (centre + 0.8 * Eigen::Vector2d(n01(rng), n01(rng))).transpose();
  }
  return x;
}

// GP index of SVM class k: classes are run, jump, walk; GPs are walk, run, jump.
Eigen::Index gp_of_class(Eigen::Index k) {
  return (k + 1) % 3;
}

TEST(Estimator, HistogramModeEqualsTheHandComputedBlend) {
  const Fixture f = make_fixture(false);
  WindowSettings s;  // histogram, w = 15
  Estimator est(f.gps, f.svm, s);
  ActivityWindow window(3, s);
  SvmWorkspace ws = f.svm.workspace();
  const Eigen::MatrixXd xs = stream(f, 40);
  int blended_frames = 0;
  for (Eigen::Index t = 0; t < xs.rows(); ++t) {
    const Eigen::VectorXd x = xs.row(t).transpose();
    ASSERT_TRUE(est.update(x, t * 10000));
    const Eigen::Index cls = gp_of_class(f.svm.predict(x, ws));
    window.update(cls);
    EXPECT_EQ(est.frame_class(), cls);
    EXPECT_EQ(est.window_class(), window.argmax());
    ASSERT_LT((est.weights() - window.weights()).cwiseAbs().maxCoeff(), 1e-15);
    Eigen::VectorXd expected = Eigen::VectorXd::Zero(3);
    int active = 0;
    for (Eigen::Index g = 0; g < 3; ++g) {
      if (window.weights()(g) == 0) continue;
      expected += window.weights()(g) * predict_frame_mean(f.gps[static_cast<std::size_t>(g)], x);
      ++active;
    }
    EXPECT_EQ(est.evaluated_models(), active);
    if (active > 1) ++blended_frames;
    ASSERT_LT((est.mean() - expected).cwiseAbs().maxCoeff(), 1e-12) << "frame " << t;
  }
  EXPECT_GT(blended_frames, 5) << "the stream must exercise real blends (switches, misclassifications)";
  // reset() restarts the window: the next frame alone decides.
  est.reset();
  EXPECT_EQ(est.window_class(), -1);
  ASSERT_TRUE(est.update(xs.row(0).transpose()));
  EXPECT_EQ(est.weights()(est.frame_class()), 1.0);
  EXPECT_EQ(est.evaluated_models(), 1);
}

TEST(Estimator, FrameAndHmmModes) {
  const Fixture f = make_fixture(true);
  const Eigen::MatrixXd xs = stream(f, 30);
  SvmWorkspace ws = f.svm.workspace();
  WindowSettings frame;
  frame.mode = WindowMode::kFrame;
  Estimator est_frame(f.gps, f.svm, frame);
  WindowSettings hmm_settings;
  hmm_settings.mode = WindowMode::kHmm;
  hmm_settings.prune_below = 0.05;
  Estimator est_hmm(f.gps, f.svm, hmm_settings);
  HmmFilter hmm(3, hmm_settings.hmm_stay, hmm_settings.hmm_emission_floor);
  Eigen::VectorXd p_svm(3);
  Eigen::VectorXd p(3);
  for (Eigen::Index t = 0; t < xs.rows(); ++t) {
    const Eigen::VectorXd x = xs.row(t).transpose();
    ASSERT_TRUE(est_frame.update(x));
    ASSERT_TRUE(est_hmm.update(x));
    const Eigen::Index cls = gp_of_class(f.svm.predict(x, ws));
    // Frame mode: the frame's class alone.
    EXPECT_EQ(est_frame.evaluated_models(), 1);
    EXPECT_EQ(est_frame.window_class(), cls);
    ASSERT_LT((est_frame.mean() - predict_frame_mean(f.gps[static_cast<std::size_t>(cls)], x))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12);
    // HMM mode: forward filter on the Platt probabilities (GP order), pruned below 0.05.
    f.svm.probabilities(ws.decision, p_svm);
    for (Eigen::Index k = 0; k < 3; ++k) p(gp_of_class(k)) = p_svm(k);
    ASSERT_LT((est_hmm.probabilities() - p).cwiseAbs().maxCoeff(), 1e-15);
    const Eigen::VectorXd alpha = hmm.update(p);
    ASSERT_LT((est_hmm.raw_weights() - alpha).cwiseAbs().maxCoeff(), 1e-15);
    Eigen::VectorXd w = (alpha.array() >= 0.05).select(alpha, 0.0);
    w /= w.sum();
    ASSERT_LT((est_hmm.weights() - w).cwiseAbs().maxCoeff(), 1e-15);
    Eigen::VectorXd expected = Eigen::VectorXd::Zero(3);
    for (Eigen::Index g = 0; g < 3; ++g)
      if (w(g) > 0) expected += w(g) * predict_frame_mean(f.gps[static_cast<std::size_t>(g)], x);
    ASSERT_LT((est_hmm.mean() - expected).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(est_hmm.evaluated_models(), (w.array() > 0).count());
  }
}

TEST(Estimator, VarianceIsTheWeightedGpVariance) {
  const Fixture f = make_fixture(false);
  EstimatorOptions opt;
  opt.variance = true;
  Estimator est(f.gps, f.svm, WindowSettings{}, opt);
  const Eigen::MatrixXd xs = stream(f, 20);
  for (Eigen::Index t = 0; t < xs.rows(); ++t) {
    const Eigen::VectorXd x = xs.row(t).transpose();
    ASSERT_TRUE(est.update(x));
    double expected = 0;
    double single_frame = 0;  // predict_frame with a plain scratch: the solve reads L itself
    for (Eigen::Index g = 0; g < 3; ++g)
      if (est.weights()(g) > 0) {
        const GpModel& gp = f.gps[static_cast<std::size_t>(g)];
        expected += est.weights()(g) * predict_variance(gp, x.transpose())(0);
        GpScratch plain(gp);
        Eigen::VectorXd mean(gp.output_dim());
        double var = 0;
        ASSERT_TRUE(predict_frame(gp, x, mean, plain, &var));
        single_frame += est.weights()(g) * var;
      }
    ASSERT_NEAR(est.variance(), expected, 1e-12);
    // The Estimator's packed copy of L (AVX2 CPUs, portable build) gives bitwise the same variance.
    ASSERT_EQ(est.variance(), single_frame);
    ASSERT_GT(est.variance(), 0.0);
  }
}

TEST(Estimator, VarianceCanBeSwitchedOffAndOnBetweenFrames) {
  const Fixture f = make_fixture(false);
  EstimatorOptions opt;
  opt.variance = true;
  Estimator on(f.gps, f.svm, WindowSettings{}, opt);
  Estimator toggled(f.gps, f.svm, WindowSettings{}, opt);
  const Eigen::MatrixXd xs = stream(f, 12);
  for (Eigen::Index t = 0; t < xs.rows(); ++t) {
    const bool want = t % 3 != 1;
    toggled.set_variance(want);
    EXPECT_EQ(toggled.options().variance, want);
    ASSERT_TRUE(on.update(xs.row(t).transpose()));
    ASSERT_TRUE(toggled.update(xs.row(t).transpose()));
    // The pose never depends on the switch; the variance is the full one or exactly 0.
    EXPECT_EQ(toggled.mean(), on.mean());
    EXPECT_EQ(toggled.variance(), want ? on.variance() : 0.0);
  }
}

TEST(Estimator, UpdateIsAllocationFree) {
  const Fixture f = make_fixture(true);
  EstimatorOptions opt;
  opt.variance = true;
  WindowSettings hist;
  hist.seconds = 0.1;
  hist.probability_weighted = true;
  WindowSettings hmm;
  hmm.mode = WindowMode::kHmm;
  Estimator a(f.gps, f.svm, hist, opt);
  Estimator b(f.gps, f.svm, hmm);
  const Eigen::MatrixXd xs = stream(f, 20);
  Eigen::VectorXd x(2);
  long allocations = 0;
  bool ok = true;
  {
    test::AllocationScope scope;
    for (Eigen::Index t = 0; t < xs.rows(); ++t) {
      x = xs.row(t).transpose();
      ok = a.update(x, t * 8000) && b.update(x) && ok;
    }
    allocations = scope.allocations();
  }
  EXPECT_TRUE(ok);
  EXPECT_EQ(allocations, 0);
}

TEST(Estimator, RejectsBadFramesWithoutChangingState) {
  const Fixture f = make_fixture(false);
  Estimator est(f.gps, f.svm);
  ASSERT_TRUE(est.update(Eigen::Vector2d(0.1, 0.2)));
  const Eigen::VectorXd before = est.mean();
  EXPECT_FALSE(est.update(Eigen::Vector2d(std::nan(""), 0.2)));
  EXPECT_FALSE(est.update(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_EQ(est.mean(), before);
  EXPECT_EQ(est.frames(), 1U);
}

TEST(Estimator, ConstructionValidatesTheModel) {
  const Fixture f = make_fixture(false);
  EXPECT_THROW(Estimator(f.gps, std::nullopt), InvalidArgument);  // 3 GPs, no classifier
  EXPECT_THROW(Estimator({}, f.svm), InvalidArgument);
  SvmModel renamed = f.svm;
  renamed.class_names[1] = "swim";
  try {
    Estimator e(f.gps, renamed);
    ADD_FAILURE();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("'swim' has no activity GP"), std::string::npos) << e.what();
  }
  std::vector<GpModel> two(f.gps.begin(), f.gps.begin() + 2);
  EXPECT_THROW(Estimator(two, f.svm), InvalidArgument);  // 3 classes, 2 GPs
  WindowSettings bad;
  bad.frames = 0;
  EXPECT_THROW(Estimator(f.gps, f.svm, bad), InvalidArgument);
  // A single GP needs no classifier: weight 1 always.
  Estimator single({f.gps[0]}, std::nullopt);
  ASSERT_TRUE(single.update(Eigen::Vector2d(0.3, -0.1)));
  EXPECT_EQ(single.weights()(0), 1.0);
  EXPECT_LT((single.mean() - predict_frame_mean(f.gps[0], Eigen::Vector2d(0.3, -0.1))).cwiseAbs().maxCoeff(),
            1e-15);
}

}  // namespace
}  // namespace imupose
