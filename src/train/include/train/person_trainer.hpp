// Trains one person's Model from a dataset manifest (posetrain --manifest): a GP per activity
// (Section 2.2-2.3, θ by marginal likelihood) on that person's takes, and the one-vs-all SVM (Section
// 2.4, (C, γ) by grouped cross-validation) on all of that person's frames, with the sensor layout,
// feature representation, body model and window settings recorded in the model metadata.
// The manifest side only: the takes are built with the dataset builder (dataset/dataset_builder.hpp) and
// trained by the shared back end imupose::train::train_model (src/train, also behind posetrain --csv).
// posetrain wires its command line to train_person_model(); the demo-model tool uses it too.
#pragma once

#include "imupose/learn/activity_window.hpp"
#include "imupose/learn/svm_cross_validation.hpp"
#include "imupose/model/model.hpp"
#include "imupose/motion/sensor_features.hpp"
#include "imupose/motion/sensor_noise.hpp"

#include <nlohmann/json.hpp>

#include "train/model_training.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace imupose::train {

struct PersonTrainOptions {
  std::string actor;                           ///< the person (manifest `actor`); empty: every actor's takes
  std::vector<std::string> activities;         ///< empty: all of the manifest's activities for that actor
  std::vector<std::string> exclude_sequences;  ///< sequence ids left out (e.g. held out for a demo log)
  std::vector<std::string> sites;              ///< sensor sites in feature order; empty: the 4-sensor layout
  std::string data_root;                       ///< overrides the manifest's data root when non-empty
  double rate_hz = 30.0;                       ///< target frame rate (0: the files')
  int max_frames_per_activity = 500;  ///< GP training frames per activity (even subsample, Section 3.5)
  /// SVM training frames per activity (even subsample). 600 rather than 300: with 8 activities the
  /// grouped CV accuracy inside the training takes rises with it (Bandai, poseeval: 94.9 -> 95.3%,
  /// 95.7 -> 96.0%, 91.5 -> 91.6% per style), at about twice the SVM training time.
  int svm_frames_per_activity = 600;
  bool ard = false;                            ///< ARD kernel (default: the paper's isotropic kernel)
  GpOptimizer optimizer = GpOptimizer::kBfgs;  ///< minimiser of the GP likelihood
  FeatureRepresentation representation = FeatureRepresentation::kGravity;
  NoiseParams noise = NoiseParams::defaults();  ///< virtual-sensor noise during training
  std::uint64_t seed = 1;
  WindowSettings window;     ///< stored in the model
  bool probability = false;  ///< fit Platt sigmoids (needed for WindowMode::kHmm)
  std::vector<double> svm_c_grid = log_grid(0.3, 300, 4);
  std::vector<double> svm_gamma_grid = log_grid(0.01, 1, 4);
  int svm_folds = 4;
  /// Worker threads of loading the takes, the GP fits (over activities), the per-joint uncertainty and
  /// the SVM CV (0: all cores); the model does not depend on their number.
  unsigned threads = 0;
};

/// One progress event: stage is "load", "gp" or "svm"; done/total count within the stage.
struct TrainProgress {
  std::string stage;
  std::string item;  ///< activity, take or grid summary
  int done = 0;
  int total = 0;
};
using TrainProgressFn = std::function<void(const TrainProgress&)>;

struct PersonTrainResult {
  Model model;
  train::TrainReport report;  ///< per activity GP fit, classifier (train/model_training.hpp)
  int takes = 0;
  double load_seconds = 0;
  double total_seconds = 0;
};

/// Throws InvalidArgument (no entry for the actor/activities, an activity with < 2 frames), and the
/// manifest's and builder's errors (naming entry and file).
PersonTrainResult train_person_model(const std::string& manifest_path, const PersonTrainOptions& options,
                                     const TrainProgressFn& progress = {});

/// Summary table (train::summary_table plus the loading line).
std::string format_training_summary(const PersonTrainResult& result);

/// train::report_to_json plus the takes and loading time (for --report).
nlohmann::json training_report_json(const PersonTrainResult& result);

}  // namespace imupose::train
