// Section 3.4, combined sequences: the product's Estimator (imupose/learn/estimator.hpp) run frame by
// frame over held-out takes of all activities back to back, as poseserver runs it, and what the report
// keeps of it: frames correct, errors (Eq. 8) of the blended pose (Eq. 7), the lag after a switch, and
// the traces of one sequence per actor for the plots.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

#include "eval/summaries.hpp"
#include "imupose/model/model.hpp"

namespace imupose::eval {

/// Per frame, the Estimator in each of its window modes (one Estimator per mode, fresh at frame 0).
struct EstimatorRun {
  std::vector<int> frame_class;   ///< the SVM's class of the frame
  std::vector<int> window_class;  ///< Estimator::window_class() with the histogram (its tie rule)
  std::vector<int> hmm_class;     ///< Estimator::window_class() with the HMM filter
  Eigen::MatrixXd window_weights, hmm_weights;        ///< raw_weights() per frame (frames × N)
  Eigen::MatrixXd pose_window, pose_hmm, pose_frame;  ///< Estimator::mean() per frame (frames × D)
};

/// Runs `model` (its GPs, classifier and window settings; the mode is set per run) over the rows of
/// `x` with WindowMode::kHistogram, kHmm and kFrame. Throws InvalidArgument if a frame is rejected.
EstimatorRun run_estimator(const Model& model, const Eigen::MatrixXd& x);

/// Frames correct per weighting (fraction of the sequence's frames whose activity is right).
struct FramesCorrect {
  double frame_svm = kNan, window = kNan, hmm = kNan;
};
void to_json(nlohmann::json& j, const FramesCorrect& f);
void from_json(const nlohmann::json& j, FramesCorrect& f);

/// Pose error (Eq. 8) of the blend with each weighting; oracle = the true activity's GP alone.
struct BlendErrors {
  ErrorStats window, hmm, frame_svm, oracle;
};
void to_json(nlohmann::json& j, const BlendErrors& e);
void from_json(const nlohmann::json& j, BlendErrors& e);

struct CombinedSummary {
  FramesCorrect frames_correct;
  BlendErrors error;
  /// Joint-position errors of the window blend (cm): all joint centres, and the end effectors.
  ErrorStats window_joints_cm, window_end_effectors_cm;
};
void to_json(nlohmann::json& j, const CombinedSummary& s);
void from_json(const nlohmann::json& j, CombinedSummary& s);

struct CombinedActor : CombinedSummary {
  std::map<std::string, ErrorStats> window_chains;  ///< window blend's error per kinematic chain
  ErrorStats window_lag_frames;  ///< frames after an activity switch until the window argmax is right
};
void to_json(nlohmann::json& j, const CombinedActor& a);
void from_json(const nlohmann::json& j, CombinedActor& a);

/// One combined sequence for the plots (window weights, errors) and Fig. 4 (one take, three dofs).
struct SequenceTrace {
  std::string actor;
  double frame_rate = 30;
  std::vector<int> truth, frame_class;
  Eigen::MatrixXd window_weights, hmm_weights;  ///< frames × N
  Eigen::VectorXd error_window, error_oracle;   ///< per frame, degrees
  std::string take;                             ///< the take of Fig. 4
  std::vector<std::string> dof_names;           ///< the 3 dofs that move most in it
  Eigen::MatrixXd dof_truth_deg, dof_pred_deg;  ///< frames × 3
  Eigen::VectorXd take_error;                   ///< per frame, degrees
  /// Fig. 4 skeletons: at the marked frames of the take, every joint centre of the performer's
  /// skeleton from the estimated and the true angles (segments × 3, metres, Z-up, pelvis at 0).
  std::vector<int> snapshot_frames;
  std::vector<int> segment_parent;  ///< per segment, -1 for the root: the bones to draw
  std::vector<Eigen::MatrixXd> snapshot_pred, snapshot_truth;
};
void to_json(nlohmann::json& j, const SequenceTrace& t);
void from_json(const nlohmann::json& j, SequenceTrace& t);

struct CombinedResult {
  std::map<std::string, CombinedActor> per_actor;
  CombinedSummary overall;
  std::vector<SequenceTrace> traces;  ///< fold 1 of every actor
};
void to_json(nlohmann::json& j, const CombinedResult& r);
void from_json(const nlohmann::json& j, CombinedResult& r);

}  // namespace imupose::eval
