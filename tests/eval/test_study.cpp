// The evaluation pipeline on a small synthetic dataset (fast, no data needed) and — label "data" —
// the --quick study on the real recordings.
#include "dataset/dataset.hpp"
#include "eval/activity_weights.hpp"
#include "eval/combined_sequence.hpp"
#include "eval/metrics.hpp"
#include "eval/study.hpp"
#include "eval/study_report.hpp"
#include "report/xml_check.hpp"
#include "support/synthetic_body.hpp"

#include "imupose/learn/gp_training.hpp"
#include "imupose/learn/svm_cross_validation.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

namespace ev = imupose::eval;

namespace {

// Three activities with distinct sensor signatures; Y a smooth function of the sensor phase.
imupose::dataset::Dataset synthetic(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.01);
  imupose::dataset::Dataset d;
  d.name = "synthetic";
  d.feature_names = {"left_wrist.gx", "left_wrist.gy", "left_wrist.gz",
                     "right_shin.gx", "right_shin.gy", "right_shin.gz"};
  for (int j = 0; j < 35; ++j) {
    d.dof_names.push_back("dof" + std::to_string(j));
    d.dof_chain.push_back(j % 5);
  }
  d.chain_names = {"torso", "left_arm", "right_arm", "left_leg", "right_leg"};
  const char* acts[] = {"walk", "wave", "run"};
  for (const char* actor : {"a", "b"}) {
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k < 4; ++k) {
        imupose::dataset::Take t;
        t.actor = actor;
        t.activity = acts[a];
        t.name = std::string(actor) + "_" + acts[a] + "_" + std::to_string(k);
        t.order = k;
        t.frame_rate = 30;
        const int n = 40 + 5 * k;
        t.x.resize(n, 6);
        t.y.resize(n, 35);
        for (int i = 0; i < n; ++i) {
          const double ph = (1.0 + 0.5 * a) * i / 6.0 + 0.3 * k;
          for (int c = 0; c < 6; ++c)
            t.x(i, c) = std::sin(ph + c) * (0.4 + 0.2 * a) + 0.8 * a * (c % 2) + noise(rng);
          for (int j = 0; j < 35; ++j) t.y(i, j) = 0.5 * std::sin(ph + 0.1 * j) + 0.2 * a;
        }
        t.body = imupose::make_body_skeleton(imupose::test_support::make_model(),
                                             imupose::test_support::make_skeleton());
        d.takes.push_back(std::move(t));
      }
    }
  }
  return d;
}

}  // namespace

