#include "eval/activity_weights.hpp"

#include <imupose/error.hpp>

#include <algorithm>
#include <string>

namespace imupose::eval {

Eigen::MatrixXd window_weights(const std::vector<int>& classes, int n_classes, int window) {
  if (n_classes < 1 || window < 1)
    throw InvalidArgument("window_weights: need n_classes >= 1 and window >= 1");
  const auto frames = static_cast<Eigen::Index>(classes.size());
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(frames, n_classes);
  Eigen::VectorXd hist = Eigen::VectorXd::Zero(n_classes);
  for (Eigen::Index i = 0; i < frames; ++i) {
    const int c = classes[static_cast<std::size_t>(i)];
    if (c < 0 || c >= n_classes)
      throw InvalidArgument("window_weights: class " + std::to_string(c) + " out of range");
    hist(c) += 1;
    if (i >= window) hist(classes[static_cast<std::size_t>(i - window)]) -= 1;
    // Until the window is full the histogram covers the frames seen so far (no zero weights at start).
    w.row(i) = hist.transpose() / static_cast<double>(std::min<Eigen::Index>(i + 1, window));
  }
  return w;
}

Eigen::MatrixXd hmm_weights(const Eigen::MatrixXd& prob, double stay) {
  const Eigen::Index n = prob.cols();
  if (n < 1) throw InvalidArgument("hmm_weights: no classes");
  if (!(stay >= 0 && stay <= 1)) throw InvalidArgument("hmm_weights: stay probability must be in [0, 1]");
  const double move = n > 1 ? (1 - stay) / static_cast<double>(n - 1) : 0.0;
  Eigen::MatrixXd out(prob.rows(), n);
  Eigen::VectorXd belief = Eigen::VectorXd::Constant(n, 1.0 / static_cast<double>(n));
  for (Eigen::Index i = 0; i < prob.rows(); ++i) {
    // predict: b' = Tᵀ b with T = stay on the diagonal, move elsewhere (Σ b = 1)
    Eigen::VectorXd pred = (stay - move) * belief.array() + move;
    // update with the emission; floor keeps a class recoverable after a confident miss
    pred.array() *= prob.row(i).transpose().array().max(1e-6);
    const double s = pred.sum();
    belief = s > 0 ? Eigen::VectorXd(pred / s) : Eigen::VectorXd::Constant(n, 1.0 / static_cast<double>(n));
    out.row(i) = belief.transpose();
  }
  return out;
}

}  // namespace imupose::eval
