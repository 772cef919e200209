#include "activity_fold.hpp"

#include "imupose/core/angles.hpp"
#include "imupose/learn/estimator.hpp"
#include "imupose/learn/joint_uncertainty_fit.hpp"
#include "imupose/learn/svm_cross_validation.hpp"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <optional>

#include "eval/method_fits.hpp"

namespace imupose::eval {

using dataset::Dataset;
using dataset::Take;

namespace {

using Clock = std::chrono::steady_clock;

std::size_t at(int i) {
  return static_cast<std::size_t>(i);
}

// Take k of every activity held out; the others train.
struct FoldTakes {
  std::vector<int> test;                // per activity: the held-out take, -1 when it has fewer takes
  std::vector<std::vector<int>> train;  // per activity
  std::vector<int> sequence;            // activities with a held-out take, in activity order
};

FoldTakes split_takes(const Dataset& d, const std::string& actor, int k,
                      const std::vector<std::string>& acts) {
  FoldTakes f;
  f.test.assign(acts.size(), -1);
  f.train.resize(acts.size());
  for (std::size_t a = 0; a < acts.size(); ++a) {
    const auto ids = d.takes_of(actor, acts[a]);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (static_cast<int>(i) == k)
        f.test[a] = ids[i];
      else
        f.train[a].push_back(ids[i]);
    }
    if (f.test[a] >= 0) f.sequence.push_back(static_cast<int>(a));
  }
  return f;
}

// Per activity: its GP (kept for the Estimator) and, on its own held-out take, the GP's prediction and
// the errors of the GP and the baselines (3.2).
struct ActivityGps {
  std::vector<std::optional<GpModel>> gp;
  std::vector<Eigen::MatrixXd> own_pred;  // GP on the activity's held-out take (empty without one)
  std::vector<std::vector<int>> groups;   // the training take of every GP training row
};

ActivityGps fit_activities(const Dataset& d, const FoldTakes& f, const std::vector<int>& cols,
                           const StudyOptions& o, std::vector<ErrorCell>& known) {
  const auto acts = d.activities();
  ActivityGps g;
  g.gp.resize(acts.size());
  g.own_pred.resize(acts.size());
  g.groups.resize(acts.size());
  for (std::size_t a = 0; a < acts.size(); ++a) {
    if (f.train[a].empty()) continue;
    const TrainSet tr = gather_frames(d, f.train[a], cols, o.max_train_frames);
    if (tr.x.rows() < 2) continue;
    const bool has_own = f.test[a] >= 0;
    std::vector<Eigen::MatrixXd> tests;
    if (has_own) tests.push_back(dataset::select_columns(d.takes[at(f.test[a])].x, cols));
    MethodFits fits = fit_methods(acts[a], tr, tests, o, has_own);
    known[a].add_fit(fits.gp_seconds, fits.train_frames);
    g.gp[a] = std::move(fits.gp);
    g.groups[a] = tr.groups;
    if (!has_own) continue;
    const Take& t = d.takes[at(f.test[a])];
    for (int m = 0; m < kMethods; ++m) known[a].add_errors(static_cast<Method>(m), fits.pred[m][0], t.y, d);
    g.own_pred[a] = std::move(fits.pred[kGp][0]);
  }
  return g;
}

// The actor's classifier on the training takes of all activities (at most svm_frames_per_activity
// each), (C, γ) by cross-validation inside the training fold, grouped by take; with Platt probabilities
// for the HMM.
SvmTrainResult fit_classifier(const Dataset& d, const FoldTakes& f, const std::vector<int>& cols,
                              const StudyOptions& o) {
  const auto acts = d.activities();
  std::vector<TrainSet> parts(acts.size());
  Eigen::Index total = 0;
  for (std::size_t a = 0; a < acts.size(); ++a) {
    if (f.train[a].empty()) continue;
    parts[a] = gather_frames(d, f.train[a], cols, o.svm_frames_per_activity);
    total += parts[a].x.rows();
  }
  Eigen::MatrixXd x(total, static_cast<Eigen::Index>(cols.size()));
  Eigen::VectorXi labels(total);
  std::vector<std::string> groups;
  Eigen::Index row = 0;
  for (std::size_t a = 0; a < acts.size(); ++a) {
    const TrainSet& p = parts[a];
    if (p.x.rows() == 0) continue;
    x.middleRows(row, p.x.rows()) = p.x;
    labels.segment(row, p.x.rows()).setConstant(static_cast<int>(a));
    for (int t : p.groups) groups.push_back(std::to_string(t));
    row += p.x.rows();
  }
  SvmTrainOptions so;
  so.c_grid = o.svm_c_grid;
  so.gamma_grid = o.svm_gamma_grid;
  so.folds = o.svm_folds;
  so.threads = 1;  // the study parallelises over folds
  so.probability = true;
  return train_svm(x, labels, acts, so, groups);
}

// The held-out takes back to back: features, true joint angles, true activity, the oracle's pose.
struct Sequence {
  Eigen::MatrixXd x, y, oracle;
  std::vector<int> truth;
  const BodySkeleton* body = nullptr;  ///< the actor's skeleton (of the first take)
};

Sequence combine_takes(const Dataset& d, const FoldTakes& f, const ActivityGps& g,
                       const std::vector<int>& cols) {
  Eigen::Index frames = 0;
  for (int a : f.sequence) frames += d.takes[at(f.test[at(a)])].x.rows();
  const auto dofs = static_cast<Eigen::Index>(d.dof_names.size());
  Sequence s;
  s.body = &d.takes[at(f.test[at(f.sequence.front())])].body;
  s.x.resize(frames, static_cast<Eigen::Index>(cols.size()));
  s.y.resize(frames, dofs);
  s.oracle = Eigen::MatrixXd::Zero(frames, dofs);
  Eigen::Index row = 0;
  for (int a : f.sequence) {
    const Take& t = d.takes[at(f.test[at(a)])];
    const Eigen::Index n = t.x.rows();
    s.x.middleRows(row, n) = dataset::select_columns(t.x, cols);
    s.y.middleRows(row, n) = t.y;
    if (g.own_pred[at(a)].rows() == n) s.oracle.middleRows(row, n) = g.own_pred[at(a)];
    s.truth.insert(s.truth.end(), static_cast<std::size_t>(n), a);
    row += n;
  }
  return s;
}

// The product's model of this fold: the activity GPs, the SVM and the study's window settings. Empty
// when an activity has no GP (the Estimator, like poseserver, needs one GP per classifier class).
std::optional<Model> fold_model(const ActivityGps& g, const SvmTrainResult& svm, const StudyOptions& o) {
  Model m;
  for (const auto& gp : g.gp) {
    if (!gp) return std::nullopt;
    m.activities.push_back(*gp);
  }
  m.classifier = svm.model;
  WindowSettings w;
  w.mode = WindowMode::kHistogram;
  w.frames = o.window;
  w.hmm_stay = o.hmm_stay;
  m.window = w;
  return m;
}

// Frames after each activity switch until the window's class first equals the new activity.
Stats switch_lag(const std::vector<int>& truth, const std::vector<int>& window_class) {
  Stats lag;
  for (std::size_t i = 1; i < truth.size(); ++i) {
    if (truth[i] == truth[i - 1]) continue;
    std::size_t j = i;
    while (j < truth.size() && truth[j] == truth[i] && window_class[j] != truth[i]) ++j;
    lag.add(static_cast<double>(j - i));
  }
  return lag;
}

void score_sequence(const Dataset& d, const Sequence& s, const EstimatorRun& e, ActivityFoldResult& r) {
  for (std::size_t i = 0; i < s.truth.size(); ++i) {
    r.frame.add(s.truth[i], e.frame_class[i]);
    r.window.add(s.truth[i], e.window_class[i]);
    r.hmm.add(s.truth[i], e.hmm_class[i]);
  }
  r.lag_frames = switch_lag(s.truth, e.window_class);
  r.blend.window.add(frame_errors_deg(e.pose_window, s.y));
  r.blend.hmm.add(frame_errors_deg(e.pose_hmm, s.y));
  r.blend.frame_svm.add(frame_errors_deg(e.pose_frame, s.y));
  r.blend.oracle.add(frame_errors_deg(s.oracle, s.y));
  // Positions on the actor's skeleton (every take of one actor has the performer's bone lengths);
  // none for datasets without skeletons (tabular data), no end effectors for skeletons without End Sites.
  if (s.body != nullptr && !s.body->segments.empty()) {
    const PositionErrors pe = frame_position_errors_cm(*s.body, e.pose_window, s.y);
    r.blend.window_joints_cm.add(pe.joints_cm);
    if (pe.end_effectors_cm.allFinite()) r.blend.window_end_effectors_cm.add(pe.end_effectors_cm);
  }
  const auto nch = static_cast<int>(d.chain_names.size());
  const Eigen::MatrixXd ce = chain_errors_deg(e.pose_window, s.y, d.dof_chain, nch);
  for (int c = 0; c < nch; ++c) r.window_chains[at(c)].add(Eigen::VectorXd(ce.col(c)));
}

// The predictive uncertainty of the window blend on the held-out sequence, per uncertainty variant:
// the per-joint factors are fitted on the fold's training takes only (leave-one-take-out among them),
// never on the held-out takes they are scored on.
void score_calibration(const Dataset& d, const Sequence& s, const ActivityGps& g, Model model,
                       ActivityFoldResult& r) {
  const auto& variants = uncertainty_variants();
  r.calibration.assign(variants.size(), CoverageAccumulator(d.chain_names.size()));
  Eigen::VectorXd shared(1);
  for (std::size_t v = 0; v < variants.size(); ++v) {
    const UncertaintyVariant& var = variants[v];
    model.uncertainty.reset();
    if (var.per_joint) model.uncertainty = fit_joint_uncertainty(model.activities, g.groups, var.fit);
    EstimatorOptions eo;
    eo.variance = true;
    eo.joint_variance = var.per_joint;
    eo.joint_blend = var.blend;
    Estimator est(model, eo);
    for (Eigen::Index i = 0; i < s.x.rows(); ++i) {
      if (!est.update(s.x.row(i).transpose()))
        throw InvalidArgument("calibration: the Estimator rejected frame " + std::to_string(i));
      shared(0) = est.variance();
      r.calibration[v].add_frame(est.mean(), s.y.row(i).transpose(),
                                 est.has_joint_variance() ? est.joint_variance() : shared, d.dof_chain,
                                 model.uncertainty ? model.uncertainty->low_confidence_sigma : 0.0);
    }
  }
}

// The plots' sequence, and Fig. 4: the first activity's held-out take, the 3 dofs that move most in it.
SequenceTrace make_trace(const Dataset& d, const std::string& actor, const FoldTakes& f, const ActivityGps& g,
                         const Sequence& s, const EstimatorRun& e) {
  SequenceTrace tr;
  tr.actor = actor;
  tr.truth = s.truth;
  tr.window_weights = e.window_weights;
  tr.hmm_weights = e.hmm_weights;
  tr.frame_class = e.frame_class;
  tr.error_window = frame_errors_deg(e.pose_window, s.y);
  tr.error_oracle = frame_errors_deg(s.oracle, s.y);
  const int first = f.sequence.front();
  const Take& t = d.takes[at(f.test[at(first)])];
  tr.frame_rate = t.frame_rate;
  tr.take = t.name;
  const Eigen::MatrixXd& pred = g.own_pred[at(first)];
  const Eigen::VectorXd range = t.y.colwise().maxCoeff() - t.y.colwise().minCoeff();
  std::vector<int> idx(d.dof_names.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return range(a) > range(b); });
  const int kshow = static_cast<int>(std::min<std::size_t>(3, idx.size()));
  tr.dof_truth_deg.resize(t.y.rows(), kshow);
  tr.dof_pred_deg.resize(t.y.rows(), kshow);
  for (int q = 0; q < kshow; ++q) {
    tr.dof_names.push_back(d.dof_names[at(idx[at(q)])]);
    tr.dof_truth_deg.col(q) = t.y.col(idx[at(q)]) * (180.0 / kPi);
    tr.dof_pred_deg.col(q) = pred.col(idx[at(q)]) * (180.0 / kPi);
  }
  tr.take_error = frame_errors_deg(pred, t.y);
  // Fig. 4 skeletons at a quarter, half and three quarters of the take.
  if (t.body.segments.empty()) return tr;
  const BodyKinematics kin(t.body);
  for (const BodySegment& seg : t.body.segments) tr.segment_parent.push_back(seg.parent);
  for (int q = 1; q <= 3; ++q) {
    const int frame = static_cast<int>(t.y.rows() * q / 4);
    tr.snapshot_frames.push_back(frame);
    for (int which = 0; which < 2; ++which) {
      const BodyPose p = kin.compute(which == 0 ? Eigen::VectorXd(pred.row(frame).transpose())
                                                : Eigen::VectorXd(t.y.row(frame).transpose()));
      Eigen::MatrixXd m(static_cast<Eigen::Index>(p.position.size()), 3);
      for (std::size_t j = 0; j < p.position.size(); ++j)
        m.row(static_cast<Eigen::Index>(j)) = p.position[j].transpose();
      (which == 0 ? tr.snapshot_pred : tr.snapshot_truth).push_back(std::move(m));
    }
  }
  return tr;
}

}  // namespace

