// Pose error metric of the paper (Eq. 8): per frame, the mean over the D joint-angle dofs of the
// absolute difference between estimated and true angle, in degrees,
//
//     e_t = (1/D) * sum_d | wrap(y_hat_td - y_td) |,    wrap to (-180, 180],
//
// and its mean over frames. Wrapping makes the metric independent of the 2*pi offsets that
// unwrapping over time leaves in the angle trajectories (an estimate of 359 deg for a true 1 deg
// is a 2 deg error). Fig. 6a additionally splits the error by chain group (arms, legs, torso):
// per group, the mean over the group's dofs, averaged over frames.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "imupose/motion/body_model.hpp"

namespace imupose {

/// Absolute wrapped differences in degrees, frames x dofs; inputs in radians (frames x dofs).
inline Eigen::MatrixXd abs_angle_errors_deg(const Eigen::Ref<const Eigen::MatrixXd>& estimated,
                                            const Eigen::Ref<const Eigen::MatrixXd>& truth) {
  if (estimated.rows() != truth.rows() || estimated.cols() != truth.cols()) {
    throw InvalidArgument("pose error: estimated is " + std::to_string(estimated.rows()) + "x" +
                          std::to_string(estimated.cols()) + " but truth is " + std::to_string(truth.rows()) +
                          "x" + std::to_string(truth.cols()));
  }
  Eigen::MatrixXd e(estimated.rows(), estimated.cols());
  for (Eigen::Index r = 0; r < e.rows(); ++r) {
    for (Eigen::Index c = 0; c < e.cols(); ++c) {
      e(r, c) = std::abs(rad_to_deg(wrap_angle(estimated(r, c) - truth(r, c))));
    }
  }
  return e;
}

/// Eq. 8 per frame (degrees): mean over dofs of the wrapped absolute difference.
inline Eigen::VectorXd frame_errors_deg(const Eigen::Ref<const Eigen::MatrixXd>& estimated,
                                        const Eigen::Ref<const Eigen::MatrixXd>& truth) {
  if (estimated.cols() == 0) throw InvalidArgument("pose error: no dofs");
  return abs_angle_errors_deg(estimated, truth).rowwise().mean();
}

/// Mean of Eq. 8 over frames (degrees).
inline double mean_pose_error_deg(const Eigen::Ref<const Eigen::MatrixXd>& estimated,
                                  const Eigen::Ref<const Eigen::MatrixXd>& truth) {
  if (estimated.rows() == 0) throw InvalidArgument("pose error: no frames");
  return frame_errors_deg(estimated, truth).mean();
}

struct PoseErrorReport {
  Eigen::VectorXd per_frame_deg;          ///< Eq. 8, one value per frame
  Eigen::VectorXd per_dof_deg;            ///< mean over frames, one value per dof
  double mean_deg = 0.0;                  ///< mean of per_frame_deg
  std::array<double, 3> per_group_deg{};  ///< indexed by ChainGroup (torso, arms, legs); NaN if empty
  std::array<double, 5> per_chain_deg{};  ///< indexed by Chain; NaN if the chain has no dof

  double group(ChainGroup g) const noexcept { return per_group_deg[static_cast<std::size_t>(g)]; }
  double chain(Chain c) const noexcept { return per_chain_deg[static_cast<std::size_t>(c)]; }
};

/// Full report; `dof_chains[d]` is the chain of dof d (BodyModel::dof_chains()).
inline PoseErrorReport pose_error(const Eigen::Ref<const Eigen::MatrixXd>& estimated,
                                  const Eigen::Ref<const Eigen::MatrixXd>& truth,
                                  const std::vector<Chain>& dof_chains) {
  if (static_cast<Eigen::Index>(dof_chains.size()) != truth.cols()) {
    throw InvalidArgument("pose error: " + std::to_string(dof_chains.size()) + " dof chains for " +
                          std::to_string(truth.cols()) + " dofs");
  }
  if (truth.rows() == 0 || truth.cols() == 0) throw InvalidArgument("pose error: no frames or no dofs");
  const Eigen::MatrixXd e = abs_angle_errors_deg(estimated, truth);
  PoseErrorReport rep;
  rep.per_frame_deg = e.rowwise().mean();
  rep.per_dof_deg = e.colwise().mean().transpose();
  rep.mean_deg = rep.per_frame_deg.mean();
  std::array<double, 3> gsum{};
  std::array<int, 3> gn{};
  std::array<double, 5> csum{};
  std::array<int, 5> cn{};
  for (std::size_t d = 0; d < dof_chains.size(); ++d) {
    const auto g = static_cast<std::size_t>(chain_group(dof_chains[d]));
    const auto c = static_cast<std::size_t>(dof_chains[d]);
    gsum[g] += rep.per_dof_deg[static_cast<Eigen::Index>(d)];
    ++gn[g];
    csum[c] += rep.per_dof_deg[static_cast<Eigen::Index>(d)];
    ++cn[c];
  }
  // Mean over frames of the per-frame group mean equals the mean of the group's per-dof means.
  for (std::size_t g = 0; g < 3; ++g) rep.per_group_deg[g] = gn[g] ? gsum[g] / gn[g] : std::nan("");
  for (std::size_t c = 0; c < 5; ++c) rep.per_chain_deg[c] = cn[c] ? csum[c] / cn[c] : std::nan("");
  return rep;
}

}  // namespace imupose
