// The per-stream pose estimator (paper Eq. 7): SVM frame class -> activity weights -> blend of the
// activity GPs' predictive means,
//
//     y(x) = sum_n w_n * ytilde_n(x),   ytilde_n = GP_n mean (Eq. 6),
//
// where w_n = lambda_n / w is the share of activity n in the window of the last w frames (the paper's
// histogram), or the frame's own class (mode "frame"), or the causal HMM filter's posterior (mode
// "hmm", hmm_filter.hpp). Weights below WindowSettings::prune_below are dropped and the rest
// renormalised, and only GPs with a non-zero weight are evaluated: with the histogram usually one,
// two around an activity switch.
//
// Per-frame variance (optional, EstimatorOptions::variance): sum_n w_n sigma_n^2(x), the weighted GP
// predictive variances (Eq. 4). It is O(M^2) per evaluated GP (a triangular solve) against O(M d + M D)
// for the mean, so it is off by default on the real-time path. Where the AVX2 solve is used (portable
// x86-64 build, detail/lower_solve.hpp) the Estimator keeps a cache-line-packed copy of each GP's L for
// it (M²/2 doubles per GP more memory, the same results). The GP means and the SVM's decision values run
// on packed copies of the models' inputs and coefficients that their scratch and workspace hold
// (detail/kernel_expansion.hpp; about (d + D + 1)·M doubles per GP).
//
// Per-joint variance (EstimatorOptions::joint_variance, when the model has JointUncertainty factors,
// joint_uncertainty.hpp): GP n's variance of joint j is s_nj sigma_n^2(x), blended over the activities
// as the variance of the mixture that Eq. 7's mean is the mean of (JointVarianceBlend::kMixture),
//
//     sigma_j^2(x) = sum_n w_n (s_nj sigma_n^2(x) + mu_nj^2) - mu_j^2,   mu_j = sum_n w_n mu_nj,
//
// so disagreeing activity models (around a switch) widen it, or as sum_n w_n s_nj sigma_n^2
// (kWeighted). It costs O(D) per evaluated GP beyond the shared variance's solve.
//
// One Estimator per stream: it owns the window state. Construction validates everything and allocates
// all buffers; update() is noexcept and allocation-free. reset() restarts the window (e.g. where the
// `sequence` column of a CSV changes).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "imupose/core/error.hpp"
#include "imupose/learn/activity_window.hpp"
#include "imupose/learn/gp_model.hpp"
#include "imupose/learn/hmm_filter.hpp"
#include "imupose/learn/joint_uncertainty.hpp"
#include "imupose/learn/svm_model.hpp"
#include "imupose/model/model.hpp"

