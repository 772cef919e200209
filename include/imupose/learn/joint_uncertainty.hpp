// Per-joint predictive uncertainty of the activity GPs.
//
// One θ = (α, β, γ) is shared by the 35 outputs of an activity GP (paper Eq. 1-5), so its predictive
// variance σ*²(x) (Eq. 4) is one number for all joints. With the kernel matrix K shared, the
// maximum-likelihood signal scale of output j alone is
//
//     c_j = y_jᵀ K⁻¹ y_j / M          (y_j = column j of Y − ȳ, M training frames)
//
// (the NLL of Eq. 5 with K replaced by c·K is minimal at that c), which rescales the predictive
// variance of output j to c_j σ*² and leaves the mean (Eq. 6) unchanged; at the ML θ the c_j average to
// about 1 over the outputs. A second factor b_j, fitted on leave-one-take-out residuals of the training
// takes (joint_uncertainty_fit.hpp), calibrates what the GP's own model of the data gets wrong (time
// correlation, heavy tails). The per-joint variance of activity n is
//
//     σ_nj²(x) = s_nj σ_n²(x),   s_nj = c_nj · b_nj.
//
// This header holds the stored factors (model file section kind 6) and nothing of their fitting: the
// real-time path includes it.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <string>
#include <vector>

#include "imupose/core/error.hpp"

namespace imupose {

/// The factors of one activity GP (outputs in the GP's order).
struct JointVarianceScale {
  std::string activity;
  Eigen::VectorXd signal_scale;  ///< c_j (D), > 0
  Eigen::VectorXd calibration;   ///< b_j (D), > 0 (all 1: not calibrated)

  /// s_j = c_j b_j: the factor of the shared predictive variance for output j.
  [[nodiscard]] Eigen::VectorXd factor() const { return signal_scale.cwiseProduct(calibration); }
};

/// Everything the model file stores for per-joint uncertainty.
struct JointUncertainty {
  std::vector<JointVarianceScale> activities;  ///< one per activity GP, matched by name
  /// Default threshold of the low-confidence flag: the RMS over joints of the per-joint predictive σ
  /// (radians, see Estimator::uncertainty()) above which a frame counts as far from the training data.
  /// posetrain stores the `low_confidence_quantile` quantile of that statistic over the leave-one-take-
  /// out predictions of the training frames; 0 = no default.
  double low_confidence_sigma = 0.0;
  double low_confidence_quantile = 0.0;  ///< informational: which quantile (0 when none)

  [[nodiscard]] const JointVarianceScale* find(const std::string& activity) const noexcept {
    for (const auto& a : activities)
      if (a.activity == activity) return &a;
    return nullptr;
  }

  /// The factors of `activity`; InvalidArgument when there are none.
  [[nodiscard]] const JointVarianceScale& at(const std::string& activity) const {
    const JointVarianceScale* s = find(activity);
    if (s == nullptr) throw InvalidArgument("joint uncertainty: no factors for activity '" + activity + "'");
    return *s;
  }

  /// Throws InvalidArgument unless there is one entry per name in `gp_activities` (any order, each
  /// once), every vector has `outputs` entries, every factor is finite and > 0 and the threshold and
  /// quantile are finite, threshold >= 0, quantile in [0, 1).
  void validate(const std::vector<std::string>& gp_activities, Eigen::Index outputs) const {
    const std::string who = "joint uncertainty: ";
    if (activities.size() != gp_activities.size())
      throw InvalidArgument(who + std::to_string(activities.size()) + " activities for " +
                            std::to_string(gp_activities.size()) + " activity GPs");
    for (std::size_t i = 0; i < activities.size(); ++i) {
      const JointVarianceScale& a = activities[i];
      bool known = false;
      for (const auto& n : gp_activities) known = known || n == a.activity;
      if (!known) throw InvalidArgument(who + "activity '" + a.activity + "' has no GP");
      for (std::size_t k = 0; k < i; ++k)
        if (activities[k].activity == a.activity)
          throw InvalidArgument(who + "activity '" + a.activity + "' appears twice");
      for (const Eigen::VectorXd* v : {&a.signal_scale, &a.calibration}) {
        if (v->size() != outputs)
          throw InvalidArgument(who + "activity '" + a.activity + "' has " + std::to_string(v->size()) +
                                " factors for " + std::to_string(outputs) + " outputs");
        if (!v->allFinite() || (v->array() <= 0.0).any())
          throw InvalidArgument(who + "activity '" + a.activity + "': factors must be finite and > 0");
      }
    }
    if (!std::isfinite(low_confidence_sigma) || low_confidence_sigma < 0)
      throw InvalidArgument(who + "low-confidence threshold must be finite and >= 0");
    if (!std::isfinite(low_confidence_quantile) || low_confidence_quantile < 0 ||
        low_confidence_quantile >= 1)
      throw InvalidArgument(who + "low-confidence quantile must be in [0, 1)");
  }
};

}  // namespace imupose
