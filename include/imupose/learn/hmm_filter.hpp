// Causal HMM forward filter over activities: per-frame activity weights without the window's lag.
//
// The 15-frame histogram of Eq. 7 lags every activity switch by about half a window (7 frames), which on
// short takes costs more than the smoothing gains. A hidden Markov model with a sticky transition matrix
// smooths just as well against isolated misclassifications but switches as soon as the evidence turns:
//
//     predict:  pi_j  = sum_i alpha_{t-1}(i) A_ij
//     update:   alpha_t(j) ∝ pi_j * e_t(j)
//
// with A_ii = stay and A_ij = (1 - stay) / (N - 1) for i != j (then the prediction is O(N):
// pi_j = stay alpha_j + (1 - stay)/(N - 1) (1 - alpha_j)), or any row-stochastic A given explicitly.
// The emission e_t(j) is the SVM's Platt probability of class j (SvmModel::probabilities), floored so
// that one overconfident frame cannot zero a state for good. Using a posterior P(j | x) as emission
// p(x | j) assumes equal class priors (the one-vs-all sigmoids carry no prior). Without Platt
// probabilities, a hard emission is used: `hard_confidence` for the SVM's class, the rest shared.
//
// alpha_0 is uniform, so the first frame's weights are its (floored, normalised) emission. Everything
// is allocation-free after construction.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "imupose/core/error.hpp"

namespace imupose {

class HmmFilter {
 public:
  /// Sticky chain with P(stay) = `stay` in (0, 1); emissions floored at `emission_floor` in (0, 1).
  HmmFilter(Eigen::Index num_classes, double stay, double emission_floor = 1e-3)
      : n_(num_classes), stay_(stay), floor_(emission_floor) {
    if (num_classes < 1) throw InvalidArgument("HmmFilter: needs >= 1 class");
    if (!(stay > 0 && stay < 1) && num_classes > 1)
      throw InvalidArgument("HmmFilter: stay must be in (0, 1)");
    check_floor();
    allocate();
  }

  /// Explicit row-stochastic transition matrix (rows: from, cols: to), N x N.
  HmmFilter(const Eigen::Ref<const Eigen::MatrixXd>& transition, double emission_floor = 1e-3)
      : n_(transition.rows()), floor_(emission_floor), transition_(transition) {
    if (n_ < 1 || transition.cols() != n_)
      throw InvalidArgument("HmmFilter: transition matrix is " + std::to_string(transition.rows()) + "x" +
                            std::to_string(transition.cols()) + ", expected square and non-empty");
    if (!transition.allFinite() || (transition.array() < 0).any())
      throw InvalidArgument("HmmFilter: transition probabilities must be finite and >= 0");
    for (Eigen::Index i = 0; i < n_; ++i)
      if (std::abs(transition.row(i).sum() - 1.0) > 1e-9)
        throw InvalidArgument("HmmFilter: transition row " + std::to_string(i) + " sums to " +
                              std::to_string(transition.row(i).sum()) + ", expected 1");
    check_floor();
    allocate();
  }

  /// One frame with class probabilities `p` (size N). Returns the filtered weights. Allocation-free.
  const Eigen::VectorXd& update(const Eigen::Ref<const Eigen::VectorXd>& p) noexcept {
    for (Eigen::Index j = 0; j < n_; ++j)
      emission_(j) = std::isfinite(p(j)) ? std::max(p(j), floor_) : floor_;
    return step();
  }

  /// One frame with only the SVM's hard class: emission `confidence` for `cls`, (1 - confidence)/(N-1)
  /// for the others (then floored). An out-of-range class is a frame without evidence.
  const Eigen::VectorXd& update_class(Eigen::Index cls, double confidence) noexcept {
    const double rest = n_ > 1 ? (1.0 - confidence) / static_cast<double>(n_ - 1) : 1.0;
    for (Eigen::Index j = 0; j < n_; ++j) emission_(j) = std::max(j == cls ? confidence : rest, floor_);
    if (cls < 0 || cls >= n_) emission_.setOnes();
    return step();
  }

  [[nodiscard]] const Eigen::VectorXd& weights() const noexcept { return alpha_; }
  [[nodiscard]] Eigen::Index argmax() const noexcept {
    if (frames_ == 0) return -1;
    Eigen::Index best = 0;
    for (Eigen::Index k = 1; k < n_; ++k)
      if (alpha_(k) > alpha_(best)) best = k;
    return best;
  }
  [[nodiscard]] Eigen::Index num_classes() const noexcept { return n_; }
  [[nodiscard]] std::uint64_t frames() const noexcept { return frames_; }

  void reset() noexcept {
    alpha_.setConstant(1.0 / static_cast<double>(n_));
    frames_ = 0;
  }

 private:
  void check_floor() const {
    if (!(floor_ > 0 && floor_ < 1)) throw InvalidArgument("HmmFilter: emission floor must be in (0, 1)");
  }
  void allocate() {
    alpha_ = Eigen::VectorXd::Constant(n_, 1.0 / static_cast<double>(n_));
    prior_.resize(n_);
    emission_.resize(n_);
  }

  const Eigen::VectorXd& step() noexcept {
    if (transition_.size() > 0) {
      prior_.noalias() = transition_.transpose() * alpha_;
    } else if (n_ > 1) {
      // pi_j = stay alpha_j + off (1 - alpha_j) since alpha sums to 1.
      const double off = (1.0 - stay_) / static_cast<double>(n_ - 1);
      prior_.array() = (stay_ - off) * alpha_.array() + off;
    } else {
      prior_ = alpha_;
    }
    alpha_ = prior_.cwiseProduct(emission_);
    const double s = alpha_.sum();
    // The floor keeps s > 0; guard anyway (e.g. a zero row in an explicit matrix).
    if (s > 0 && std::isfinite(s))
      alpha_ /= s;
    else
      alpha_.setConstant(1.0 / static_cast<double>(n_));
    ++frames_;
    return alpha_;
  }

  Eigen::Index n_;
  double stay_ = 0.0;
  double floor_;
  Eigen::MatrixXd transition_;  // empty: sticky structure
  Eigen::VectorXd alpha_;
  Eigen::VectorXd prior_;
  Eigen::VectorXd emission_;
  std::uint64_t frames_ = 0;
};

}  // namespace imupose
