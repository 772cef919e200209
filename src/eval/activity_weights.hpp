// Activity weights over a whole recorded sequence, for the offline evaluation of Section 3.4:
//   window_weights: the paper's histogram of the last w frame classes, λn/w (Eq. 7);
//   hmm_weights:    a causal HMM forward filter with a sticky transition matrix (stay probability on the
//                   diagonal, the rest spread evenly) and the SVM's Platt probabilities as emissions.
// Batch forms over a recorded sequence (poseeval); the daemon uses the streaming ActivityWindow /
// HmmFilter of the header library. Both are causal: frame i uses frames ≤ i only.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace imupose::eval {

/// frames × n weights; row i = histogram of classes[max(0, i−w+1) .. i] divided by its length.
Eigen::MatrixXd window_weights(const std::vector<int>& classes, int n_classes, int window);

/// frames × n posterior P(activity_i | p_0..p_i); `prob` frames × n, rows are class probabilities.
Eigen::MatrixXd hmm_weights(const Eigen::MatrixXd& prob, double stay);

}  // namespace imupose::eval
