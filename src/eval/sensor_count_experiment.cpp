#include "eval/sensor_count_experiment.hpp"

#include "imupose/learn/detail/parallel_for.hpp"

#include <algorithm>

#include "eval/take_fold.hpp"

namespace imupose::eval {

using nlohmann::json;

void to_json(json& j, const TakeError& t) {
  j = json{
      {"take", t.take}, {"frames", t.frames}, {"gp", number_json(t.gp)}, {"ridge", number_json(t.ridge)}};
}

void from_json(const json& j, TakeError& t) {
  t.take = string_at(j, "take");
  t.frames = value_at(j, "frames", std::size_t{0});
  t.gp = number_at(j, "gp");
  t.ridge = number_at(j, "ridge");
}

void to_json(json& j, const SensorCountRow& r) {
  j = r.errors;
  j["dataset"] = r.dataset;
  j["actor"] = r.actor;
  j["sensors"] = r.sensors;
  j["per_take"] = r.per_take.empty() ? json::array() : json(r.per_take);
}

void from_json(const json& j, SensorCountRow& r) {
  r.errors = j.get<CellSummary>();
  r.dataset = string_at(j, "dataset");
  r.actor = string_at(j, "actor");
  r.sensors = string_at(j, "sensors");
  if (j.contains("per_take")) r.per_take = j.at("per_take").get<std::vector<TakeError>>();
}

namespace {

// The folds of one row, run in parallel with those of every other row.
struct RowFolds {
  SensorCountRow row;
  const dataset::Dataset* data = nullptr;
  std::vector<TakeFold> folds;
};

void add_rows(std::vector<RowFolds>& rows, const dataset::Dataset& d, const std::vector<std::string>& persons,
              const std::string& activity, const StudyInputs& in, const StudyOptions& o) {
  for (const auto& actor : persons) {
    int nf = static_cast<int>(d.takes_of(actor, activity).size());
    if (nf < 2) continue;
    if (o.max_folds > 0) nf = std::min(nf, o.max_folds);
    for (std::size_t l = 0; l < in.layouts.size(); ++l) {
      RowFolds r;
      r.row.dataset = d.name;
      r.row.actor = actor;
      r.row.sensors = in.layout_names[l];
      r.data = &d;
      const std::vector<int> cols = dataset::feature_columns(d, in.layouts[l]);
      for (int k = 0; k < nf; ++k) r.folds.push_back({&d, actor, activity, k, cols, o.max_train_frames});
      rows.push_back(std::move(r));
    }
  }
}

}  // namespace

std::vector<SensorCountRow> run_sensor_count_experiment(const StudyInputs& in, const StudyOptions& o,
                                                        ProgressLog& log) {
  const dataset::Dataset& bd = *in.benchmark;
  std::vector<RowFolds> rows;
  if (in.walking != nullptr) {
    std::vector<std::string> persons = in.walking->actors();
    if (o.quick && persons.size() > 1) persons.resize(1);
    add_rows(rows, *in.walking, persons, in.walking->activities().at(0), in, o);
  }
  const auto acts = bd.activities();
  if (std::find(acts.begin(), acts.end(), in.walking_activity) != acts.end())
    add_rows(rows, bd, study_actors(bd, o), in.walking_activity, in, o);
  std::vector<const TakeFold*> folds;
  for (const auto& r : rows)
    for (const auto& f : r.folds) folds.push_back(&f);
  log("sensors (3.5): " + std::to_string(folds.size()) + " GP fits");
  std::vector<TakeFoldResult> res(folds.size());
  detail::parallel_for(folds.size(), o.threads,
                       [&](std::size_t i) { res[i] = run_take_fold(*folds[i], o, true); });
  std::vector<SensorCountRow> out;
  std::size_t i = 0;
  for (auto& r : rows) {
    ErrorCell all(*r.data);
    for (std::size_t k = 0; k < r.folds.size(); ++k, ++i) {
      const ErrorCell& c = res[i].cell;
      all.merge(c);
      r.row.per_take.push_back(
          {res[i].take, c.method(kGp).count(), c.method(kGp).mean(), c.method(kRidge).mean()});
    }
    r.row.errors = all.summary(*r.data);
    out.push_back(std::move(r.row));
  }
  return out;
}

}  // namespace imupose::eval
