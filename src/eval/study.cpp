#include "eval/study.hpp"

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "imupose/learn/baselines.hpp"
#include "imupose/learn/detail/parallel_for.hpp"
#include "imupose/learn/gp_training.hpp"
#include "imupose/learn/svm_cross_validation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <sstream>

#include "eval/activity_weights.hpp"
#include "eval/metrics.hpp"

namespace imupose::eval {

using dataset::Dataset;
using dataset::even_subsample;
using dataset::feature_columns;
using dataset::select_columns;
using dataset::Take;

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

enum Method : int { kGp = 0, kMeanPose, kNearest, kRidge, kMethods };
const char* const kMethodNames[kMethods] = {"gp", "mean_pose", "nn", "ridge"};

json num(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json stats_json(const Stats& s) {
  return json{{"mean", num(s.mean())}, {"sd", num(s.sd())}, {"frames", s.count()}};
}

// Serialised progress output.
class Logger {
 public:
  explicit Logger(std::function<void(const std::string&)> fn) : fn_(std::move(fn)) {}
  void operator()(const std::string& s) {
    if (!fn_) return;
    std::lock_guard<std::mutex> lock(m_);
    fn_(s);
  }

 private:
  std::function<void(const std::string&)> fn_;
  std::mutex m_;
};

struct TrainSet {
  Eigen::MatrixXd x, y;
  std::vector<int> groups;  // take index per row (ridge CV by take)
};

// Stacks the frames of `takes` (feature columns `cols`), then keeps at most `cap` evenly spaced rows.
TrainSet gather(const Dataset& d, const std::vector<int>& takes, const std::vector<int>& cols, int cap) {
  Eigen::Index total = 0;
  for (int t : takes) total += d.takes[static_cast<std::size_t>(t)].x.rows();
  const auto keep = even_subsample(total, cap);
  const Eigen::Index dcols = cols.empty() ? d.takes.at(static_cast<std::size_t>(takes.at(0))).x.cols()
                                          : static_cast<Eigen::Index>(cols.size());
  TrainSet s;
  s.x.resize(static_cast<Eigen::Index>(keep.size()), dcols);
  s.y.resize(static_cast<Eigen::Index>(keep.size()), d.takes[static_cast<std::size_t>(takes[0])].y.cols());
  std::size_t ti = 0;
  Eigen::Index base = 0;
  for (std::size_t k = 0; k < keep.size(); ++k) {
    while (keep[k] >= base + d.takes[static_cast<std::size_t>(takes[ti])].x.rows()) {
      base += d.takes[static_cast<std::size_t>(takes[ti])].x.rows();
      ++ti;
    }
    const Take& t = d.takes[static_cast<std::size_t>(takes[ti])];
    const Eigen::Index r = keep[k] - base;
    const auto row = static_cast<Eigen::Index>(k);
    if (cols.empty()) {
      s.x.row(row) = t.x.row(r);
    } else {
      for (std::size_t c = 0; c < cols.size(); ++c) s.x(row, static_cast<Eigen::Index>(c)) = t.x(r, cols[c]);
    }
    s.y.row(row) = t.y.row(r);
    s.groups.push_back(takes[ti]);
  }
  return s;
}

GpTrainOptions gp_options(const StudyOptions& o) {
  GpTrainOptions g;
  g.kernel = o.ard ? KernelKind::kArd : KernelKind::kIsotropic;
  return g;
}

// Fits one method on `train` and predicts `test_x` (N×d) → N×D.
struct FitOutcome {
  Eigen::MatrixXd pred;
  double seconds = 0;
  GpTrainReport gp_report;
};

// Fits every method on the same training set; predictions for each test matrix in `tests`.
struct MethodPredictions {
  std::vector<std::vector<Eigen::MatrixXd>> pred;  // [method][test]
  double gp_seconds = 0;
  GpTrainReport gp_report;
  Eigen::Index train_frames = 0;
};

MethodPredictions fit_all(const std::string& label, const TrainSet& tr,
                          const std::vector<Eigen::MatrixXd>& tests, const StudyOptions& o, bool baselines,
                          std::size_t gp_tests = std::string::npos) {
  MethodPredictions out;
  out.pred.assign(kMethods, {});
  out.train_frames = tr.x.rows();
  const auto t0 = Clock::now();
  const GpTrainResult gp = train_gp(label, tr.x, tr.y, gp_options(o));
  out.gp_seconds = seconds_since(t0);
  out.gp_report = gp.report;
  for (std::size_t i = 0; i < tests.size(); ++i) out.pred[kGp].push_back(predict_mean(gp.model, tests[i]));
  if (!baselines) return out;
  const std::size_t nb = std::min(tests.size(), gp_tests);
  const MeanPoseModel mp = fit_mean_pose(tr.x, tr.y);
  const NearestNeighborModel nn = fit_nearest_neighbor(tr.x, tr.y);
  const RidgeModel rg = fit_ridge(tr.x, tr.y, {}, tr.groups);
  for (std::size_t i = 0; i < nb; ++i) {
    out.pred[kMeanPose].push_back(predict_mean(mp, tests[i]));
    out.pred[kNearest].push_back(predict_mean(nn, tests[i]));
    out.pred[kRidge].push_back(predict_mean(rg, tests[i]));
  }
  return out;
}

// Accumulated errors of one (actor, activity) cell.
struct Cell {
  Stats method[kMethods];
  std::vector<Stats> chains;
  Stats gp_seconds;
  Stats train_frames;
  Eigen::VectorXd dof_sum;  // sum over test frames of per-dof GP errors × frames (for per-dof means)
  double dof_frames = 0;
  void init(int n_chains, Eigen::Index dofs) {
    chains.assign(static_cast<std::size_t>(n_chains), Stats{});
    dof_sum = Eigen::VectorXd::Zero(dofs);
  }
  void merge(const Cell& o) {
    for (int m = 0; m < kMethods; ++m) method[m].merge(o.method[m]);
    for (std::size_t c = 0; c < chains.size(); ++c) chains[c].merge(o.chains[c]);
    gp_seconds.merge(o.gp_seconds);
    train_frames.merge(o.train_frames);
    dof_sum += o.dof_sum;
    dof_frames += o.dof_frames;
  }
};

json cell_json(const Cell& c, const Dataset& d) {
  json j;
  for (int m = 0; m < kMethods; ++m)
    if (c.method[m].count()) j[kMethodNames[m]] = stats_json(c.method[m]);
  const double mp = c.method[kMeanPose].mean();
  j["gp_over_mean_pose"] = num(c.method[kGp].mean() / mp);
  json ch = json::object();
  for (std::size_t k = 0; k < c.chains.size(); ++k) ch[d.chain_names[k]] = stats_json(c.chains[k]);
  j["gp_chains"] = ch;
  j["gp_fit_seconds"] = num(c.gp_seconds.mean());
  j["train_frames"] = num(c.train_frames.mean());
  return j;
}

void add_errors(Cell& cell, int method, const Eigen::MatrixXd& pred, const Eigen::MatrixXd& truth,
                const Dataset& d) {
  cell.method[method].add(frame_errors_deg(pred, truth));
  if (method != kGp) return;
  const auto nch = static_cast<int>(d.chain_names.size());
  const Eigen::MatrixXd ce = chain_errors_deg(pred, truth, d.dof_chain, nch);
  for (int k = 0; k < nch; ++k) cell.chains[static_cast<std::size_t>(k)].add(Eigen::VectorXd(ce.col(k)));
  cell.dof_sum += dof_errors_deg(pred, truth) * static_cast<double>(pred.rows());
  cell.dof_frames += static_cast<double>(pred.rows());
}

Eigen::MatrixXd take_x(const Take& t, const std::vector<int>& cols) {
  return select_columns(t.x, cols);
}

// ---- 3.2-3.4: one fold per (actor, held-out take index) --------------------------------------

struct SequenceTrace {  // for the plots of one combined sequence and one take
  std::vector<std::string> activities;
  std::vector<int> truth;
  Eigen::MatrixXd window_weights, hmm_weights;  // frames × N
  std::vector<int> frame_class;
  Eigen::VectorXd error_window, error_oracle;
  double frame_rate = 30;
  // Fig. 4: one take, a few dofs
  std::string take_name;
  std::vector<std::string> dof_names;
  Eigen::MatrixXd dof_truth, dof_pred;  // frames × k, degrees
  Eigen::VectorXd take_error;
};

struct FoldResult {
  std::vector<Cell> known;  // per activity
  Confusion frame{0}, window{0}, hmm{0};
  Stats comb_window, comb_hmm, comb_frame, comb_oracle;
  std::vector<Stats> comb_window_chain;
  double svm_cv_accuracy = kNan;
  double svm_seconds = 0;
  double svm_c = kNan, svm_gamma = kNan;
  Eigen::Index svm_sv = 0;
  bool has_trace = false;
  SequenceTrace trace;
  int transitions = 0;
  Stats lag_frames;  // frames after each activity switch until the window argmax is right
};

FoldResult run_fold(const Dataset& d, const std::string& actor, int k, const std::vector<std::string>& acts,
                    const std::vector<int>& cols, const StudyOptions& o, bool want_trace) {
  const auto n_act = static_cast<int>(acts.size());
  const auto nch = static_cast<int>(d.chain_names.size());
  const Eigen::Index dofs = static_cast<Eigen::Index>(d.dof_names.size());
  FoldResult r;
  r.known.resize(acts.size());
  for (auto& c : r.known) c.init(nch, dofs);
  r.frame = r.window = r.hmm = Confusion(acts.size());
  r.comb_window_chain.assign(static_cast<std::size_t>(nch), Stats{});

  // Held-out take of every activity (fold k) and the training takes.
  std::vector<int> test_take(acts.size(), -1);
  std::vector<std::vector<int>> train_takes(acts.size());
  for (int a = 0; a < n_act; ++a) {
    const auto ids = d.takes_of(actor, acts[static_cast<std::size_t>(a)]);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (static_cast<int>(i) == k) {
        test_take[static_cast<std::size_t>(a)] = ids[i];
      } else {
        train_takes[static_cast<std::size_t>(a)].push_back(ids[i]);
      }
    }
  }
  // The combined sequence: the held-out takes of all activities back to back, in activity order.
  std::vector<Eigen::MatrixXd> test_x;
  std::vector<int> seq_acts;
  for (int a = 0; a < n_act; ++a) {
    if (test_take[static_cast<std::size_t>(a)] < 0) continue;
    test_x.push_back(take_x(d.takes[static_cast<std::size_t>(test_take[static_cast<std::size_t>(a)])], cols));
    seq_acts.push_back(a);
  }
  // gp_pred[a][s]: GP of activity a on sequence part s
  std::vector<std::vector<Eigen::MatrixXd>> gp_pred(acts.size());
  for (int a = 0; a < n_act; ++a) {
    const auto& tr_ids = train_takes[static_cast<std::size_t>(a)];
    if (tr_ids.empty()) continue;
    const TrainSet tr = gather(d, tr_ids, cols, o.max_train_frames);
    if (tr.x.rows() < 2) continue;
    // Baselines only on this activity's own test take (part index of a in seq_acts).
    const auto pos = std::find(seq_acts.begin(), seq_acts.end(), a) - seq_acts.begin();
    std::vector<Eigen::MatrixXd> tests = test_x;
    std::size_t own = static_cast<std::size_t>(pos);
    const bool has_own = own < seq_acts.size();
    if (has_own) std::swap(tests[0], tests[own]);  // own test first: baselines predict only tests[0]
    MethodPredictions mp = fit_all(acts[static_cast<std::size_t>(a)], tr, tests, o, has_own, has_own ? 1 : 0);
    if (has_own) std::swap(mp.pred[kGp][0], mp.pred[kGp][own]);
    gp_pred[static_cast<std::size_t>(a)] = std::move(mp.pred[kGp]);
    Cell& cell = r.known[static_cast<std::size_t>(a)];
    cell.gp_seconds.add(mp.gp_seconds);
    cell.train_frames.add(static_cast<double>(mp.train_frames));
    if (has_own) {
      const Take& t = d.takes[static_cast<std::size_t>(test_take[static_cast<std::size_t>(a)])];
      add_errors(cell, kGp, gp_pred[static_cast<std::size_t>(a)][own], t.y, d);
      for (int m = kMeanPose; m < kMethods; ++m) add_errors(cell, m, mp.pred[m][0], t.y, d);
    }
  }

  // SVM on the training takes of all activities (capped per activity), (C, γ) by grouped CV inside.
  std::vector<int> svm_rows_take;
  Eigen::MatrixXd sx;
  Eigen::VectorXi sl;
  {
    std::vector<TrainSet> parts(acts.size());
    Eigen::Index total = 0;
    for (int a = 0; a < n_act; ++a) {
      if (train_takes[static_cast<std::size_t>(a)].empty()) continue;
      parts[static_cast<std::size_t>(a)] =
          gather(d, train_takes[static_cast<std::size_t>(a)], cols, o.svm_frames_per_activity);
      total += parts[static_cast<std::size_t>(a)].x.rows();
    }
    sx.resize(total, static_cast<Eigen::Index>(cols.size()));
    sl.resize(total);
    Eigen::Index row = 0;
    for (int a = 0; a < n_act; ++a) {
      const auto& p = parts[static_cast<std::size_t>(a)];
      if (p.x.rows() == 0) continue;
      sx.middleRows(row, p.x.rows()) = p.x;
      sl.segment(row, p.x.rows()).setConstant(a);
      svm_rows_take.insert(svm_rows_take.end(), p.groups.begin(), p.groups.end());
      row += p.x.rows();
    }
  }
  SvmTrainOptions so;
  so.c_grid = o.svm_c_grid;
  so.gamma_grid = o.svm_gamma_grid;
  so.folds = o.svm_folds;
  so.threads = 1;  // the study parallelises over folds
  so.probability = true;
  std::vector<std::string> groups;
  for (int t : svm_rows_take) groups.push_back(std::to_string(t));
  const auto ts = Clock::now();
  const SvmTrainResult svm = train_svm(sx, sl, acts, so, groups);
  r.svm_seconds = seconds_since(ts);
  r.svm_cv_accuracy = svm.report.cv_accuracy;
  r.svm_c = svm.report.chosen_c;
  r.svm_gamma = svm.report.chosen_gamma;
  r.svm_sv = svm.report.support_vectors_union;

  // Classify the combined sequence frame by frame, then the window and the HMM weights.
  Eigen::Index frames = 0;
  for (const auto& m : test_x) frames += m.rows();
  if (frames == 0) return r;
  Eigen::MatrixXd seq(frames, static_cast<Eigen::Index>(cols.size()));
  Eigen::MatrixXd seq_truth_y(frames, dofs);
  std::vector<int> truth;
  {
    Eigen::Index row = 0;
    for (std::size_t s = 0; s < test_x.size(); ++s) {
      seq.middleRows(row, test_x[s].rows()) = test_x[s];
      const Take& t = d.takes[static_cast<std::size_t>(test_take[static_cast<std::size_t>(seq_acts[s])])];
      seq_truth_y.middleRows(row, t.y.rows()) = t.y;
      truth.insert(truth.end(), static_cast<std::size_t>(t.y.rows()), seq_acts[s]);
      row += test_x[s].rows();
    }
  }
  SvmWorkspace ws = svm.model.workspace();
  Eigen::MatrixXd prob(frames, n_act);
  std::vector<int> frame_class(static_cast<std::size_t>(frames));
  Eigen::VectorXd dec(n_act), p(n_act);
  for (Eigen::Index i = 0; i < frames; ++i) {
    svm.model.decision_values(seq.row(i).transpose(), ws, dec);
    frame_class[static_cast<std::size_t>(i)] = static_cast<int>(SvmModel::argmax(dec));
    svm.model.probabilities(dec, p);
    prob.row(i) = p.transpose();
  }
  const SequenceWeights sw_win = window_weights(frame_class, n_act, o.window);
  const SequenceWeights sw_hmm = hmm_weights(prob, o.hmm_stay);
  const Eigen::MatrixXd& w_win = sw_win.weights;
  const Eigen::MatrixXd& w_hmm = sw_hmm.weights;
  // Blended poses (Eq. 7): Σ_n w_n · GP_n(x); the oracle uses the true activity's GP.
  Eigen::MatrixXd pose_win = Eigen::MatrixXd::Zero(frames, dofs), pose_hmm = pose_win, pose_frame = pose_win,
                  pose_oracle = pose_win;
  {
    Eigen::Index row = 0;
    for (std::size_t s = 0; s < test_x.size(); ++s) {
      const Eigen::Index n = test_x[s].rows();
      for (int a = 0; a < n_act; ++a) {
        const auto& gp = gp_pred[static_cast<std::size_t>(a)];
        if (gp.empty()) continue;
        const Eigen::MatrixXd& g = gp[s];
        for (Eigen::Index i = 0; i < n; ++i) {
          const Eigen::Index fr = row + i;
          if (w_win(fr, a) > 0) pose_win.row(fr) += w_win(fr, a) * g.row(i);
          if (w_hmm(fr, a) > 0) pose_hmm.row(fr) += w_hmm(fr, a) * g.row(i);
          if (frame_class[static_cast<std::size_t>(fr)] == a) pose_frame.row(fr) = g.row(i);
          if (seq_acts[s] == a) pose_oracle.row(fr) = g.row(i);
        }
      }
      row += n;
    }
  }
  // Window and HMM classes as the Estimator reports them (ActivityWindow / HmmFilter argmax).
  const std::vector<int>& win_class = sw_win.argmax;
  const std::vector<int>& hmm_class = sw_hmm.argmax;
  for (Eigen::Index i = 0; i < frames; ++i) {
    r.frame.add(truth[static_cast<std::size_t>(i)], frame_class[static_cast<std::size_t>(i)]);
    r.window.add(truth[static_cast<std::size_t>(i)], win_class[static_cast<std::size_t>(i)]);
    r.hmm.add(truth[static_cast<std::size_t>(i)], hmm_class[static_cast<std::size_t>(i)]);
  }
  // Lag after each switch: frames until the window argmax first equals the new activity.
  for (Eigen::Index i = 1; i < frames; ++i) {
    if (truth[static_cast<std::size_t>(i)] == truth[static_cast<std::size_t>(i - 1)]) continue;
    ++r.transitions;
    Eigen::Index j = i;
    while (j < frames && truth[static_cast<std::size_t>(j)] == truth[static_cast<std::size_t>(i)] &&
           win_class[static_cast<std::size_t>(j)] != truth[static_cast<std::size_t>(i)])
      ++j;
    r.lag_frames.add(static_cast<double>(j - i));
  }
  const Eigen::VectorXd e_win = frame_errors_deg(pose_win, seq_truth_y);
  const Eigen::VectorXd e_oracle = frame_errors_deg(pose_oracle, seq_truth_y);
  r.comb_window.add(e_win);
  r.comb_hmm.add(frame_errors_deg(pose_hmm, seq_truth_y));
  r.comb_frame.add(frame_errors_deg(pose_frame, seq_truth_y));
  r.comb_oracle.add(e_oracle);
  const Eigen::MatrixXd ce = chain_errors_deg(pose_win, seq_truth_y, d.dof_chain, nch);
  for (int c = 0; c < nch; ++c)
    r.comb_window_chain[static_cast<std::size_t>(c)].add(Eigen::VectorXd(ce.col(c)));

  if (want_trace) {
    r.has_trace = true;
    SequenceTrace& tr = r.trace;
    tr.activities = acts;
    tr.truth = truth;
    tr.window_weights = w_win;
    tr.hmm_weights = w_hmm;
    tr.frame_class = frame_class;
    tr.error_window = e_win;
    tr.error_oracle = e_oracle;
    tr.frame_rate =
        d.takes[static_cast<std::size_t>(test_take[static_cast<std::size_t>(seq_acts[0])])].frame_rate;
    // Fig. 4: the first activity's held-out take, the 3 dofs that move most in it.
    const Take& t = d.takes[static_cast<std::size_t>(test_take[static_cast<std::size_t>(seq_acts[0])])];
    tr.take_name = t.name;
    const Eigen::MatrixXd& pred = gp_pred[static_cast<std::size_t>(seq_acts[0])][0];
    Eigen::VectorXd range = t.y.colwise().maxCoeff() - t.y.colwise().minCoeff();
    std::vector<int> idx(static_cast<std::size_t>(dofs));
    std::iota(idx.begin(), idx.end(), 0);
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return range(a) > range(b); });
    const int kshow = static_cast<int>(std::min<Eigen::Index>(3, dofs));
    tr.dof_truth.resize(t.y.rows(), kshow);
    tr.dof_pred.resize(t.y.rows(), kshow);
    for (int q = 0; q < kshow; ++q) {
      tr.dof_names.push_back(d.dof_names[static_cast<std::size_t>(idx[static_cast<std::size_t>(q)])]);
      tr.dof_truth.col(q) = t.y.col(idx[static_cast<std::size_t>(q)]) * (180.0 / kPi);
      tr.dof_pred.col(q) = pred.col(idx[static_cast<std::size_t>(q)]) * (180.0 / kPi);
    }
    tr.take_error = frame_errors_deg(pred, t.y);
  }
  return r;
}

