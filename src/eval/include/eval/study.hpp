// The experiments of the paper's Section 3 (poseeval), run on in-memory datasets (dataset/dataset.hpp),
// and their typed result, which report.json stores and `poseeval --render` reads back.
//
// Protocol (Section 3.1): person-specific models; per actor and activity leave-one-sequence-out
// cross-validation; per-frame error Eq. 8 over the D dofs, in degrees. Every experiment records the
// same folds for the baselines (mean pose, 1-NN in standardised sensor space, ridge with λ by CV on the
// training fold) and reports the GP error also as a ratio to the mean-pose error.
//
//   activity         3.2-3.4: known activity, classification, combined sequences (activity_experiment.hpp)
//   sensors          3.5: walking with 4/3/2 sensors, per chain (sensor_count_experiment.hpp)
//   training-size    3.5: walking with 25…800 training frames: error and GP training time
//                    (training_size_experiment.hpp)
//   chronological    train on the first takes, test on the last (chronological_experiment.hpp)
//
// Hyperparameters are never chosen on a test fold: the GP's θ by marginal likelihood on the training
// fold, the SVM's (C, γ) and ridge's λ by cross-validation inside the training fold.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "eval/activity_experiment.hpp"
#include "eval/chronological_experiment.hpp"
#include "eval/sensor_count_experiment.hpp"
#include "eval/study_options.hpp"
#include "eval/training_size_experiment.hpp"

namespace imupose::eval {

/// The options a study ran with, as the report states them.
struct RecordedOptions {
  bool quick = false;
  int max_train_frames = 0;
  int svm_frames_per_activity = 0;
  std::vector<double> svm_c_grid, svm_gamma_grid;
  int svm_folds = 0;
  std::vector<std::string> sections;  ///< the experiments that ran
  int window = 0;
  std::string kernel;  ///< "isotropic" or "ard"
  double hmm_stay = kNan;
  int chronological_train_takes = 0;
  unsigned threads = 0;  ///< resolved (never 0)

  static RecordedOptions of(const StudyOptions& o);
};
void to_json(nlohmann::json& j, const RecordedOptions& o);
void from_json(const nlohmann::json& j, RecordedOptions& o);

/// The benchmark the study ran on.
struct DatasetSummary {
  std::string benchmark;
  std::vector<std::string> features, dofs, chains;
  std::size_t takes = 0;
};
void to_json(nlohmann::json& j, const DatasetSummary& d);
void from_json(const nlohmann::json& j, DatasetSummary& d);

/// How poseeval made the datasets (set by the tool, not by run_study).
struct RunInfo {
  std::string noise;
  std::uint64_t seed = 0;
  std::string features;
  double rate = kNan, walking_rate = kNan;
  std::string command, data_root;
};
void to_json(nlohmann::json& j, const RunInfo& r);
void from_json(const nlohmann::json& j, RunInfo& r);

/// Wall times [s] of the experiments that ran; the tool adds loading and CPU time.
struct StudyTiming {
  std::optional<double> activity_seconds, sensors_seconds, training_size_seconds, chronological_seconds;
  double total_seconds = kNan;
  std::optional<double> wall_seconds_including_loading, cpu_seconds;
};
void to_json(nlohmann::json& j, const StudyTiming& t);
void from_json(const nlohmann::json& j, StudyTiming& t);

/// Every number of the study; an experiment that did not run (poseeval --sections) is empty.
struct StudyResult {
  RecordedOptions options;
  DatasetSummary dataset;
  std::optional<KnownActivityResult> known_activity;
  std::optional<ClassificationResult> classification;
  std::optional<CombinedResult> combined;
  std::optional<CalibrationResult> calibration;  ///< predictive uncertainty (activity section)
  std::optional<std::vector<SensorCountRow>> sensors;
  std::optional<std::vector<TrainingSizeRow>> training_size;
  std::optional<ChronologicalResult> chronological;
  StudyTiming timing;
  std::optional<RunInfo> run;
};
void to_json(nlohmann::json& j, const StudyResult& r);
void from_json(const nlohmann::json& j, StudyResult& r);

/// Runs the experiments of StudyOptions::sections (all when empty). Throws InvalidArgument for an
/// empty benchmark or an unknown section name.
StudyResult run_study(const StudyInputs& in, const StudyOptions& options);

}  // namespace imupose::eval
