// Trains a complete Model (one GP per activity + the activity classifier) from frames that are already
// features x and joint angles y: the common back end of `posetrain --csv` and of manifest training.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "imupose/learn/gp_training.hpp"
#include "imupose/learn/svm_cross_validation.hpp"
#include "imupose/model/model.hpp"

namespace imupose::train {

/// Frames of one person, time-ordered within each sequence.
struct TrainingFrames {
  Eigen::MatrixXd x;                  ///< frames × features
  Eigen::MatrixXd y;                  ///< frames × outputs (joint angles, radians)
  std::vector<std::string> activity;  ///< per frame (all equal/empty: one activity)
  std::vector<std::string> sequence;  ///< per frame, or empty strings (used for grouped SVM folds)
};

struct TrainOptions {
  GpTrainOptions gp;
  SvmTrainOptions svm;
  /// Train the classifier when there are >= 2 activities.
  bool train_classifier = true;
  /// Cap on GP training frames per activity (0: all). Frames are taken evenly spaced in time order,
  /// which keeps the coverage of a take; accuracy plateaus near 500 frames (paper Section 3.5).
  Eigen::Index max_frames_per_activity = 0;
  /// Cap on the classifier's training frames per activity (0: all), evenly spaced the same way. The SVM's
  /// cost grows faster than linearly with its frames; the grouped CV accuracy has levelled off by a few
  /// hundred frames per activity on the recordings (poseeval).
  Eigen::Index max_svm_frames_per_activity = 0;
  /// Fit the per-joint uncertainty factors (model file section kind 6, joint_uncertainty_fit.hpp): the
  /// per-output signal scales and a calibration on leave-one-sequence-out residuals of the training
  /// frames (contiguous blocks when an activity has a single sequence), and the low-confidence default.
  bool joint_uncertainty = true;
  /// Fit activity GPs and their per-joint uncertainty on this many threads (0: hardware concurrency);
  /// the model does not depend on it.
  unsigned threads = 0;
};

struct ActivityReport {
  std::string activity;
  Eigen::Index frames_available = 0;
  Eigen::Index frames_used = 0;
  GpTrainReport fit;
  Eigen::VectorXd input_mean;  ///< standardisation, raw units
  Eigen::VectorXd input_scale;
};

struct TrainReport {
  std::vector<ActivityReport> activities;
  std::optional<SvmTrainReport> classifier;
  double uncertainty_seconds = 0;   ///< fitting the per-joint uncertainty factors
  double low_confidence_sigma = 0;  ///< the stored default threshold (rad RMS σ; 0 without factors)
  double seconds = 0;
};

struct TrainResult {
  Model model;
  TrainReport report;
};

/// Progress: (stage, message), e.g. ("gp", "walk: done, 312 frames, 41 iterations").
using ProgressFn = std::function<void(const std::string& stage, const std::string& message)>;

/// Groups frames by activity (first-appearance order), fits one GP each and, with >= 2 activities, the
/// one-vs-all SVM on all frames (folds grouped by sequence when sequences are given). `metadata` is
/// copied into the model. Throws InvalidArgument for unusable data before any fit (no frames, sizes, NaN,
/// |x| > Standardizer::kMaxMagnitude, a constant feature, an activity whose frames are all identical, < 2
/// frames); GP numerical failures propagate as NumericalError naming the activity.
TrainResult train_model(const TrainingFrames& frames, const ModelMetadata& metadata,
                        const TrainOptions& options, const ProgressFn& progress = {});

/// Evenly spaced row indices: `keep` of `n` (all when keep <= 0 or keep >= n).
std::vector<Eigen::Index> even_subsample(Eigen::Index n, Eigen::Index keep);

/// JSON of the training report (θ in the standardised input space, normalisation, NLL, iterations,
/// times, SVM grid, chosen (C, γ), support-vector counts).
nlohmann::json report_to_json(const TrainReport& report);

/// A plain-text summary table (one row per activity, then the classifier), for terminals.
std::string summary_table(const TrainReport& report);

}  // namespace imupose::train
