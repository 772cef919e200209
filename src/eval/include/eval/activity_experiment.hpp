// Sections 3.2-3.4 on one set of folds: per actor and fold k, the k-th take of every activity is held
// out; the rest trains one GP per activity (with the baselines beside it) and the actor's SVM.
//
//   known activity  3.2: the held-out take through its own activity's GP (the label is given)
//   classification  3.3: the SVM's frame classes on the held-out takes: confusion, recall, precision
//   combined        3.4: the held-out takes of all activities back to back, through imupose::Estimator
//                   (the product's Eq. 7 blend, as poseserver runs it) with the 15-frame histogram, the
//                   HMM filter and the frame's own class; oracle = the true activity's GP
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

#include "eval/calibration.hpp"
#include "eval/combined_sequence.hpp"
#include "eval/study_options.hpp"
#include "eval/summaries.hpp"

namespace imupose::eval {

struct KnownActivityResult {
  std::vector<std::string> activities, actors;
  std::map<std::string, std::map<std::string, CellSummary>> cells;  ///< [actor][activity]
  std::map<std::string, CellSummary> per_activity;                  ///< all actors
  CellSummary overall;                                              ///< all frames
  MethodMeans mean_of_cells;                                        ///< over (actor, activity) cells
  double gp_over_mean_pose_mean = kNan;                             ///< mean over cells of GP / mean pose
  int cells_gp_best = 0;                     ///< cells where the GP beats all three baselines
  int cell_count = 0;                        ///< cells with test frames
  std::map<std::string, double> gp_per_dof;  ///< mean GP error per dof over all frames
};
void to_json(nlohmann::json& j, const KnownActivityResult& r);
void from_json(const nlohmann::json& j, KnownActivityResult& r);

struct ActorClassification {
  ConfusionSummary frame_svm;
  double svm_cv_accuracy = kNan;    ///< mean over folds of the (C, γ) search's CV accuracy
  double svm_train_seconds = kNan;  ///< mean over folds
};
void to_json(nlohmann::json& j, const ActorClassification& a);
void from_json(const nlohmann::json& j, ActorClassification& a);

struct ClassificationResult {
  std::vector<std::string> activities;
  ConfusionSummary frame_svm;  ///< the SVM's class per frame
  ConfusionSummary window;     ///< the Estimator's histogram argmax (its tie rule)
  ConfusionSummary hmm;        ///< the Estimator's HMM argmax
  std::map<std::string, ActorClassification> per_actor;
};
void to_json(nlohmann::json& j, const ClassificationResult& r);
void from_json(const nlohmann::json& j, ClassificationResult& r);

struct ActivityResult {
  KnownActivityResult known;
  ClassificationResult classification;
  CombinedResult combined;
  CalibrationResult calibration;  ///< predictive uncertainty of the combined sequences' window blend
  double seconds = kNan;          ///< wall time of the folds
};

ActivityResult run_activity_experiment(const StudyInputs& in, const StudyOptions& o, ProgressLog& log);

}  // namespace imupose::eval
