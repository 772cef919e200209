// Activity weights over a whole recorded sequence, for the offline evaluation of Section 3.4. Batch
// drivers of the header library's streaming ActivityWindow (the paper's Eq. 7 histogram, λn/w) and
// HmmFilter (causal forward filter, sticky transitions, Platt emissions), so the study measures exactly
// what the Estimator in posepredict and poseserver does, including the window's tie rule (a tie goes to
// the newest frame's class) and the HMM's emission floor. Causal: frame i uses frames ≤ i only.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace imupose::eval {

/// Weights (frames × n) and the weighted argmax class per frame.
struct SequenceWeights {
  Eigen::MatrixXd weights;
  std::vector<int> argmax;
};

/// Row i = histogram of classes[max(0, i−w+1) .. i] divided by its length (ActivityWindow, w frames);
/// argmax = ActivityWindow::argmax(). Throws InvalidArgument for a class outside [0, n).
SequenceWeights window_weights(const std::vector<int>& classes, int n_classes, int window);

/// Row i = P(activity | p_0..p_i) (HmmFilter with P(stay) = `stay`, the WindowSettings emission floor);
/// `prob` frames × n, rows are class probabilities.
SequenceWeights hmm_weights(const Eigen::MatrixXd& prob, double stay);

}  // namespace imupose::eval
