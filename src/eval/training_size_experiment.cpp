#include "eval/training_size_experiment.hpp"

#include "imupose/learn/detail/parallel_for.hpp"

#include <algorithm>

#include "eval/take_fold.hpp"

namespace imupose::eval {

using nlohmann::json;

void to_json(json& j, const TrainingSizeRow& r) {
  j = json{{"dataset", r.dataset},
           {"actor", r.actor},
           {"requested_frames", r.requested_frames},
           {"train_frames", number_json(r.train_frames)},
           {"gp", r.gp},
           {"gp_fit_seconds", number_json(r.gp_fit_seconds)},
           {"gp_fit_seconds_sd", number_json(r.gp_fit_seconds_sd)}};
}

void from_json(const json& j, TrainingSizeRow& r) {
  r.dataset = string_at(j, "dataset");
  r.actor = string_at(j, "actor");
  r.requested_frames = value_at(j, "requested_frames", 0);
  r.train_frames = number_at(j, "train_frames");
  if (j.contains("gp")) r.gp = j.at("gp").get<ErrorStats>();
  r.gp_fit_seconds = number_at(j, "gp_fit_seconds");
  r.gp_fit_seconds_sd = number_at(j, "gp_fit_seconds_sd");
}

std::vector<TrainingSizeRow> run_training_size_experiment(const StudyInputs& in, const StudyOptions& o,
                                                          ProgressLog& log) {
  const std::vector<int> sizes = o.quick ? std::vector<int>{25, 100, 400} : o.training_sizes;
  const dataset::Dataset& d = in.walking != nullptr ? *in.walking : *in.benchmark;
  const std::string activity = in.walking != nullptr ? d.activities().at(0) : in.walking_activity;
  std::vector<std::string> persons = d.actors();
  if (o.quick && persons.size() > 1) persons.resize(1);
  const std::vector<int> cols = dataset::feature_columns(d, in.layouts.at(0));
  std::vector<TrainingSizeRow> rows;
  std::vector<std::vector<TakeFold>> row_folds;
  for (const auto& actor : persons) {
    int nf = static_cast<int>(d.takes_of(actor, activity).size());
    if (nf < 2) continue;
    nf = std::min(nf, o.quick ? 2 : (o.max_folds > 0 ? o.max_folds : nf));
    for (int m : sizes) {
      rows.push_back({d.name, actor, m, kNan, {}, kNan, kNan});
      row_folds.emplace_back();
      for (int k = 0; k < nf; ++k) row_folds.back().push_back({&d, actor, activity, k, cols, m});
    }
  }
  std::vector<const TakeFold*> folds;
  for (const auto& r : row_folds)
    for (const auto& f : r) folds.push_back(&f);
  log("training size (3.5): " + std::to_string(folds.size()) + " GP fits");
  std::vector<TakeFoldResult> res(folds.size());
  detail::parallel_for(folds.size(), o.threads,
                       [&](std::size_t i) { res[i] = run_take_fold(*folds[i], o, false); });
  std::size_t i = 0;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    ErrorCell all(d);
    for (std::size_t k = 0; k < row_folds[r].size(); ++k) all.merge(res[i++].cell);
    rows[r].train_frames = all.train_frames().mean();
    rows[r].gp = ErrorStats::of(all.method(kGp));
    rows[r].gp_fit_seconds = all.gp_seconds().mean();
    rows[r].gp_fit_seconds_sd = all.gp_seconds().sd();
  }
  return rows;
}

}  // namespace imupose::eval
