// The experiments of the paper's Section 3 (poseeval), run on in-memory datasets (see eval_data.hpp).
//
// Protocol (Section 3.1): person-specific models; per actor and activity leave-one-sequence-out
// cross-validation; per-frame error Eq. 8 over the D dofs, in degrees. Every section records the same
// folds for the baselines (mean pose, 1-NN in standardised sensor space, ridge with λ by CV on the
// training fold) and reports the GP error also as a ratio to the mean-pose error.
//
//   known_activity   3.2: GP of the true activity; mean ± s.d. per actor and activity, per chain
//   classification   3.3: per-frame SVM on the held-out takes: confusion, recall, precision
//   combined         3.4: per actor and fold, the held-out takes of all activities concatenated,
//                    estimated with the 15-frame histogram (Eq. 7), the frame-wise SVM and the HMM
//   sensors          3.5: walking with 4/3/2 sensors, per chain
//   training_size    3.5: walking with 25…800 training frames: error and GP training time
//   chronological    train on the first takes, test on the last (a later session)
//
// Hyperparameters are never chosen on a test fold: the GP's θ by marginal likelihood on the training
// fold, the SVM's (C, γ) and ridge's λ by cross-validation inside the training fold.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dataset/dataset.hpp"
#include "train/person_trainer.hpp"

namespace imupose::eval {

/// The study's experiments, as named by poseeval --sections: "activity" = 3.2-3.4 (known activity,
/// classification, combined sequences: one set of folds), "sensors" and "training-size" = 3.5,
/// "chronological" = the chronological split.
inline const std::vector<std::string> kSectionNames{"activity", "sensors", "training-size", "chronological"};

struct StudyOptions {
  bool quick = false;          ///< CI subset: one actor, few folds, fewer sizes
  unsigned threads = 0;        ///< 0: hardware concurrency
  int max_train_frames = 400;  ///< GP/baseline training frames per activity (even subsample)
  /// SVM training frames per activity, (C, γ) grid and CV folds: posetrain's defaults, so the study
  /// measures the classifier the product ships (PersonTrainOptions).
  int svm_frames_per_activity = train::PersonTrainOptions{}.svm_frames_per_activity;
  std::vector<double> svm_c_grid = train::PersonTrainOptions{}.svm_c_grid;
  std::vector<double> svm_gamma_grid = train::PersonTrainOptions{}.svm_gamma_grid;
  int svm_folds = train::PersonTrainOptions{}.svm_folds;
  int window = 15;         ///< histogram length (frames), Eq. 7
  bool ard = false;        ///< ARD kernel instead of the paper's isotropic one
  double hmm_stay = 0.98;  ///< HMM self-transition probability
  int chronological_train_takes = 10;
  std::vector<int> training_sizes{25, 50, 100, 200, 400, 800};
  int max_folds = 0;  ///< limit the LOO folds per actor (0: all); quick sets 3
  /// Experiments to run (kSectionNames); empty: all of them.
  std::vector<std::string> sections;
  /// Progress lines (stderr in poseeval); called from worker threads, serialised by the study.
  std::function<void(const std::string&)> log;
};

/// Inputs: the multi-activity benchmark (Bandai) and per-person walking (CMU subjects), both with all
/// sensors of the 4-sensor layout as features (subsets are selected by site name).
struct StudyInputs {
  const dataset::Dataset* benchmark = nullptr;    ///< several actors × activities × takes
  const dataset::Dataset* walking = nullptr;      ///< CMU walking per subject (may be null)
  std::string walking_activity = "walk";          ///< benchmark activity used in the sensor experiment
  std::vector<std::vector<std::string>> layouts;  ///< site lists for 4, 3, 2 sensors
  std::vector<std::string> layout_names;          ///< e.g. "4", "3", "2"
};

/// Runs the whole study and returns every number (the structure poseeval writes as report.json).
nlohmann::json run_study(const StudyInputs& in, const StudyOptions& options);

}  // namespace imupose::eval
