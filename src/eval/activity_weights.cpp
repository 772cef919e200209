#include "eval/activity_weights.hpp"

#include "imupose/core/error.hpp"
#include "imupose/learn/activity_window.hpp"
#include "imupose/learn/hmm_filter.hpp"

#include <string>

namespace imupose::eval {

SequenceWeights window_weights(const std::vector<int>& classes, int n_classes, int window) {
  if (n_classes < 1 || window < 1)
    throw InvalidArgument("window_weights: need n_classes >= 1 and window >= 1");
  WindowSettings settings;
  settings.mode = WindowMode::kHistogram;
  settings.frames = window;
  ActivityWindow w(n_classes, settings);
  SequenceWeights out;
  out.weights.resize(static_cast<Eigen::Index>(classes.size()), n_classes);
  out.argmax.reserve(classes.size());
  for (std::size_t i = 0; i < classes.size(); ++i) {
    if (classes[i] < 0 || classes[i] >= n_classes)
      throw InvalidArgument("window_weights: class " + std::to_string(classes[i]) + " out of range");
    w.update(classes[i]);
    out.weights.row(static_cast<Eigen::Index>(i)) = w.weights().transpose();
    out.argmax.push_back(static_cast<int>(w.argmax()));
  }
  return out;
}

SequenceWeights hmm_weights(const Eigen::MatrixXd& prob, double stay) {
  const Eigen::Index n = prob.cols();
  if (n < 1) throw InvalidArgument("hmm_weights: no classes");
  if (n > 1 && !(stay > 0 && stay < 1))
    throw InvalidArgument("hmm_weights: stay probability must be in (0, 1)");
  HmmFilter f(n, stay, WindowSettings{}.hmm_emission_floor);
  SequenceWeights out;
  out.weights.resize(prob.rows(), n);
  out.argmax.reserve(static_cast<std::size_t>(prob.rows()));
  for (Eigen::Index i = 0; i < prob.rows(); ++i) {
    out.weights.row(i) = f.update(prob.row(i).transpose()).transpose();
    out.argmax.push_back(static_cast<int>(f.argmax()));
  }
  return out;
}

}  // namespace imupose::eval
