#include "eval/study.hpp"

#include "imupose/core/error.hpp"
#include "imupose/learn/detail/parallel_for.hpp"

#include <algorithm>
#include <chrono>

namespace imupose::eval {

using nlohmann::json;

std::vector<std::string> study_actors(const dataset::Dataset& benchmark, const StudyOptions& o) {
  std::vector<std::string> actors = benchmark.actors();
  if (o.quick && actors.size() > 1) actors.resize(1);
  return actors;
}

// ---- JSON ----------------------------------------------------------------------------------------

RecordedOptions RecordedOptions::of(const StudyOptions& o) {
  RecordedOptions r;
  r.quick = o.quick;
  r.max_train_frames = o.max_train_frames;
  r.svm_frames_per_activity = o.svm_frames_per_activity;
  r.svm_c_grid = o.svm_c_grid;
  r.svm_gamma_grid = o.svm_gamma_grid;
  r.svm_folds = o.svm_folds;
  r.sections = o.sections.empty() ? kSectionNames : o.sections;
  r.window = o.window;
  r.kernel = o.ard ? "ard" : "isotropic";
  r.hmm_stay = o.hmm_stay;
  r.chronological_train_takes = o.chronological_train_takes;
  r.threads = detail::resolve_threads(o.threads);
  return r;
}

void to_json(json& j, const RecordedOptions& o) {
  j = json{{"quick", o.quick},
           {"max_train_frames", o.max_train_frames},
           {"svm_frames_per_activity", o.svm_frames_per_activity},
           {"svm_c_grid", o.svm_c_grid},
           {"svm_gamma_grid", o.svm_gamma_grid},
           {"svm_folds", o.svm_folds},
           {"sections", o.sections},
           {"window", o.window},
           {"kernel", o.kernel},
           {"hmm_stay", number_json(o.hmm_stay)},
           {"chronological_train_takes", o.chronological_train_takes},
           {"threads", o.threads}};
}

void from_json(const json& j, RecordedOptions& o) {
  o.quick = value_at(j, "quick", false);
  o.max_train_frames = value_at(j, "max_train_frames", 0);
  o.svm_frames_per_activity = value_at(j, "svm_frames_per_activity", 0);
  o.svm_c_grid = value_at(j, "svm_c_grid", std::vector<double>{});
  o.svm_gamma_grid = value_at(j, "svm_gamma_grid", std::vector<double>{});
  o.svm_folds = value_at(j, "svm_folds", 0);
  o.sections = value_at(j, "sections", std::vector<std::string>{});
  o.window = value_at(j, "window", 0);
  o.kernel = string_at(j, "kernel", "?");
  o.hmm_stay = number_at(j, "hmm_stay");
  o.chronological_train_takes = value_at(j, "chronological_train_takes", 0);
  o.threads = value_at(j, "threads", 0u);
}

void to_json(json& j, const DatasetSummary& d) {
  j = json{{"benchmark", d.benchmark},
           {"features", d.features},
           {"dofs", d.dofs},
           {"chains", d.chains},
           {"takes", d.takes}};
}

void from_json(const json& j, DatasetSummary& d) {
  d.benchmark = j.at("benchmark").get<std::string>();
  d.features = value_at(j, "features", std::vector<std::string>{});
  d.dofs = value_at(j, "dofs", std::vector<std::string>{});
  d.chains = value_at(j, "chains", std::vector<std::string>{});
  d.takes = value_at(j, "takes", std::size_t{0});
}

void to_json(json& j, const RunInfo& r) {
  j = json{{"noise", r.noise},
           {"seed", r.seed},
           {"features", r.features},
           {"rate", number_json(r.rate)},
           {"walking_rate", number_json(r.walking_rate)},
           {"command", r.command},
           {"data_root", r.data_root}};
}

void from_json(const json& j, RunInfo& r) {
  r.noise = string_at(j, "noise", "?");
  r.seed = value_at(j, "seed", std::uint64_t{0});
  r.features = string_at(j, "features", "?");
  r.rate = number_at(j, "rate");
  r.walking_rate = number_at(j, "walking_rate");
  r.command = string_at(j, "command");
  r.data_root = string_at(j, "data_root");
}

namespace {

void put(json& j, const char* key, const std::optional<double>& v) {
  if (v) j[key] = number_json(*v);
}

std::optional<double> optional_at(const json& j, const char* key) {
  return j.contains(key) ? std::optional<double>(number_at(j, key)) : std::nullopt;
}

template <class T>
void put(json& j, const char* key, const std::optional<T>& v) {
  if (v) j[key] = *v;
}

template <class T>
void get(const json& j, const char* key, std::optional<T>& v) {
  if (j.contains(key)) v = j.at(key).get<T>();
}

}  // namespace

void to_json(json& j, const StudyTiming& t) {
  j = json{{"total_seconds", number_json(t.total_seconds)}};
  put(j, "folds_seconds", t.activity_seconds);
  put(j, "sensors_seconds", t.sensors_seconds);
  put(j, "training_size_seconds", t.training_size_seconds);
  put(j, "chronological_seconds", t.chronological_seconds);
  put(j, "wall_seconds_including_loading", t.wall_seconds_including_loading);
  put(j, "cpu_seconds", t.cpu_seconds);
}

void from_json(const json& j, StudyTiming& t) {
  t.activity_seconds = optional_at(j, "folds_seconds");
  t.sensors_seconds = optional_at(j, "sensors_seconds");
  t.training_size_seconds = optional_at(j, "training_size_seconds");
  t.chronological_seconds = optional_at(j, "chronological_seconds");
  t.total_seconds = number_at(j, "total_seconds");
  t.wall_seconds_including_loading = optional_at(j, "wall_seconds_including_loading");
  t.cpu_seconds = optional_at(j, "cpu_seconds");
}

void to_json(json& j, const StudyResult& r) {
  j = json{{"options", r.options}, {"dataset", r.dataset}, {"timing", r.timing}};
  put(j, "known_activity", r.known_activity);
  put(j, "classification", r.classification);
  put(j, "combined", r.combined);
  put(j, "calibration", r.calibration);
  put(j, "sensors", r.sensors);
  put(j, "training_size", r.training_size);
  put(j, "chronological", r.chronological);
  put(j, "run", r.run);
}

void from_json(const json& j, StudyResult& r) {
  r.options = j.at("options").get<RecordedOptions>();
  r.dataset = j.at("dataset").get<DatasetSummary>();
  if (j.contains("timing")) r.timing = j.at("timing").get<StudyTiming>();
  get(j, "known_activity", r.known_activity);
  get(j, "classification", r.classification);
  get(j, "combined", r.combined);
  get(j, "calibration", r.calibration);
  get(j, "sensors", r.sensors);
  get(j, "training_size", r.training_size);
  get(j, "chronological", r.chronological);
  get(j, "run", r.run);
}

// ---- the study -----------------------------------------------------------------------------------

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Runs `experiment` and returns its result, storing its wall time in `seconds`.
template <class Fn>
auto timed(std::optional<double>& seconds, Fn&& experiment) {
  const auto t0 = Clock::now();
  auto result = experiment();
  seconds = seconds_since(t0);
  return result;
}

}  // namespace

