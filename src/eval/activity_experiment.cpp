#include "eval/activity_experiment.hpp"

#include "imupose/learn/detail/parallel_for.hpp"

#include <algorithm>
#include <chrono>
#include <mutex>
#include <sstream>

#include "activity_fold.hpp"

namespace imupose::eval {

using dataset::Dataset;
using nlohmann::json;

// ---- JSON ----------------------------------------------------------------------------------------

void to_json(json& j, const KnownActivityResult& r) {
  json cells = r.cells;
  cells["count"] = r.cell_count;  // beside the actors: report.json's layout since the first reports
  json dofs = json::object();
  for (const auto& [name, v] : r.gp_per_dof) dofs[name] = number_json(v);
  j = json{{"activities", r.activities},
           {"actors", r.actors},
           {"cells", cells},
           {"per_activity", r.per_activity},
           {"overall", r.overall},
           {"mean_of_cells", r.mean_of_cells},
           {"gp_over_mean_pose_mean", number_json(r.gp_over_mean_pose_mean)},
           {"cells_gp_best", r.cells_gp_best},
           {"gp_per_dof", dofs}};
}

void from_json(const json& j, KnownActivityResult& r) {
  r.activities = j.at("activities").get<std::vector<std::string>>();
  r.actors = j.at("actors").get<std::vector<std::string>>();
  const json& cells = j.at("cells");
  for (auto it = cells.begin(); it != cells.end(); ++it) {
    if (it.key() == "count" && it->is_number())
      r.cell_count = it->get<int>();
    else
      r.cells[it.key()] = it->get<std::map<std::string, CellSummary>>();
  }
  r.per_activity = j.at("per_activity").get<std::map<std::string, CellSummary>>();
  r.overall = j.at("overall").get<CellSummary>();
  r.mean_of_cells = j.at("mean_of_cells").get<MethodMeans>();
  r.gp_over_mean_pose_mean = number_at(j, "gp_over_mean_pose_mean");
  r.cells_gp_best = value_at(j, "cells_gp_best", 0);
  if (j.contains("gp_per_dof"))
    for (auto it = j.at("gp_per_dof").begin(); it != j.at("gp_per_dof").end(); ++it)
      r.gp_per_dof[it.key()] = it->is_number() ? it->get<double>() : kNan;
}

void to_json(json& j, const ActorClassification& a) {
  j = json{{"frame_svm", a.frame_svm},
           {"svm_cv_accuracy", number_json(a.svm_cv_accuracy)},
           {"svm_train_seconds", number_json(a.svm_train_seconds)}};
}

void from_json(const json& j, ActorClassification& a) {
  a.frame_svm = j.at("frame_svm").get<ConfusionSummary>();
  a.svm_cv_accuracy = number_at(j, "svm_cv_accuracy");
  a.svm_train_seconds = number_at(j, "svm_train_seconds");
}

void to_json(json& j, const ClassificationResult& r) {
  j = json{{"activities", r.activities},
           {"frame_svm", r.frame_svm},
           {"window", r.window},
           {"hmm", r.hmm},
           {"per_actor", r.per_actor}};
}

void from_json(const json& j, ClassificationResult& r) {
  r.activities = j.at("activities").get<std::vector<std::string>>();
  r.frame_svm = j.at("frame_svm").get<ConfusionSummary>();
  r.window = j.at("window").get<ConfusionSummary>();
  r.hmm = j.at("hmm").get<ConfusionSummary>();
  if (j.contains("per_actor"))
    r.per_actor = j.at("per_actor").get<std::map<std::string, ActorClassification>>();
}

// ---- folds and aggregation -----------------------------------------------------------------------

namespace {

struct FoldKey {
  std::size_t actor;
  int k;
};

std::vector<FoldKey> fold_keys(const Dataset& d, const std::vector<std::string>& actors,
                               const StudyOptions& o) {
  std::vector<FoldKey> folds;
  for (std::size_t a = 0; a < actors.size(); ++a) {
    std::size_t n = 0;
    for (const auto& act : d.activities()) n = std::max(n, d.takes_of(actors[a], act).size());
    int nf = static_cast<int>(n);
    if (o.max_folds > 0) nf = std::min(nf, o.max_folds);
    for (int k = 0; k < nf; ++k) folds.push_back({a, k});
  }
  return folds;
}

KnownActivityResult known_activity(const Dataset& d, const std::vector<std::string>& actors,
                                   const std::vector<FoldKey>& folds,
                                   const std::vector<ActivityFoldResult>& res) {
  const auto acts = d.activities();
  KnownActivityResult r;
  r.activities = acts;
  r.actors = actors;
  std::vector<std::vector<ErrorCell>> per_actor(actors.size(),
                                                std::vector<ErrorCell>(acts.size(), ErrorCell(d)));
  std::vector<ErrorCell> per_activity(acts.size(), ErrorCell(d));
  ErrorCell overall(d);
  for (std::size_t i = 0; i < folds.size(); ++i)
    for (std::size_t n = 0; n < acts.size(); ++n) {
      per_actor[folds[i].actor][n].merge(res[i].known[n]);
      per_activity[n].merge(res[i].known[n]);
      overall.merge(res[i].known[n]);
    }
  Stats means[kMethods], ratio;
  for (std::size_t a = 0; a < actors.size(); ++a)
    for (std::size_t n = 0; n < acts.size(); ++n) {
      const ErrorCell& c = per_actor[a][n];
      r.cells[actors[a]][acts[n]] = c.summary(d);
      if (!c.method(kGp).count()) continue;
      ++r.cell_count;
      bool best = true;
      for (int m = 0; m < kMethods; ++m) {
        means[m].add(c.method(static_cast<Method>(m)).mean());
        if (m != kGp && !(c.method(kGp).mean() < c.method(static_cast<Method>(m)).mean())) best = false;
      }
      ratio.add(c.method(kGp).mean() / c.method(kMeanPose).mean());
      r.cells_gp_best += best ? 1 : 0;
    }
  for (std::size_t n = 0; n < acts.size(); ++n) r.per_activity[acts[n]] = per_activity[n].summary(d);
  r.overall = overall.summary(d);
  // Mean of the per-(actor, activity) means: the paper's "mean over activities and actors".
  r.mean_of_cells = {ErrorStats::of(means[kGp]), ErrorStats::of(means[kMeanPose]),
                     ErrorStats::of(means[kNearest]), ErrorStats::of(means[kRidge])};
  r.gp_over_mean_pose_mean = ratio.mean();
  const Eigen::VectorXd dof = overall.dof_means();
  for (Eigen::Index j = 0; j < dof.size(); ++j)
    r.gp_per_dof[d.dof_names[static_cast<std::size_t>(j)]] = dof(j);
  return r;
}

// Per actor (and over all actors) the merged confusions and blend errors of the combined sequences.
struct ActorFolds {
  Confusion frame, window, hmm;
  BlendStats blend;
  std::vector<Stats> window_chains;
  Stats lag, svm_cv, svm_seconds;
  ActorFolds(std::size_t classes, std::size_t chains)
      : frame(classes), window(classes), hmm(classes), window_chains(chains) {}
  void add(const ActivityFoldResult& r) {
    frame.merge(r.frame);
    window.merge(r.window);
    hmm.merge(r.hmm);
    blend.merge(r.blend);
    for (std::size_t c = 0; c < window_chains.size(); ++c) window_chains[c].merge(r.window_chains[c]);
    lag.merge(r.lag_frames);
    svm_cv.add(r.svm_cv_accuracy);
    svm_seconds.add(r.svm_seconds);
  }
  CombinedSummary combined() const {
    return {{frame.accuracy(), window.accuracy(), hmm.accuracy()},
            {ErrorStats::of(blend.window), ErrorStats::of(blend.hmm), ErrorStats::of(blend.frame_svm),
             ErrorStats::of(blend.oracle)},
            ErrorStats::of(blend.window_joints_cm),
            ErrorStats::of(blend.window_end_effectors_cm)};
  }
};

void classification_and_combined(const Dataset& d, const std::vector<std::string>& actors,
                                 const std::vector<FoldKey>& folds, std::vector<ActivityFoldResult>& res,
                                 ClassificationResult& cls, CombinedResult& comb) {
  const auto acts = d.activities();
  std::vector<ActorFolds> per_actor(actors.size(), ActorFolds(acts.size(), d.chain_names.size()));
  ActorFolds all(acts.size(), d.chain_names.size());
  for (std::size_t i = 0; i < folds.size(); ++i) {
    per_actor[folds[i].actor].add(res[i]);
    all.add(res[i]);
  }
  cls.activities = acts;
  cls.frame_svm = ConfusionSummary::of(all.frame, acts);
  cls.window = ConfusionSummary::of(all.window, acts);
  cls.hmm = ConfusionSummary::of(all.hmm, acts);
  for (std::size_t a = 0; a < actors.size(); ++a) {
    const ActorFolds& p = per_actor[a];
    cls.per_actor[actors[a]] = {ConfusionSummary::of(p.frame, acts), p.svm_cv.mean(), p.svm_seconds.mean()};
    CombinedActor& c = comb.per_actor[actors[a]];
    static_cast<CombinedSummary&>(c) = p.combined();
    for (std::size_t k = 0; k < d.chain_names.size(); ++k)
      c.window_chains[d.chain_names[k]] = ErrorStats::of(p.window_chains[k]);
    c.window_lag_frames = ErrorStats::of(p.lag);
  }
  comb.overall = all.combined();
  for (auto& r : res)
    if (r.trace) comb.traces.push_back(std::move(*r.trace));
}

CalibrationResult calibration(const Dataset& d, const std::vector<ActivityFoldResult>& res) {
  const auto& variants = uncertainty_variants();
  std::vector<CoverageAccumulator> all(variants.size(), CoverageAccumulator(d.chain_names.size()));
  for (const auto& r : res)
    for (std::size_t v = 0; v < r.calibration.size() && v < all.size(); ++v) all[v].merge(r.calibration[v]);
  CalibrationResult c;
  for (std::size_t v = 0; v < variants.size(); ++v)
    c.variants.push_back(all[v].summary(variants[v].name, variants[v].description, d.chain_names));
  c.chosen = kProductUncertaintyVariant;
  return c;
}

}  // namespace

ActivityResult run_activity_experiment(const StudyInputs& in, const StudyOptions& o, ProgressLog& log) {
  using Clock = std::chrono::steady_clock;
  const Dataset& bd = *in.benchmark;
  const std::vector<std::string> actors = study_actors(bd, o);
  const std::vector<int> cols =
      in.layouts.empty() ? std::vector<int>{} : dataset::feature_columns(bd, in.layouts[0]);
  const std::vector<FoldKey> folds = fold_keys(bd, actors, o);
  log("known activity / classification / combined: " + std::to_string(folds.size()) + " folds × " +
      std::to_string(bd.activities().size()) +
      " activities (GP + mean pose + 1-NN + ridge per activity, SVM per fold)");
  std::vector<ActivityFoldResult> res(folds.size());
  std::size_t done = 0;
  std::mutex done_m;
  const auto t0 = Clock::now();
  detail::parallel_for(folds.size(), o.threads, [&](std::size_t i) {
    const FoldKey& f = folds[i];
    res[i] = run_activity_fold(bd, actors[f.actor], f.k, cols, o, f.k == 0);
    std::lock_guard<std::mutex> lock(done_m);
    std::ostringstream s;
    s << "  fold " << ++done << "/" << folds.size() << " (" << actors[f.actor] << ", take " << f.k + 1 << ") "
      << "SVM cv " << res[i].svm_cv_accuracy << ", "
      << std::chrono::duration<double>(Clock::now() - t0).count() << " s";
    log(s.str());
  });
  ActivityResult r;
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r.known = known_activity(bd, actors, folds, res);
  classification_and_combined(bd, actors, folds, res, r.classification, r.combined);
  r.calibration = calibration(bd, res);
  log("  3.2-3.4 done in " + std::to_string(r.seconds) + " s");
  return r;
}

}  // namespace imupose::eval
