// Error metrics and classification statistics of the paper's Section 3.
//
// Per-frame pose error = Eq. 8: the mean over the D dofs of |θ̂ − θ| with each difference wrapped to
// (−180°, 180°], in degrees. Per-chain errors are the same mean restricted to one kinematic chain.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "imupose/motion/body_skeleton.hpp"

namespace imupose::eval {

/// Eq. 8 per frame, degrees: rows of pred/truth (radians) → one error per row.
Eigen::VectorXd frame_errors_deg(const Eigen::MatrixXd& pred, const Eigen::MatrixXd& truth);

/// Joint-position errors per frame (cm), the measure the newer IMU pose papers report beside angle
/// errors: the mean distance between predicted and true positions over all segment origins (joint
/// centres), and over the end effectors (the skeleton's End Sites: head, hands, feet). Both poses
/// are placed by `body`'s kinematics (body_skeleton.hpp): root at the origin, no heading, as the
/// angles carry neither. A body without End Sites gives NaN end-effector errors.
struct PositionErrors {
  Eigen::VectorXd joints_cm, end_effectors_cm;
};
PositionErrors frame_position_errors_cm(const BodySkeleton& body, const Eigen::MatrixXd& pred,
                                        const Eigen::MatrixXd& truth);
/// Per-chain Eq. 8, degrees: frames × n_chains (chain of dof j is dof_chain[j]; chains without dofs: NaN).
Eigen::MatrixXd chain_errors_deg(const Eigen::MatrixXd& pred, const Eigen::MatrixXd& truth,
                                 const std::vector<int>& dof_chain, int n_chains);
/// Mean absolute wrapped error per dof over all frames, degrees (D).
Eigen::VectorXd dof_errors_deg(const Eigen::MatrixXd& pred, const Eigen::MatrixXd& truth);

/// Accumulates values (e.g. per-frame errors) for mean ± s.d.
class Stats {
 public:
  void add(double v);
  void add(const Eigen::VectorXd& v);
  void merge(const Stats& other);
  std::size_t count() const { return n_; }
  double mean() const;  ///< NaN when empty
  double sd() const;    ///< population s.d.; NaN when empty

 private:
  std::size_t n_ = 0;
  double sum_ = 0, sum_sq_ = 0;
};

/// Confusion matrix counts[true][pred] with recall/precision per class.
class Confusion {
 public:
  explicit Confusion(std::size_t classes = 0);
  void add(int truth, int predicted);
  void merge(const Confusion& other);
  std::size_t classes() const { return static_cast<std::size_t>(counts_.rows()); }
  const Eigen::MatrixXd& counts() const { return counts_; }
  double total() const;
  double accuracy() const;             ///< NaN when empty
  double recall(std::size_t k) const;  ///< NaN when class k has no frames
  double precision(std::size_t k) const;
  /// counts normalised per row (rows with no frames stay 0).
  Eigen::MatrixXd row_normalised() const;

 private:
  Eigen::MatrixXd counts_;
};

}  // namespace imupose::eval