namespace imupose {

/// How the per-joint variances of the activity GPs are blended (see the file comment).
enum class JointVarianceBlend : std::uint8_t {
  kMixture,   ///< variance of the Eq. 7 mixture: sum w (s sigma^2 + mu^2) - mean^2
  kWeighted,  ///< sum w s sigma^2
};

struct EstimatorOptions {
  bool variance = false;  ///< compute the blended predictive variance per frame (O(M^2) per active GP)
  VarianceKind variance_kind = VarianceKind::kObservation;
  /// With `variance`: a variance per joint when the model has per-joint factors (joint_variance());
  /// false keeps only the shared variance of Eq. 4 (variance()), as models without factors give.
  bool joint_variance = true;
  JointVarianceBlend joint_blend = JointVarianceBlend::kMixture;
};

class Estimator {
 public:
  /// `activities`: one GP per activity (same input/output dimensions). `classifier`: required when
  /// there is more than one activity; each of its classes must name one of the GPs (any order) and
  /// its input dimension must equal the GPs'. With a single GP and no classifier the weight is always 1.
  /// HMM mode uses Platt probabilities when the classifier has them, else a hard emission.
  /// `uncertainty`: per-joint variance factors, one entry per GP (by name); none: shared variance only.
  Estimator(std::vector<GpModel> activities, std::optional<SvmModel> classifier,
            const WindowSettings& settings = {}, const EstimatorOptions& options = {},
            const std::optional<JointUncertainty>& uncertainty = std::nullopt)
      : gps_(std::move(activities)),
        svm_(std::move(classifier)),
        settings_(settings),
        options_(options),
        window_(std::max<Eigen::Index>(1, static_cast<Eigen::Index>(gps_.size())), settings),
        hmm_(std::max<Eigen::Index>(1, static_cast<Eigen::Index>(gps_.size())), settings.hmm_stay,
             settings.hmm_emission_floor) {
    if (gps_.empty()) throw InvalidArgument("Estimator: no activity GP");
    const Eigen::Index n = static_cast<Eigen::Index>(gps_.size());
    for (const GpModel& g : gps_) {
      g.validate();
      if (g.input_dim() != gps_.front().input_dim() || g.output_dim() != gps_.front().output_dim())
        throw InvalidArgument(
            "Estimator: activity '" + g.activity + "' has " + std::to_string(g.input_dim()) + " inputs / " +
            std::to_string(g.output_dim()) + " outputs, '" + gps_.front().activity + "' has " +
            std::to_string(gps_.front().input_dim()) + " / " + std::to_string(gps_.front().output_dim()));
      names_.push_back(g.activity);
    }
    settings_.validate();
    if (svm_) {
      svm_->validate();
      if (svm_->dim() != input_dim())
        throw InvalidArgument("Estimator: classifier takes " + std::to_string(svm_->dim()) +
                              " features, the GPs " + std::to_string(input_dim()));
      if (svm_->num_classes() != n)
        throw InvalidArgument("Estimator: classifier has " + std::to_string(svm_->num_classes()) +
                              " classes, the model " + std::to_string(n) + " activity GPs");
      class_to_gp_.assign(static_cast<std::size_t>(n), -1);
      for (Eigen::Index k = 0; k < n; ++k) {
        const std::string& name = svm_->class_names[static_cast<std::size_t>(k)];
        for (Eigen::Index g = 0; g < n; ++g)
          if (names_[static_cast<std::size_t>(g)] == name) class_to_gp_[static_cast<std::size_t>(k)] = g;
        if (class_to_gp_[static_cast<std::size_t>(k)] < 0)
          throw InvalidArgument("Estimator: classifier class '" + name + "' has no activity GP");
      }
      ws_ = svm_->workspace();
      probabilities_svm_.resize(n);
      probabilities_.resize(n);
    } else if (n > 1) {
      throw InvalidArgument("Estimator: " + std::to_string(n) + " activity GPs need an activity classifier");
    }
    for (const GpModel& g : gps_) {
      scratch_.emplace_back(g);
      // The GPs are this Estimator's own, never changed: a packed copy of L stays valid (shared by
      // copies of the Estimator, which copy the same GPs).
      if (detail::packed_lower_solve_available())
        scratch_.back().packed_factor = std::make_shared<const detail::PackedLowerFactor>(g.chol_lower);
    }
    if (uncertainty) {
      uncertainty->validate(names_, output_dim());
      joint_factors_.resize(output_dim(), n);
      for (Eigen::Index g = 0; g < n; ++g)
        joint_factors_.col(g) = uncertainty->at(names_[static_cast<std::size_t>(g)]).factor();
    }
    joint_variance_ = Eigen::VectorXd::Zero(output_dim());
    second_moment_ = Eigen::VectorXd::Zero(output_dim());
    mean_ = Eigen::VectorXd::Zero(output_dim());
    gp_mean_ = Eigen::VectorXd::Zero(output_dim());
    weights_ = Eigen::VectorXd::Zero(n);
    raw_weights_ = Eigen::VectorXd::Zero(n);
    decision_ = Eigen::VectorXd::Zero(n);
  }

  /// From a loaded model (model_file.hpp): its GPs, classifier and window settings (WindowSettings{}
  /// when the file has none). The Estimator keeps its own copy, so `model` may go away.
  explicit Estimator(const Model& model, const EstimatorOptions& options = {})
      : Estimator(model.activities, model.classifier, model.window.value_or(WindowSettings{}), options,
                  model.uncertainty) {}