ActivityFoldResult run_activity_fold(const Dataset& d, const std::string& actor, int k,
                                     const std::vector<int>& cols, const StudyOptions& o, bool want_trace) {
  const auto acts = d.activities();
  ActivityFoldResult r;
  r.known.assign(acts.size(), ErrorCell(d));
  r.frame = r.window = r.hmm = Confusion(acts.size());
  r.window_chains.assign(d.chain_names.size(), Stats{});
  const FoldTakes f = split_takes(d, actor, k, acts);
  const ActivityGps g = fit_activities(d, f, cols, o, r.known);
  const auto ts = Clock::now();
  const SvmTrainResult svm = fit_classifier(d, f, cols, o);
  r.svm_seconds = std::chrono::duration<double>(Clock::now() - ts).count();
  r.svm_cv_accuracy = svm.report.cv_accuracy;
  const Sequence s = combine_takes(d, f, g, cols);
  const std::optional<Model> model = fold_model(g, svm, o);
  if (s.truth.empty() || !model) return r;
  const EstimatorRun e = run_estimator(*model, s.x);
  score_sequence(d, s, e, r);
  score_calibration(d, s, g, *model, r);
  if (want_trace) r.trace = make_trace(d, actor, f, g, s, e);
  return r;
}

}  // namespace imupose::eval
