// The fitting every experiment shares (Section 3.1): gather a fold's training frames, fit the GP (θ by
// marginal likelihood on the training fold only) and, on the same frames, the baselines (mean pose,
// 1-NN in standardised sensor space, ridge with λ by cross-validation over training takes), then
// predict the held-out frames.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

#include "dataset/dataset.hpp"
#include "eval/error_cell.hpp"
#include "eval/study_options.hpp"
#include "imupose/learn/gp_model.hpp"
#include "imupose/learn/gp_training.hpp"

namespace imupose::eval {

/// Training frames of a fold: features (columns chosen), joint angles, and the take of every row.
struct TrainSet {
  Eigen::MatrixXd x, y;
  std::vector<int> groups;  ///< take index per row (ridge's and the SVM's CV folds are by take)
};

/// Stacks the frames of `takes` (feature columns `cols`, all when empty), keeping at most `cap` evenly
/// spaced rows (dataset::even_subsample).
TrainSet gather_frames(const dataset::Dataset& d, const std::vector<int>& takes, const std::vector<int>& cols,
                       int cap);

/// The study's GP options: the paper's isotropic kernel, or ARD.
GpTrainOptions gp_train_options(const StudyOptions& o);

/// One training set's fits and their predictions of the test matrices.
struct MethodFits {
  GpModel gp;                                      ///< kept for the Estimator (combined sequences)
  std::vector<std::vector<Eigen::MatrixXd>> pred;  ///< [method][test]: N×D; baselines may have fewer
  double gp_seconds = 0;
  Eigen::Index train_frames = 0;
};

/// Fits the GP on `train` and predicts every matrix of `tests` (N×d); with `baselines`, also fits the
/// three baselines and predicts the first `baseline_tests` of them.
MethodFits fit_methods(const std::string& label, const TrainSet& train,
                       const std::vector<Eigen::MatrixXd>& tests, const StudyOptions& o, bool baselines,
                       std::size_t baseline_tests = std::string::npos);

}  // namespace imupose::eval
