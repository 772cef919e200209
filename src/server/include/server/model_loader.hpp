// The production EstimatorLoader: reads a model file (model_file.hpp) and wraps imupose::Estimator
// (SVM -> activity window -> blended GP, Eq. 6-7) behind server::FrameEstimator.
#pragma once

#include "server/frame_estimator.hpp"

namespace imupose::server {

/// Loads `path` and returns the estimator; throws FormatError naming the file when it is missing,
/// corrupt, or not usable by the daemon.
/// `variance`: compute the blended predictive variance per frame (pose_t.variance; O(M^2) per active GP
/// against O(M d + M D) for the mean). The daemon's default is on.
/// `joint_variance`: one variance per joint when the model has per-joint factors (else the shared one).
std::unique_ptr<FrameEstimator> load_model_estimator(const std::string& path, bool variance,
                                                     bool joint_variance = true);
inline std::unique_ptr<FrameEstimator> load_model_estimator(const std::string& path) {
  return load_model_estimator(path, true);
}

}  // namespace imupose::server
