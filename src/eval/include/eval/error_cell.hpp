// Accumulated errors of one cell of folds: per method the Eq. 8 errors of every test frame, and for the
// GP also per kinematic chain and per dof, its training time and training-set size. Folds run in
// parallel, each into its own ErrorCell; merge() adds them up in a fixed order, so the numbers do not
// depend on the thread count.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "dataset/dataset.hpp"
#include "eval/metrics.hpp"
#include "eval/summaries.hpp"

namespace imupose::eval {

/// The GP and the baselines every experiment runs on the same folds (imupose/learn/baselines.hpp).
enum Method : int { kGp = 0, kMeanPose, kNearest, kRidge, kMethods };

class ErrorCell {
 public:
  ErrorCell() = default;
  /// Sized for the chains and dofs of `d`.
  explicit ErrorCell(const dataset::Dataset& d);

  /// Eq. 8 errors of `pred` against `truth` (frames × D, radians) for `method`; the GP's also per chain
  /// and per dof.
  void add_errors(Method method, const Eigen::MatrixXd& pred, const Eigen::MatrixXd& truth,
                  const dataset::Dataset& d);
  /// One GP fit of this cell: its training time and training frames.
  void add_fit(double gp_seconds, Eigen::Index train_frames);
  void merge(const ErrorCell& other);

  [[nodiscard]] const Stats& method(Method m) const { return method_[m]; }
  [[nodiscard]] const Stats& gp_seconds() const { return gp_seconds_; }
  [[nodiscard]] const Stats& train_frames() const { return train_frames_; }
  /// Mean GP error per dof over all test frames, degrees (NaN without frames).
  [[nodiscard]] Eigen::VectorXd dof_means() const;
  /// The report's form: methods with frames, GP / mean pose, chains by the names of `d`.
  [[nodiscard]] CellSummary summary(const dataset::Dataset& d) const;

 private:
  Stats method_[kMethods];
  std::vector<Stats> chains_;
  Stats gp_seconds_;
  Stats train_frames_;
  Eigen::VectorXd dof_sum_;  // sum over test frames of the per-dof GP errors (frames × mean)
  double dof_frames_ = 0;
};

}  // namespace imupose::eval