  /// One raw frame (d features) at time `utime_us` (used by a time window). Returns false and changes
  /// nothing when x has the wrong size or is not finite. noexcept, allocation-free.
  bool update(const Eigen::Ref<const Eigen::VectorXd>& x, std::int64_t utime_us = 0) noexcept {
    if (x.size() != input_dim() || !x.allFinite()) return false;
    const Eigen::Index n = num_activities();
    if (!svm_) {
      frame_class_ = 0;
      raw_weights_(0) = 1.0;
    } else {
      svm_->decision_values(x, ws_, ws_.decision);
      // Classes in GP order.
      for (Eigen::Index k = 0; k < n; ++k)
        decision_(class_to_gp_[static_cast<std::size_t>(k)]) = ws_.decision(k);
      frame_class_ = SvmModel::argmax(decision_);
      const bool have_p = svm_->has_probability();
      if (have_p) {
        svm_->probabilities(ws_.decision, probabilities_svm_);
        for (Eigen::Index k = 0; k < n; ++k)
          probabilities_(class_to_gp_[static_cast<std::size_t>(k)]) = probabilities_svm_(k);
      }
      switch (settings_.mode) {
        case WindowMode::kFrame:
          if (have_p && settings_.probability_weighted) {
            raw_weights_ = probabilities_;
          } else {
            raw_weights_.setZero();
            raw_weights_(frame_class_) = 1.0;
          }
          break;
        case WindowMode::kHistogram:
          if (have_p && settings_.probability_weighted)
            window_.update_probabilities(probabilities_, utime_us);
          else
            window_.update(frame_class_, utime_us);
          raw_weights_ = window_.weights();
          break;
        case WindowMode::kHmm:
          raw_weights_ = have_p ? hmm_.update(probabilities_)
                                : hmm_.update_class(frame_class_, settings_.hmm_hard_confidence);
          break;
      }
    }
    prune();
    // Eq. 7: blend the predictive means of the activities with non-zero weight.
    mean_.setZero();
    variance_ = 0.0;
    evaluated_ = 0;
    const bool per_joint = has_joint_variance();
    if (per_joint) start_joint_variance();
    for (Eigen::Index g = 0; g < n; ++g) {
      const double w = weights_(g);
      if (w == 0.0) continue;
      double var = 0.0;
      predict_frame(gps_[static_cast<std::size_t>(g)], x, gp_mean_, scratch_[static_cast<std::size_t>(g)],
                    options_.variance ? &var : nullptr, options_.variance_kind);
      mean_ += w * gp_mean_;
      variance_ += w * var;
      if (per_joint) add_joint_variance(g, w, var);
      ++evaluated_;
    }
    if (per_joint) finish_joint_variance();
    ++frames_;
    return true;
  }

  /// Blended pose (D), Eq. 7.
  [[nodiscard]] const Eigen::VectorXd& mean() const noexcept { return mean_; }
  /// sum_n w_n sigma_n^2 when EstimatorOptions::variance, else 0.
  [[nodiscard]] double variance() const noexcept { return variance_; }
  /// Whether update() computes a variance per joint: variance and joint_variance on, model with factors.
  [[nodiscard]] bool has_joint_variance() const noexcept {
    return options_.variance && options_.joint_variance && joint_factors_.size() > 0;
  }
  /// Blended per-joint predictive variance (D, rad^2) when has_joint_variance(), else zeros.
  [[nodiscard]] const Eigen::VectorXd& joint_variance() const noexcept { return joint_variance_; }
  /// One number for the frame's blended predictive uncertainty (rad): the RMS over joints of the
  /// per-joint sigma, sqrt(mean_j sigma_j^2), with has_joint_variance(); else sqrt(variance()).
  [[nodiscard]] double uncertainty() const noexcept {
    return has_joint_variance() ? std::sqrt(joint_variance_.mean()) : std::sqrt(variance_);
  }
  /// Per-joint factors s_nj (D x activities, GP order); empty without them.
  [[nodiscard]] const Eigen::MatrixXd& joint_factors() const noexcept { return joint_factors_; }
  /// Activity weights used for the blend (GP order, sum 1, pruned).
  [[nodiscard]] const Eigen::VectorXd& weights() const noexcept { return weights_; }
  /// Weights before pruning: the window histogram, the HMM posterior or the frame's one-hot/probabilities.
  [[nodiscard]] const Eigen::VectorXd& raw_weights() const noexcept { return raw_weights_; }
  /// SVM class of the last frame (GP index), -1 before the first frame.
  [[nodiscard]] Eigen::Index frame_class() const noexcept { return frame_class_; }
  /// Activity with the largest weight (the window's argmax), -1 before the first frame.
  [[nodiscard]] Eigen::Index window_class() const noexcept { return window_class_; }
  /// SVM decision values of the last frame (GP order); zeros without a classifier.
  [[nodiscard]] const Eigen::VectorXd& decision_values() const noexcept { return decision_; }
  /// Platt probabilities of the last frame (GP order); empty without a probability model.
  [[nodiscard]] const Eigen::VectorXd& probabilities() const noexcept { return probabilities_; }
  /// GPs evaluated for the last frame.
  [[nodiscard]] int evaluated_models() const noexcept { return evaluated_; }
  [[nodiscard]] std::uint64_t frames() const noexcept { return frames_; }