json confusion_json(const Confusion& c, const std::vector<std::string>& names) {
  json j;
  j["accuracy"] = num(c.accuracy());
  json rec = json::object(), prec = json::object();
  for (std::size_t k = 0; k < names.size(); ++k) {
    rec[names[k]] = num(c.recall(k));
    prec[names[k]] = num(c.precision(k));
  }
  j["recall"] = rec;
  j["precision"] = prec;
  json counts = json::array(), norm = json::array();
  const Eigen::MatrixXd rn = c.row_normalised();
  for (Eigen::Index r = 0; r < c.counts().rows(); ++r) {
    json row = json::array(), nrow = json::array();
    for (Eigen::Index col = 0; col < c.counts().cols(); ++col) {
      row.push_back(c.counts()(r, col));
      nrow.push_back(rn(r, col));
    }
    counts.push_back(row);
    norm.push_back(nrow);
  }
  j["counts"] = counts;
  j["row_normalised"] = norm;
  return j;
}

json matrix_json(const Eigen::MatrixXd& m) {
  json a = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(num(m(r, c)));
    a.push_back(row);
  }
  return a;
}

json vector_json(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(num(v(i)));
  return a;
}

int folds_for(const Dataset& d, const std::string& actor, const std::vector<std::string>& acts) {
  std::size_t n = 0;
  for (const auto& a : acts) n = std::max(n, d.takes_of(actor, a).size());
  return static_cast<int>(n);
}

