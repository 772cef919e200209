// What the study runs on and how (poseeval's command line): the datasets, the sensor layouts, the
// options every experiment shares, and the serialised progress log.
#pragma once

#include <functional>
#include <mutex>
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

/// The benchmark actors the study uses: all, or the first one with StudyOptions::quick.
std::vector<std::string> study_actors(const dataset::Dataset& benchmark, const StudyOptions& o);

/// StudyOptions::log, serialised: experiments log from worker threads.
class ProgressLog {
 public:
  explicit ProgressLog(std::function<void(const std::string&)> fn) : fn_(std::move(fn)) {}
  void operator()(const std::string& line) {
    if (!fn_) return;
    std::lock_guard<std::mutex> lock(m_);
    fn_(line);
  }

 private:
  std::function<void(const std::string&)> fn_;
  std::mutex m_;
};

}  // namespace imupose::eval
