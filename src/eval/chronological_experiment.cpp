#include "eval/chronological_experiment.hpp"

#include "imupose/learn/detail/parallel_for.hpp"

#include <algorithm>
#include <vector>

#include "eval/error_cell.hpp"
#include "eval/method_fits.hpp"

namespace imupose::eval {

using dataset::Dataset;
using nlohmann::json;

void to_json(json& j, const ChronologicalCell& c) {
  j = c.errors;
  j["gp_ard"] = c.gp_ard;
  j["gp_loo_first_takes"] = c.gp_loo_first_takes;
}

void from_json(const json& j, ChronologicalCell& c) {
  c.errors = j.get<CellSummary>();
  if (j.contains("gp_ard")) c.gp_ard = j.at("gp_ard").get<ErrorStats>();
  if (j.contains("gp_loo_first_takes")) c.gp_loo_first_takes = j.at("gp_loo_first_takes").get<ErrorStats>();
}

void to_json(json& j, const ChronologicalResult& r) {
  j = json{{"train_takes", r.train_takes}, {"cells", r.cells}, {"overall", r.overall}};
  json m = r.mean_of_cells;
  m["gp_ard"] = r.gp_ard_mean_of_cells;
  m["gp_loo_first_takes"] = r.gp_loo_first_takes_mean_of_cells;
  j["mean_of_cells"] = m;
}

void from_json(const json& j, ChronologicalResult& r) {
  r.train_takes = value_at(j, "train_takes", 0);
  if (j.contains("cells")) r.cells = j.at("cells").get<decltype(r.cells)>();
  if (j.contains("overall")) r.overall = j.at("overall").get<CellSummary>();
  if (!j.contains("mean_of_cells")) return;
  const json& m = j.at("mean_of_cells");
  r.mean_of_cells = m.get<MethodMeans>();
  if (m.contains("gp_ard")) r.gp_ard_mean_of_cells = m.at("gp_ard").get<ErrorStats>();
  if (m.contains("gp_loo_first_takes"))
    r.gp_loo_first_takes_mean_of_cells = m.at("gp_loo_first_takes").get<ErrorStats>();
}

namespace {

struct CellErrors {
  ErrorCell split, ard, loo_first;
};

// The later takes' errors of GPs (and baselines) trained on the first `train` takes.
void later_takes(const Dataset& d, const std::string& activity, const std::vector<int>& ids,
                 std::size_t ntrain, const std::vector<int>& cols, const StudyOptions& o, CellErrors& c) {
  const std::vector<int> train(ids.begin(), ids.begin() + static_cast<std::ptrdiff_t>(ntrain));
  std::vector<Eigen::MatrixXd> tests;
  for (std::size_t t = ntrain; t < ids.size(); ++t)
    tests.push_back(dataset::select_columns(d.takes[static_cast<std::size_t>(ids[t])].x, cols));
  const TrainSet tr = gather_frames(d, train, cols, o.max_train_frames);
  const auto truth = [&](std::size_t t) -> const Eigen::MatrixXd& {
    return d.takes[static_cast<std::size_t>(ids[ntrain + t])].y;
  };
  const MethodFits fits = fit_methods(activity, tr, tests, o, true);
  for (std::size_t t = 0; t < tests.size(); ++t)
    for (int m = 0; m < kMethods; ++m)
      c.split.add_errors(static_cast<Method>(m), fits.pred[m][t], truth(t), d);
  c.split.add_fit(fits.gp_seconds, fits.train_frames);
  StudyOptions o_ard = o;
  o_ard.ard = true;
  const MethodFits ard = fit_methods(activity, tr, tests, o_ard, false);
  for (std::size_t t = 0; t < tests.size(); ++t) c.ard.add_errors(kGp, ard.pred[kGp][t], truth(t), d);
}

// Leave-one-take-out within the first `ntrain` takes.
void first_takes_loo(const Dataset& d, const std::string& activity, const std::vector<int>& ids,
                     std::size_t ntrain, const std::vector<int>& cols, const StudyOptions& o, ErrorCell& c) {
  if (ntrain < 2) return;
  for (std::size_t k = 0; k < ntrain; ++k) {
    std::vector<int> rest;
    for (std::size_t j = 0; j < ntrain; ++j)
      if (j != k) rest.push_back(ids[j]);
    const dataset::Take& test = d.takes[static_cast<std::size_t>(ids[k])];
    const MethodFits fits = fit_methods(activity, gather_frames(d, rest, cols, o.max_train_frames),
                                        {dataset::select_columns(test.x, cols)}, o, false);
    c.add_errors(kGp, fits.pred[kGp][0], test.y, d);
  }
}

}  // namespace

ChronologicalResult run_chronological_experiment(const StudyInputs& in, const StudyOptions& o,
                                                 ProgressLog& log) {
  const Dataset& bd = *in.benchmark;
  const std::vector<int> cols =
      in.layouts.empty() ? std::vector<int>{} : dataset::feature_columns(bd, in.layouts[0]);
  struct Task {
    std::string actor, activity;
  };
  std::vector<Task> tasks;
  for (const auto& a : study_actors(bd, o))
    for (const auto& act : bd.activities()) tasks.push_back({a, act});
  log("chronological split: " + std::to_string(tasks.size()) + " GP fits");
  std::vector<CellErrors> res(tasks.size(), CellErrors{ErrorCell(bd), ErrorCell(bd), ErrorCell(bd)});
  detail::parallel_for(tasks.size(), o.threads, [&](std::size_t i) {
    const auto ids = bd.takes_of(tasks[i].actor, tasks[i].activity);
    const auto ntrain = static_cast<std::size_t>(
        std::min<int>(o.chronological_train_takes, static_cast<int>(ids.size()) - 1));
    if (ntrain < 1) return;
    later_takes(bd, tasks[i].activity, ids, ntrain, cols, o, res[i]);
    first_takes_loo(bd, tasks[i].activity, ids, ntrain, cols, o, res[i].loo_first);
  });
  ChronologicalResult r;
  r.train_takes = o.chronological_train_takes;
  ErrorCell all(bd);
  Stats means[kMethods], ard_means, loo_first_means;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const CellErrors& c = res[i];
    r.cells[tasks[i].actor][tasks[i].activity] = {c.split.summary(bd), ErrorStats::of(c.ard.method(kGp)),
                                                  ErrorStats::of(c.loo_first.method(kGp))};
    all.merge(c.split);
    for (int m = 0; m < kMethods; ++m) means[m].add(c.split.method(static_cast<Method>(m)).mean());
    if (c.ard.method(kGp).count()) ard_means.add(c.ard.method(kGp).mean());
    if (c.loo_first.method(kGp).count()) loo_first_means.add(c.loo_first.method(kGp).mean());
  }
  r.overall = all.summary(bd);
  r.mean_of_cells = {ErrorStats::of(means[kGp]), ErrorStats::of(means[kMeanPose]),
                     ErrorStats::of(means[kNearest]), ErrorStats::of(means[kRidge])};
  r.gp_ard_mean_of_cells = ErrorStats::of(ard_means);
  r.gp_loo_first_takes_mean_of_cells = ErrorStats::of(loo_first_means);
  return r;
}

}  // namespace imupose::eval