// ---- per-activity LOO for one activity (sensor count, training size) ---------------------------

struct SimpleTask {
  const Dataset* d = nullptr;
  std::string actor, activity;
  int fold = 0;
  std::vector<int> cols;
  int cap = 0;
  std::string key;  // grouping key for aggregation
};

struct SimpleResult {
  Cell cell;
  double gp_seconds = 0;
  Eigen::Index frames = 0;
  std::string take;  // the held-out take
};

SimpleResult run_simple(const SimpleTask& t, const StudyOptions& o, bool baselines) {
  SimpleResult r;
  r.cell.init(static_cast<int>(t.d->chain_names.size()), static_cast<Eigen::Index>(t.d->dof_names.size()));
  const auto ids = t.d->takes_of(t.actor, t.activity);
  std::vector<int> train;
  for (std::size_t i = 0; i < ids.size(); ++i)
    if (static_cast<int>(i) != t.fold) train.push_back(ids[i]);
  const Take& test = t.d->takes[static_cast<std::size_t>(ids[static_cast<std::size_t>(t.fold)])];
  r.take = test.name;
  const TrainSet tr = gather(*t.d, train, t.cols, t.cap);
  const MethodPredictions mp = fit_all(t.activity, tr, {take_x(test, t.cols)}, o, baselines);
  for (int m = 0; m < kMethods; ++m)
    if (!mp.pred[m].empty()) add_errors(r.cell, m, mp.pred[m][0], test.y, *t.d);
  r.cell.gp_seconds.add(mp.gp_seconds);
  r.cell.train_frames.add(static_cast<double>(mp.train_frames));
  r.gp_seconds = mp.gp_seconds;
  r.frames = mp.train_frames;
  return r;
}

}  // namespace

