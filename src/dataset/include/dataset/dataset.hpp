// poseeval's in-memory data: per take, the sensor features X (frames × d, with the noise model applied)
// and the joint angles Y (frames × D, radians, unwrapped), plus what the metrics need (dof names, which
// kinematic chain each dof belongs to). Experiments select takes and feature columns from a Dataset;
// they never touch files.
#pragma once

#include <Eigen/Core>

#include "imupose/motion/body_skeleton.hpp"

#include <string>
#include <vector>

namespace imupose::dataset {

struct Take {
  std::string actor;      ///< person (Bandai: style; CMU: subject)
  std::string activity;   ///< activity label
  std::string name;       ///< file stem, for messages and plots
  int order = 0;          ///< chronological index within (actor, activity), 0-based
  double frame_rate = 0;  ///< Hz
  Eigen::MatrixXd x;      ///< frames × d features
  Eigen::MatrixXd y;      ///< frames × D joint angles, radians
  BodySkeleton body;      ///< the performer's skeleton (joint positions of y)
};

struct Dataset {
  std::string name;                        ///< e.g. "bandai-namco-2", "cmu-walking"
  std::vector<std::string> feature_names;  ///< "<site>.<component>" (d)
  std::vector<std::string> dof_names;      ///< D
  std::vector<int> dof_chain;              ///< chain index per dof (D)
  std::vector<std::string> chain_names;    ///< e.g. torso, left arm, ...
  std::vector<Take> takes;

  std::vector<std::string> actors() const;      ///< in first-seen order
  std::vector<std::string> activities() const;  ///< in first-seen order
  /// Indices of the takes of (actor, activity) sorted by Take::order.
  std::vector<int> takes_of(const std::string& actor, const std::string& activity) const;
};

/// Columns of the features whose name starts with "<site>." for one of `sites` (in feature order).
/// Throws InvalidArgument when a site contributes no column.
std::vector<int> feature_columns(const Dataset& data, const std::vector<std::string>& sites);

/// Copy of the rows of `m` (all columns when `cols` is empty).
Eigen::MatrixXd select_columns(const Eigen::MatrixXd& m, const std::vector<int>& cols);

/// Evenly spaced indices 0..n-1 keeping at most `cap` (all when cap <= 0 or n <= cap); deterministic.
std::vector<Eigen::Index> even_subsample(Eigen::Index n, Eigen::Index cap);

}  // namespace imupose::dataset