TEST(ActivityWeights, HistogramIsCausalAndNormalised) {
  const ev::SequenceWeights sw = ev::window_weights({0, 0, 1, 1, 1, 2}, 3, 3);
  const Eigen::MatrixXd& w = sw.weights;
  ASSERT_EQ(w.rows(), 6);
  EXPECT_DOUBLE_EQ(w(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(w(2, 0), 2.0 / 3);
  EXPECT_DOUBLE_EQ(w(2, 1), 1.0 / 3);
  EXPECT_DOUBLE_EQ(w(4, 1), 1.0);
  EXPECT_DOUBLE_EQ(w(5, 2), 1.0 / 3);
  for (int r = 0; r < 6; ++r) EXPECT_NEAR(w.row(r).sum(), 1.0, 1e-12);
  // Frame 3 holds {0, 1, 1}: class 1 by majority. The product's tie rule: in {0, 1} (window 15) frame 1
  // ties 1:1 and goes to the newest frame's class, not to the lowest index.
  EXPECT_EQ(sw.argmax, (std::vector<int>{0, 0, 0, 1, 1, 1}));
  EXPECT_EQ(ev::window_weights({0, 1}, 2, 15).argmax, (std::vector<int>{0, 1}));
  EXPECT_THROW(ev::window_weights({0, 3}, 3, 3), imupose::InvalidArgument);
  Eigen::MatrixXd p(3, 2);
  p << 0.9, 0.1, 0.9, 0.1, 0.1, 0.9;
  const ev::SequenceWeights sh = ev::hmm_weights(p, 0.98);
  const Eigen::MatrixXd& h = sh.weights;
  EXPECT_EQ(sh.argmax, (std::vector<int>{0, 0, 0}));
  EXPECT_GT(h(1, 0), h(0, 0));  // evidence accumulates
  EXPECT_GT(h(2, 0), 0.5);      // one contrary frame does not flip a sticky filter
  for (int r = 0; r < 3; ++r) EXPECT_NEAR(h.row(r).sum(), 1.0, 1e-12);
}

// The combined-sequence experiment runs the product's Estimator: its histogram weights are the Eq. 7
// window of the frame classes (the batch driver window_weights), its poses the weighted GP means, and
// the frame mode the frame class's GP alone.
TEST(CombinedSequence, EstimatorRunIsTheEq7BlendOfTheFoldModel) {
  const imupose::dataset::Dataset d = synthetic(5);
  const auto acts = d.activities();
  imupose::Model model;
  Eigen::MatrixXd sx(0, 6), seq(0, 6);
  Eigen::VectorXi labels(0);
  for (std::size_t a = 0; a < acts.size(); ++a) {
    const auto ids = d.takes_of("a", acts[a]);
    const auto& train = d.takes[static_cast<std::size_t>(ids[0])];
    model.activities.push_back(imupose::train_gp(acts[a], train.x, train.y).model);
    sx.conservativeResize(sx.rows() + train.x.rows(), Eigen::NoChange);
    sx.bottomRows(train.x.rows()) = train.x;
    labels.conservativeResize(labels.size() + train.x.rows());
    labels.tail(train.x.rows()).setConstant(static_cast<int>(a));
    const auto& test = d.takes[static_cast<std::size_t>(ids[1])];
    seq.conservativeResize(seq.rows() + test.x.rows(), Eigen::NoChange);
    seq.bottomRows(test.x.rows()) = test.x;
  }
  imupose::SvmTrainOptions so;
  so.c_grid = {10};
  so.gamma_grid = {1};
  so.probability = true;
  model.classifier = imupose::train_svm(sx, labels, acts, so).model;
  imupose::WindowSettings w;
  w.frames = 15;
  model.window = w;

  const ev::EstimatorRun r = ev::run_estimator(model, seq);
  const auto n = static_cast<int>(acts.size());
  ASSERT_EQ(r.frame_class.size(), static_cast<std::size_t>(seq.rows()));
  const ev::SequenceWeights batch = ev::window_weights(r.frame_class, n, 15);
  EXPECT_TRUE(r.window_weights.isApprox(batch.weights, 1e-12));
  EXPECT_EQ(r.window_class, batch.argmax);
  std::vector<Eigen::MatrixXd> gp_pred;
  for (const auto& gp : model.activities) gp_pred.push_back(imupose::predict_mean(gp, seq));
  for (Eigen::Index i = 0; i < seq.rows(); ++i) {
    Eigen::VectorXd blend = Eigen::VectorXd::Zero(seq.cols() > 0 ? gp_pred[0].cols() : 0);
    for (int a = 0; a < n; ++a)
      blend += batch.weights(i, a) * gp_pred[static_cast<std::size_t>(a)].row(i).transpose();
    EXPECT_LT((r.pose_window.row(i).transpose() - blend).cwiseAbs().maxCoeff(), 1e-9) << "frame " << i;
    const auto& own = gp_pred[static_cast<std::size_t>(r.frame_class[static_cast<std::size_t>(i)])];
    EXPECT_LT((r.pose_frame.row(i) - own.row(i)).cwiseAbs().maxCoeff(), 1e-9) << "frame " << i;
    EXPECT_NEAR(r.hmm_weights.row(i).sum(), 1.0, 1e-9);
  }
  // A switch of activity reaches the window: more than one class wins somewhere in the sequence.
  EXPECT_GT(std::set<int>(r.window_class.begin(), r.window_class.end()).size(), 1u);
}

TEST(Metrics, ConfusionRecallPrecision) {
  ev::Confusion c(2);
  c.add(0, 0);
  c.add(0, 0);
  c.add(0, 1);
  c.add(1, 1);
  EXPECT_DOUBLE_EQ(c.accuracy(), 0.75);
  EXPECT_DOUBLE_EQ(c.recall(0), 2.0 / 3);
  EXPECT_DOUBLE_EQ(c.precision(1), 0.5);
  EXPECT_DOUBLE_EQ(c.row_normalised()(0, 1), 1.0 / 3);
  ev::Stats s;
  s.add(Eigen::Vector3d(1, 2, 3));
  EXPECT_DOUBLE_EQ(s.mean(), 2.0);
  EXPECT_NEAR(s.sd(), std::sqrt(2.0 / 3), 1e-12);
}

TEST(Subsample, EvenAndDeterministic) {
  EXPECT_EQ(imupose::dataset::even_subsample(10, 5), (std::vector<Eigen::Index>{0, 2, 4, 6, 8}));
  EXPECT_EQ(imupose::dataset::even_subsample(3, 5).size(), 3u);
}

namespace {
// The synthetic benchmark with two sensor layouts (2 sites, 1 site); no separate walking dataset.
ev::StudyInputs inputs_of(const imupose::dataset::Dataset& d) {
  ev::StudyInputs in;
  in.benchmark = &d;
  in.walking_activity = "walk";
  in.layouts = {{"left_wrist", "right_shin"}, {"left_wrist"}};
  in.layout_names = {"2", "1"};
  return in;
}
}  // namespace

TEST(Study, SyntheticEndToEnd) {
  const imupose::dataset::Dataset d = synthetic(3);
  const ev::StudyInputs in = inputs_of(d);
  ev::StudyOptions o;
  o.threads = 2;
  o.max_train_frames = 120;
  o.svm_frames_per_activity = 60;
  o.training_sizes = {20, 60};
  o.chronological_train_takes = 3;
  const ev::StudyResult r = ev::run_study(in, o);
  // Known activity: finite, and the GP beats the mean pose on this smooth problem.
  ASSERT_TRUE(r.known_activity && r.classification && r.combined && r.sensors && r.training_size &&
              r.chronological);
  const ev::CellSummary& overall = r.known_activity->overall;
  ASSERT_TRUE(overall.gp && overall.mean_pose);
  EXPECT_TRUE(std::isfinite(overall.gp->mean));
  EXPECT_LT(overall.gp->mean, 0.5 * overall.mean_pose->mean);
  EXPECT_EQ(overall.gp->frames, 2u * (40 + 45 + 50 + 55) * 3);  // every take tested once
  // Confusion rows sum to 1 and the classes separate.
  for (const auto& row : r.classification->frame_svm.row_normalised) {
    double s = 0;
    for (double v : row) s += v;
    EXPECT_NEAR(s, 1.0, 1e-9);
  }
  EXPECT_GT(r.classification->frame_svm.accuracy, 0.8);
  EXPECT_TRUE(std::isfinite(r.combined->overall.error.window.mean));
  // The combined sequences ran through the Estimator: every held-out frame was classified and blended.
  EXPECT_EQ(r.combined->overall.error.window.frames, overall.gp->frames);
  EXPECT_EQ(r.combined->overall.error.hmm.frames, overall.gp->frames);
  // Beside Eq. 8: joint-position errors of the window blend on the takes' skeleton, every frame.
  EXPECT_EQ(r.combined->overall.window_joints_cm.frames, overall.gp->frames);
  EXPECT_GT(r.combined->overall.window_joints_cm.mean, 0.0);
  EXPECT_LT(r.combined->overall.window_joints_cm.mean, 30.0);
  EXPECT_EQ(r.combined->overall.window_end_effectors_cm.frames, 0u);  // the synthetic body has no End Site
  ASSERT_FALSE(r.combined->traces.empty());
  const ev::SequenceTrace& tr = r.combined->traces.front();
  ASSERT_EQ(tr.snapshot_frames.size(), 3u);
  EXPECT_EQ(tr.snapshot_truth[1].rows(), 17);
  EXPECT_EQ(tr.segment_parent.size(), 17u);
  // Without a walking dataset both walking experiments use the benchmark's walk: 2 actors × 2 layouts /
  // sizes.
  EXPECT_EQ(r.sensors->size(), 4u);
  EXPECT_EQ(r.training_size->size(), 4u);
  ASSERT_TRUE(r.chronological->overall.gp);
  EXPECT_TRUE(std::isfinite(r.chronological->overall.gp->mean));
  // The chronological split's decomposition: ARD and leave-one-out within the first takes are numbers.
  EXPECT_TRUE(std::isfinite(r.chronological->gp_ard_mean_of_cells.mean));
  EXPECT_TRUE(std::isfinite(r.chronological->gp_loo_first_takes_mean_of_cells.mean));
  // Sensors: one per-take row per held-out take (4 walk takes of 40..55 frames), frames adding up.
  for (const auto& row : *r.sensors) {
    ASSERT_EQ(row.per_take.size(), 4u);
    std::size_t frames = 0;
    for (const auto& t : row.per_take) frames += t.frames;
    EXPECT_EQ(frames, 40u + 45 + 50 + 55);
    ASSERT_TRUE(row.errors.gp);
    EXPECT_EQ(row.errors.gp->frames, frames);
  }

  // Calibration of the window blend's uncertainty: every variant counted every joint value of every
  // held-out frame; the product's variant is named and its coverages are fractions.
  ASSERT_TRUE(r.calibration);
  ASSERT_EQ(r.calibration->variants.size(), ev::uncertainty_variants().size());
  EXPECT_EQ(r.calibration->variants.front().name, "shared");
  EXPECT_EQ(r.calibration->chosen, ev::kProductUncertaintyVariant);
  for (const auto& v : r.calibration->variants) {
    EXPECT_EQ(v.frames, overall.gp->frames) << v.name;
    EXPECT_EQ(v.overall.values, 35u * overall.gp->frames) << v.name;
    EXPECT_GT(v.overall.within_2sigma, v.overall.within_1sigma) << v.name;
    EXPECT_GT(v.overall.within_1sigma, 0.0) << v.name;
    EXPECT_EQ(v.per_chain.size(), d.chain_names.size()) << v.name;
    EXPECT_EQ(v.observed.size(), ev::reliability_levels().size()) << v.name;
    EXPECT_TRUE(std::isfinite(v.spearman_frames)) << v.name;
  }

  // report.json is the typed result's JSON form: reading it back renders the same report.
  const nlohmann::json j = r;
  const auto back = j.get<ev::StudyResult>();
  EXPECT_EQ(nlohmann::json(back), j);
  EXPECT_EQ(ev::study_markdown(back), ev::study_markdown(r));

  const auto dir = std::filesystem::temp_directory_path() / ("imupose_study_" + std::to_string(::getpid()));
  const auto files = ev::write_study_report(r, dir.string());
  EXPECT_GE(files.size(), 8u);
  EXPECT_NE(std::find_if(files.begin(), files.end(),
                         [](const std::string& f) { return f.find("skeletons.svg") != std::string::npos; }),
            files.end());
  EXPECT_NE(std::find_if(files.begin(), files.end(),
                         [](const std::string& f) { return f.find("calibration.svg") != std::string::npos; }),
            files.end());
  for (const auto& f : files) {
    std::ifstream file(f);
    std::stringstream ss;
    ss << file.rdbuf();
    const std::string text = ss.str();
    EXPECT_FALSE(text.empty()) << f;
    if (f.size() > 4 && f.substr(f.size() - 4) == ".svg") {
      const auto chk = imupose::report::check_xml(text);
      EXPECT_TRUE(chk.ok) << f << ": " << chk.error;
    }
    if (f.size() > 5 && f.substr(f.size() - 5) == ".json") {
      EXPECT_TRUE(nlohmann::json::accept(text)) << f;
    }
    if (f.size() > 3 && f.substr(f.size() - 3) == ".md") {
      EXPECT_NE(text.find("## 3.2 Known activity"), std::string::npos);
      EXPECT_NE(text.find(" walk |"), std::string::npos);
      EXPECT_NE(text.find("joints window [cm]"), std::string::npos);
      EXPECT_NE(text.find("](skeletons.svg)"), std::string::npos);
      EXPECT_NE(text.find("## Predictive uncertainty"), std::string::npos);
      EXPECT_NE(text.find("](calibration.svg)"), std::string::npos);
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(Study, SectionsRunOnlyWhatIsAsked) {
  const imupose::dataset::Dataset d = synthetic(3);
  const ev::StudyInputs in = inputs_of(d);
  ev::StudyOptions o;
  o.threads = 2;
  o.max_train_frames = 60;
  o.chronological_train_takes = 2;
  o.sections = {"sensors", "chronological"};
  const ev::StudyResult r = ev::run_study(in, o);
  EXPECT_FALSE(r.known_activity || r.classification || r.combined);
  EXPECT_FALSE(r.training_size);
  ASSERT_TRUE(r.sensors && r.chronological && r.chronological->overall.gp);
  EXPECT_EQ(r.sensors->size(), 4u);
  EXPECT_TRUE(std::isfinite(r.chronological->overall.gp->mean));
  EXPECT_EQ(r.options.sections, (std::vector<std::string>{"sensors", "chronological"}));
  const nlohmann::json j = r;
  EXPECT_FALSE(j.contains("known_activity"));
  EXPECT_FALSE(j.contains("training_size"));
  const std::string md = ev::study_markdown(r);
  EXPECT_EQ(md.find("## 3.2 Known activity"), std::string::npos);
  EXPECT_NE(md.find("## 3.5.1 Number of sensors"), std::string::npos);
  EXPECT_NE(md.find("## Chronological split"), std::string::npos);
  EXPECT_NE(md.find(" walk |"), std::string::npos);  // chronological rows from its own cells
  // The report says when its noise differs from the reference numbers' (1° white noise).
  ev::StudyResult with_run = r;
  with_run.run = ev::RunInfo{"default", 1, "gravity", 30.0, 60.0, "poseeval", "data"};
  EXPECT_NE(ev::study_markdown(with_run).find("this run used the noise model `default`"), std::string::npos);
  with_run.run->noise = "white:1";
  EXPECT_EQ(ev::study_markdown(with_run).find("this run used the noise model"), std::string::npos);
  o.sections = {"sensor"};
  EXPECT_THROW(ev::run_study(in, o), imupose::InvalidArgument);
}