json run_study(const StudyInputs& in, const StudyOptions& options) {
  if (in.benchmark == nullptr || in.benchmark->takes.empty())
    throw InvalidArgument("run_study: the benchmark dataset is empty");
  StudyOptions o = options;
  if (o.quick && o.max_folds == 0) o.max_folds = 3;
  for (const auto& name : o.sections)
    if (std::find(kSectionNames.begin(), kSectionNames.end(), name) == kSectionNames.end())
      throw InvalidArgument("run_study: unknown section '" + name +
                            "' (activity, sensors, training-size, chronological)");
  auto wants = [&](const char* name) {
    return o.sections.empty() || std::find(o.sections.begin(), o.sections.end(), name) != o.sections.end();
  };
  Logger log(o.log);
  const auto t_all = Clock::now();
  const Dataset& bd = *in.benchmark;
  json out;
  out["options"] = {{"quick", o.quick},
                    {"max_train_frames", o.max_train_frames},
                    {"svm_frames_per_activity", o.svm_frames_per_activity},
                    {"svm_c_grid", o.svm_c_grid},
                    {"svm_gamma_grid", o.svm_gamma_grid},
                    {"svm_folds", o.svm_folds},
                    {"sections", o.sections.empty() ? kSectionNames : o.sections},
                    {"window", o.window},
                    {"kernel", o.ard ? "ard" : "isotropic"},
                    {"hmm_stay", o.hmm_stay},
                    {"chronological_train_takes", o.chronological_train_takes},
                    {"threads", detail::resolve_threads(o.threads)}};
  out["dataset"] = {{"benchmark", bd.name},
                    {"features", bd.feature_names},
                    {"dofs", bd.dof_names},
                    {"chains", bd.chain_names},
                    {"takes", bd.takes.size()}};
  std::vector<std::string> actors = bd.actors();
  if (o.quick && actors.size() > 1) actors.resize(1);
  const std::vector<std::string> acts = bd.activities();
  const std::vector<int> all_cols =
      in.layouts.empty() ? std::vector<int>{} : feature_columns(bd, in.layouts[0]);

  const auto nch = static_cast<int>(bd.chain_names.size());
  const auto dofs = static_cast<Eigen::Index>(bd.dof_names.size());

  // ---- 3.2-3.4 ----
  if (wants("activity")) {
    struct FoldKey {
      std::size_t actor;
      int k;
    };
    std::vector<FoldKey> folds;
    for (std::size_t a = 0; a < actors.size(); ++a) {
      int nf = folds_for(bd, actors[a], acts);
      if (o.max_folds > 0) nf = std::min(nf, o.max_folds);
      for (int k = 0; k < nf; ++k) folds.push_back({a, k});
    }
    log("known activity / classification / combined: " + std::to_string(folds.size()) + " folds × " +
        std::to_string(acts.size()) +
        " activities (GP + mean pose + 1-NN + ridge per activity, SVM per fold)");
    std::vector<FoldResult> fold_results(folds.size());
    std::size_t done = 0;
    std::mutex done_m;
    const auto t_folds = Clock::now();
    detail::parallel_for(folds.size(), o.threads, [&](std::size_t i) {
      const auto& f = folds[i];
      fold_results[i] = run_fold(bd, actors[f.actor], f.k, acts, all_cols, o, f.k == 0);
      std::lock_guard<std::mutex> lock(done_m);
      ++done;
      std::ostringstream s;
      s << "  fold " << done << "/" << folds.size() << " (" << actors[f.actor] << ", take " << f.k + 1 << ") "
        << "SVM cv " << fold_results[i].svm_cv_accuracy << ", " << seconds_since(t_folds) << " s";
      log(s.str());
    });
    const double folds_seconds = seconds_since(t_folds);

    // Aggregate known activity.
    std::map<std::string, std::vector<Cell>> per_actor;
    for (const auto& a : actors) {
      per_actor[a].resize(acts.size());
      for (auto& c : per_actor[a]) c.init(nch, dofs);
    }
    std::vector<Cell> per_activity(acts.size());
    for (auto& c : per_activity) c.init(nch, dofs);
    Cell overall;
    overall.init(nch, dofs);
    std::map<std::string, Confusion> conf_frame, conf_win, conf_hmm;
    std::map<std::string, Stats> cw, ch, cf, co, lag;
    std::map<std::string, std::vector<Stats>> cw_chain;
    std::map<std::string, Stats> svm_cv, svm_sec;
    Confusion all_frame(acts.size()), all_win(acts.size()), all_hmm(acts.size());
    Stats all_cw, all_ch, all_cf, all_co;
    for (std::size_t i = 0; i < folds.size(); ++i) {
      const std::string& a = actors[folds[i].actor];
      const FoldResult& r = fold_results[i];
      for (std::size_t n = 0; n < acts.size(); ++n) {
        per_actor[a][n].merge(r.known[n]);
        per_activity[n].merge(r.known[n]);
        overall.merge(r.known[n]);
      }
      if (!conf_frame.count(a)) {
        conf_frame.emplace(a, Confusion(acts.size()));
        conf_win.emplace(a, Confusion(acts.size()));
        conf_hmm.emplace(a, Confusion(acts.size()));
        cw_chain[a].assign(static_cast<std::size_t>(nch), Stats{});
      }
      conf_frame.at(a).merge(r.frame);
      conf_win.at(a).merge(r.window);
      conf_hmm.at(a).merge(r.hmm);
      all_frame.merge(r.frame);
      all_win.merge(r.window);
      all_hmm.merge(r.hmm);
      cw[a].merge(r.comb_window);
      ch[a].merge(r.comb_hmm);
      cf[a].merge(r.comb_frame);
      co[a].merge(r.comb_oracle);
      lag[a].merge(r.lag_frames);
      all_cw.merge(r.comb_window);
      all_ch.merge(r.comb_hmm);
      all_cf.merge(r.comb_frame);
      all_co.merge(r.comb_oracle);
      for (int c = 0; c < nch; ++c)
        cw_chain[a][static_cast<std::size_t>(c)].merge(r.comb_window_chain[static_cast<std::size_t>(c)]);
      svm_cv[a].add(r.svm_cv_accuracy);
      svm_sec[a].add(r.svm_seconds);
    }
    json known;
    known["activities"] = acts;
    known["actors"] = actors;
    for (const auto& a : actors)
      for (std::size_t n = 0; n < acts.size(); ++n)
        known["cells"][a][acts[n]] = cell_json(per_actor[a][n], bd);
    for (std::size_t n = 0; n < acts.size(); ++n)
      known["per_activity"][acts[n]] = cell_json(per_activity[n], bd);
    known["overall"] = cell_json(overall, bd);
    // Mean of the per-(actor, activity) means: the paper's "mean over activities and actors".
    {
      Stats cellmeans[kMethods];
      Stats ratio;
      int gp_best = 0, cells = 0;
      for (const auto& a : actors)
        for (std::size_t n = 0; n < acts.size(); ++n) {
          const Cell& c = per_actor[a][n];
          if (!c.method[kGp].count()) continue;
          ++cells;
          bool best = true;
          for (int m = 0; m < kMethods; ++m) {
            cellmeans[m].add(c.method[m].mean());
            if (m != kGp && !(c.method[kGp].mean() < c.method[m].mean())) best = false;
          }
          ratio.add(c.method[kGp].mean() / c.method[kMeanPose].mean());
          gp_best += best ? 1 : 0;
        }
      json cm;
      for (int m = 0; m < kMethods; ++m) cm[kMethodNames[m]] = stats_json(cellmeans[m]);
      known["mean_of_cells"] = cm;
      known["gp_over_mean_pose_mean"] = num(ratio.mean());
      known["cells_gp_best"] = gp_best;
      known["cells"]["count"] = cells;
    }
    Eigen::VectorXd dof_mean = overall.dof_frames > 0 ? Eigen::VectorXd(overall.dof_sum / overall.dof_frames)
                                                      : Eigen::VectorXd::Constant(dofs, kNan);
    json dof_json = json::object();
    for (Eigen::Index j = 0; j < dofs; ++j)
      dof_json[bd.dof_names[static_cast<std::size_t>(j)]] = num(dof_mean(j));
    known["gp_per_dof"] = dof_json;
    out["known_activity"] = known;

    json cls;
    cls["activities"] = acts;
    cls["frame_svm"] = confusion_json(all_frame, acts);
    cls["window"] = confusion_json(all_win, acts);
    cls["hmm"] = confusion_json(all_hmm, acts);
    for (const auto& a : actors) {
      cls["per_actor"][a]["frame_svm"] = confusion_json(conf_frame.at(a), acts);
      cls["per_actor"][a]["svm_cv_accuracy"] = num(svm_cv[a].mean());
      cls["per_actor"][a]["svm_train_seconds"] = num(svm_sec[a].mean());
    }
    out["classification"] = cls;

    json comb;
    for (const auto& a : actors) {
      json j;
      j["frames_correct"] = {{"frame_svm", num(conf_frame.at(a).accuracy())},
                             {"window", num(conf_win.at(a).accuracy())},
                             {"hmm", num(conf_hmm.at(a).accuracy())}};
      j["error"] = {{"window", stats_json(cw[a])},
                    {"hmm", stats_json(ch[a])},
                    {"frame_svm", stats_json(cf[a])},
                    {"oracle", stats_json(co[a])}};
      json chj = json::object();
      for (int c = 0; c < nch; ++c)
        chj[bd.chain_names[static_cast<std::size_t>(c)]] =
            stats_json(cw_chain[a][static_cast<std::size_t>(c)]);
      j["window_chains"] = chj;
      j["window_lag_frames"] = stats_json(lag[a]);
      comb["per_actor"][a] = j;
    }
    comb["overall"] = {{"frames_correct",
                        {{"frame_svm", num(all_frame.accuracy())},
                         {"window", num(all_win.accuracy())},
                         {"hmm", num(all_hmm.accuracy())}}},
                       {"error",
                        {{"window", stats_json(all_cw)},
                         {"hmm", stats_json(all_ch)},
                         {"frame_svm", stats_json(all_cf)},
                         {"oracle", stats_json(all_co)}}}};
    for (std::size_t i = 0; i < folds.size(); ++i) {
      if (!fold_results[i].has_trace) continue;
      const SequenceTrace& t = fold_results[i].trace;
      json tj;
      tj["actor"] = actors[folds[i].actor];
      tj["frame_rate"] = t.frame_rate;
      tj["truth"] = t.truth;
      tj["frame_class"] = t.frame_class;
      tj["window_weights"] = matrix_json(t.window_weights);
      tj["hmm_weights"] = matrix_json(t.hmm_weights);
      tj["error_window"] = vector_json(t.error_window);
      tj["error_oracle"] = vector_json(t.error_oracle);
      tj["take"] = t.take_name;
      tj["dof_names"] = t.dof_names;
      tj["dof_truth_deg"] = matrix_json(t.dof_truth);
      tj["dof_pred_deg"] = matrix_json(t.dof_pred);
      tj["take_error"] = vector_json(t.take_error);
      comb["traces"].push_back(tj);
    }
    out["combined"] = comb;
    out["timing"]["folds_seconds"] = folds_seconds;
    log("  3.2-3.4 done in " + std::to_string(folds_seconds) + " s");
  }

  // ---- 3.5 sensors: walking with 4/3/2 sensors -------------------------------------------------
  if (wants("sensors")) {
    const auto t0 = Clock::now();
    std::vector<SimpleTask> tasks;
    auto add_dataset = [&](const Dataset& d, const std::string& tag, const std::vector<std::string>& who,
                           const std::string& activity) {
      for (const auto& actor : who) {
        int nf = static_cast<int>(d.takes_of(actor, activity).size());
        if (nf < 2) continue;
        if (o.max_folds > 0) nf = std::min(nf, o.max_folds);
        for (std::size_t l = 0; l < in.layouts.size(); ++l)
          for (int k = 0; k < nf; ++k)
            tasks.push_back({&d, actor, activity, k, feature_columns(d, in.layouts[l]), o.max_train_frames,
                             tag + "|" + actor + "|" + in.layout_names[l]});
      }
    };
    if (in.walking != nullptr) {
      std::vector<std::string> subj = in.walking->actors();
      if (o.quick && subj.size() > 1) subj.resize(1);
      add_dataset(*in.walking, in.walking->name, subj, in.walking->activities().at(0));
    }
    if (std::find(acts.begin(), acts.end(), in.walking_activity) != acts.end())
      add_dataset(bd, bd.name, actors, in.walking_activity);
    log("sensors (3.5): " + std::to_string(tasks.size()) + " GP fits");
    std::vector<SimpleResult> res(tasks.size());
    detail::parallel_for(tasks.size(), o.threads,
                         [&](std::size_t i) { res[i] = run_simple(tasks[i], o, true); });
    std::map<std::string, Cell> agg;
    std::map<std::string, json> per_take;  // key -> [{take, frames, gp, ridge}]: which takes are hard
    std::vector<std::string> order;
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      if (!agg.count(tasks[i].key)) {
        agg[tasks[i].key].init(static_cast<int>(tasks[i].d->chain_names.size()),
                               static_cast<Eigen::Index>(tasks[i].d->dof_names.size()));
        order.push_back(tasks[i].key);
        per_take[tasks[i].key] = json::array();
      }
      agg[tasks[i].key].merge(res[i].cell);
      const Cell& c = res[i].cell;
      per_take[tasks[i].key].push_back({{"take", res[i].take},
                                        {"frames", c.method[kGp].count()},
                                        {"gp", num(c.method[kGp].mean())},
                                        {"ridge", num(c.method[kRidge].mean())}});
    }
    json sj = json::array();
    for (const auto& key : order) {
      const auto p1 = key.find('|'), p2 = key.rfind('|');
      const std::string ds = key.substr(0, p1);
      const Dataset& d = ds == bd.name ? bd : *in.walking;
      json j = cell_json(agg[key], d);
      j["dataset"] = ds;
      j["actor"] = key.substr(p1 + 1, p2 - p1 - 1);
      j["sensors"] = key.substr(p2 + 1);
      j["per_take"] = per_take[key];
      sj.push_back(j);
    }
    out["sensors"] = sj;
    out["timing"]["sensors_seconds"] = seconds_since(t0);
  }

  // ---- 3.5 training size ------------------------------------------------------------------------
  if (wants("training-size")) {
    const auto t0 = Clock::now();
    std::vector<SimpleTask> tasks;
    std::vector<int> sizes = o.training_sizes;
    if (o.quick) sizes = {25, 100, 400};
    const Dataset* d = in.walking != nullptr ? in.walking : &bd;
    const std::string activity = in.walking != nullptr ? d->activities().at(0) : in.walking_activity;
    std::vector<std::string> subj = d->actors();
    if (o.quick && subj.size() > 1) subj.resize(1);
    const std::vector<int> cols = feature_columns(*d, in.layouts.at(0));
    for (const auto& actor : subj) {
      int nf = static_cast<int>(d->takes_of(actor, activity).size());
      if (nf < 2) continue;
      nf = std::min(nf, o.quick ? 2 : (o.max_folds > 0 ? o.max_folds : nf));
      for (int m : sizes)
        for (int k = 0; k < nf; ++k)
          tasks.push_back({d, actor, activity, k, cols, m, actor + "|" + std::to_string(m)});
    }
    log("training size (3.5): " + std::to_string(tasks.size()) + " GP fits");
    std::vector<SimpleResult> res(tasks.size());
    detail::parallel_for(tasks.size(), o.threads,
                         [&](std::size_t i) { res[i] = run_simple(tasks[i], o, false); });
    std::map<std::string, Cell> agg;
    std::vector<std::string> order;
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      if (!agg.count(tasks[i].key)) {
        agg[tasks[i].key].init(static_cast<int>(d->chain_names.size()),
                               static_cast<Eigen::Index>(d->dof_names.size()));
        order.push_back(tasks[i].key);
      }
      agg[tasks[i].key].merge(res[i].cell);
    }
    json tj = json::array();
    for (const auto& key : order) {
      const auto p = key.find('|');
      const Cell& c = agg[key];
      tj.push_back({{"dataset", d->name},
                    {"actor", key.substr(0, p)},
                    {"requested_frames", std::stoi(key.substr(p + 1))},
                    {"train_frames", num(c.train_frames.mean())},
                    {"gp", stats_json(c.method[kGp])},
                    {"gp_fit_seconds", num(c.gp_seconds.mean())},
                    {"gp_fit_seconds_sd", num(c.gp_seconds.sd())}});
    }
    out["training_size"] = tj;
    out["timing"]["training_size_seconds"] = seconds_since(t0);
  }

  // ---- chronological split ------------------------------------------------------------------------
  if (wants("chronological")) {
    const auto t0 = Clock::now();
    struct ChronoTask {
      std::string actor, activity;
    };
    std::vector<ChronoTask> tasks;
    for (const auto& a : actors)
      for (const auto& act : acts) tasks.push_back({a, act});
    log("chronological split: " + std::to_string(tasks.size()) + " GP fits");
    // Beside the chronological GP: the same split with the ARD kernel, and leave-one-take-out within the
    // first takes only (the same amount of training data without the later session): the gap between
    // that and the chronological error is drift across takes, the rest is less training data.
    std::vector<Cell> res(tasks.size()), res_ard(tasks.size()), loo_first(tasks.size());
    StudyOptions o_ard = o;
    o_ard.ard = true;
    detail::parallel_for(tasks.size(), o.threads, [&](std::size_t i) {
      Cell& c = res[i];
      c.init(nch, dofs);
      res_ard[i].init(nch, dofs);
      loo_first[i].init(nch, dofs);
      const auto ids = bd.takes_of(tasks[i].actor, tasks[i].activity);
      const auto ntrain = static_cast<std::size_t>(
          std::min<int>(o.chronological_train_takes, static_cast<int>(ids.size()) - 1));
      if (ntrain < 1) return;
      const std::vector<int> train(ids.begin(), ids.begin() + static_cast<std::ptrdiff_t>(ntrain));
      std::vector<Eigen::MatrixXd> tests;
      for (std::size_t t = ntrain; t < ids.size(); ++t)
        tests.push_back(take_x(bd.takes[static_cast<std::size_t>(ids[t])], all_cols));
      const TrainSet tr = gather(bd, train, all_cols, o.max_train_frames);
      const MethodPredictions mp = fit_all(tasks[i].activity, tr, tests, o, true);
      for (std::size_t t = 0; t < tests.size(); ++t)
        for (int m = 0; m < kMethods; ++m)
          add_errors(c, m, mp.pred[m][t], bd.takes[static_cast<std::size_t>(ids[ntrain + t])].y, bd);
      c.gp_seconds.add(mp.gp_seconds);
      c.train_frames.add(static_cast<double>(mp.train_frames));
      const MethodPredictions ma = fit_all(tasks[i].activity, tr, tests, o_ard, false);
      for (std::size_t t = 0; t < tests.size(); ++t)
        add_errors(res_ard[i], kGp, ma.pred[kGp][t], bd.takes[static_cast<std::size_t>(ids[ntrain + t])].y,
                   bd);
      if (train.size() < 2) return;
      for (std::size_t k = 0; k < train.size(); ++k) {
        std::vector<int> rest;
        for (std::size_t j = 0; j < train.size(); ++j)
          if (j != k) rest.push_back(train[j]);
        const Take& test = bd.takes[static_cast<std::size_t>(train[k])];
        const MethodPredictions ml =
            fit_all(tasks[i].activity, gather(bd, rest, all_cols, o.max_train_frames),
                    {take_x(test, all_cols)}, o, false);
        add_errors(loo_first[i], kGp, ml.pred[kGp][0], test.y, bd);
      }
    });
    json cj;
    Cell all;
    all.init(nch, dofs);
    Stats cell_means[kMethods];
    Stats ard_means, loo_first_means;
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      json& cell = cj["cells"][tasks[i].actor][tasks[i].activity];
      cell = cell_json(res[i], bd);
      cell["gp_ard"] = stats_json(res_ard[i].method[kGp]);
      cell["gp_loo_first_takes"] = stats_json(loo_first[i].method[kGp]);
      all.merge(res[i]);
      for (int m = 0; m < kMethods; ++m) cell_means[m].add(res[i].method[m].mean());
      if (res_ard[i].method[kGp].count()) ard_means.add(res_ard[i].method[kGp].mean());
      if (loo_first[i].method[kGp].count()) loo_first_means.add(loo_first[i].method[kGp].mean());
    }
    cj["overall"] = cell_json(all, bd);
    json cm;
    for (int m = 0; m < kMethods; ++m) cm[kMethodNames[m]] = stats_json(cell_means[m]);
    cm["gp_ard"] = stats_json(ard_means);
    cm["gp_loo_first_takes"] = stats_json(loo_first_means);
    cj["mean_of_cells"] = cm;
    cj["train_takes"] = o.chronological_train_takes;
    out["chronological"] = cj;
    out["timing"]["chronological_seconds"] = seconds_since(t0);
  }
  out["timing"]["total_seconds"] = seconds_since(t_all);
  return out;
}

}  // namespace imupose::eval