StudyResult run_study(const StudyInputs& in, const StudyOptions& options) {
  if (in.benchmark == nullptr || in.benchmark->takes.empty())
    throw InvalidArgument("run_study: the benchmark dataset is empty");
  StudyOptions o = options;
  if (o.quick && o.max_folds == 0) o.max_folds = 3;
  for (const auto& name : o.sections)
    if (std::find(kSectionNames.begin(), kSectionNames.end(), name) == kSectionNames.end())
      throw InvalidArgument("run_study: unknown section '" + name +
                            "' (activity, sensors, training-size, chronological)");
  const auto wants = [&](const char* name) {
    return o.sections.empty() || std::find(o.sections.begin(), o.sections.end(), name) != o.sections.end();
  };
  ProgressLog log(o.log);
  const auto t0 = Clock::now();
  const dataset::Dataset& bd = *in.benchmark;
  StudyResult r;
  r.options = RecordedOptions::of(o);
  r.dataset = {bd.name, bd.feature_names, bd.dof_names, bd.chain_names, bd.takes.size()};
  if (wants("activity")) {
    ActivityResult a = run_activity_experiment(in, o, log);
    r.timing.activity_seconds = a.seconds;
    r.known_activity = std::move(a.known);
    r.classification = std::move(a.classification);
    r.combined = std::move(a.combined);
    r.calibration = std::move(a.calibration);
  }
  if (wants("sensors"))
    r.sensors = timed(r.timing.sensors_seconds, [&] { return run_sensor_count_experiment(in, o, log); });
  if (wants("training-size"))
    r.training_size =
        timed(r.timing.training_size_seconds, [&] { return run_training_size_experiment(in, o, log); });
  if (wants("chronological"))
    r.chronological =
        timed(r.timing.chronological_seconds, [&] { return run_chronological_experiment(in, o, log); });
  r.timing.total_seconds = seconds_since(t0);
  return r;
}

}  // namespace imupose::eval