  [[nodiscard]] Eigen::Index num_activities() const noexcept {
    return static_cast<Eigen::Index>(gps_.size());
  }
  [[nodiscard]] Eigen::Index input_dim() const noexcept { return gps_.front().input_dim(); }
  [[nodiscard]] Eigen::Index output_dim() const noexcept { return gps_.front().output_dim(); }
  [[nodiscard]] const std::vector<std::string>& activity_names() const noexcept { return names_; }
  [[nodiscard]] const WindowSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] const std::vector<GpModel>& activities() const noexcept { return gps_; }
  [[nodiscard]] const std::optional<SvmModel>& classifier() const noexcept { return svm_; }
  [[nodiscard]] const EstimatorOptions& options() const noexcept { return options_; }
  /// Turns the per-frame variance on or off from the next update() (off: variance() reads 0 and the
  /// O(M^2) solve per GP is skipped). Allocation-free; the scratch already fits.
  void set_variance(bool on) noexcept {
    options_.variance = on;
    if (!on) {
      variance_ = 0.0;
      joint_variance_.setZero();
    }
  }

  /// Per-joint variance on or off from the next update() (has_joint_variance()); allocation-free.
  void set_joint_variance(bool on) noexcept {
    options_.joint_variance = on;
    if (!on) joint_variance_.setZero();
  }

  /// Restarts the window/HMM (new stream or sequence); outputs are zeroed.
  void reset() noexcept {
    window_.reset();
    hmm_.reset();
    mean_.setZero();
    weights_.setZero();
    raw_weights_.setZero();
    decision_.setZero();
    variance_ = 0.0;
    joint_variance_.setZero();
    frame_class_ = window_class_ = -1;
    evaluated_ = 0;
  }

 private:
  // The per-joint blend, apart from the means' loop it is fed from (file comment).
  void start_joint_variance() noexcept {
    joint_variance_.setZero();
    if (options_.joint_blend == JointVarianceBlend::kMixture) second_moment_.setZero();
  }
  void add_joint_variance(Eigen::Index g, double w, double var) noexcept {
    joint_variance_ += (w * var) * joint_factors_.col(g);
    if (options_.joint_blend == JointVarianceBlend::kMixture) second_moment_ += w * gp_mean_.cwiseAbs2();
  }
  void finish_joint_variance() noexcept {
    if (options_.joint_blend != JointVarianceBlend::kMixture) return;
    // sum w mu^2 - mean^2 >= 0 (Jensen); rounding may leave a tiny negative, hence the floor.
    joint_variance_.array() += (second_moment_ - mean_.cwiseAbs2()).array().max(0.0);
  }

  void prune() noexcept {
    const Eigen::Index n = num_activities();
    Eigen::Index best = 0;
    for (Eigen::Index g = 1; g < n; ++g)
      if (raw_weights_(g) > raw_weights_(best)) best = g;
    // The histogram's own tie rule (newest frame's class) decides its argmax.
    window_class_ =
        settings_.mode == WindowMode::kHistogram && svm_ && window_.argmax() >= 0 ? window_.argmax() : best;
    double sum = 0.0;
    for (Eigen::Index g = 0; g < n; ++g) {
      weights_(g) = raw_weights_(g) >= settings_.prune_below ? raw_weights_(g) : 0.0;
      sum += weights_(g);
    }
    if (sum > 0.0) {
      weights_ /= sum;
    } else {
      weights_.setZero();
      weights_(window_class_) = 1.0;
    }
  }

  std::vector<GpModel> gps_;
  std::optional<SvmModel> svm_;
  WindowSettings settings_;
  EstimatorOptions options_;
  ActivityWindow window_;
  HmmFilter hmm_;
  std::vector<std::string> names_;
  std::vector<Eigen::Index> class_to_gp_;
  SvmWorkspace ws_;
  std::vector<GpScratch> scratch_;
  Eigen::VectorXd probabilities_svm_;  // SVM class order
  Eigen::VectorXd probabilities_;      // GP order
  Eigen::VectorXd decision_;
  Eigen::VectorXd raw_weights_;
  Eigen::VectorXd weights_;
  Eigen::VectorXd mean_;
  Eigen::VectorXd gp_mean_;
  double variance_ = 0.0;
  Eigen::MatrixXd joint_factors_;  // s_nj: D x activities
  Eigen::VectorXd joint_variance_;
  Eigen::VectorXd second_moment_;  // sum_n w_n mu_n^2 (mixture blend)
  Eigen::Index frame_class_ = -1;
  Eigen::Index window_class_ = -1;
  int evaluated_ = 0;
  std::uint64_t frames_ = 0;
};

}  // namespace imupose
