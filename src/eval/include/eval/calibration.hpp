// Calibration of the predictive uncertainty on held-out takes: how often the true joint angle lies
// within 1σ and 2σ of the estimate (a calibrated Gaussian: 68.3 % and 95.4 %), per kinematic chain and
// overall; the reliability curve (observed against nominal coverage of the central Gaussian interval,
// p = 0.05 … 0.95 and 0.99); and how well σ ranks frames by their error (Spearman ρ between a frame's
// RMS σ over the joints and its Eq. 8 error). Errors are wrapped to (−π, π] as in Eq. 8.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "eval/summaries.hpp"
#include "imupose/learn/estimator.hpp"
#include "imupose/learn/joint_uncertainty_fit.hpp"

namespace imupose::eval {

/// Spearman's rank correlation of a and b (same length; ties get their mean rank). NaN with fewer
/// than two values or when either is constant.
double spearman_rho(const std::vector<double>& a, const std::vector<double>& b);

/// The nominal levels of the reliability curve: 0.05, 0.10, …, 0.95, 0.99.
std::vector<double> reliability_levels();

struct CoverageSummary {
  double within_1sigma = kNan;  ///< fraction of joint values with |error| < σ
  double within_2sigma = kNan;  ///< … < 2σ
  std::size_t values = 0;       ///< joint values counted
};
void to_json(nlohmann::json& j, const CoverageSummary& c);
void from_json(const nlohmann::json& j, CoverageSummary& c);

/// The calibration of one way of computing σ.
struct CalibrationVariant {
  std::string name;         ///< e.g. "shared", "scale+calibration"
  std::string description;  ///< one line for the report
  CoverageSummary overall;
  std::map<std::string, CoverageSummary> per_chain;
  std::vector<double> nominal, observed;  ///< reliability curve
  double spearman_frames = kNan;          ///< ρ(frame RMS σ, frame Eq. 8 error)
  double spearman_values = kNan;          ///< ρ(σ_j, |error_j|) over all joint values
  double mean_sigma_deg = kNan;           ///< mean σ over joint values (sharpness), degrees
  std::size_t frames = 0;
  /// Frames whose RMS σ exceeds the model's low-confidence default (STATUS_LOW_CONFIDENCE), and the
  /// mean Eq. 8 error of the flagged and the other frames (NaN when none / no threshold).
  double flagged_fraction = kNan;
  double flagged_error_deg = kNan, unflagged_error_deg = kNan;
};
void to_json(nlohmann::json& j, const CalibrationVariant& v);
void from_json(const nlohmann::json& j, CalibrationVariant& v);

struct CalibrationResult {
  std::vector<CalibrationVariant> variants;  ///< "shared" (before) first
  std::string chosen;                        ///< the variant the Estimator publishes by default
};
void to_json(nlohmann::json& j, const CalibrationResult& r);
void from_json(const nlohmann::json& j, CalibrationResult& r);

/// One way of computing σ that the study compares: the shared variance of Eq. 4 (before), or the
/// per-joint one with factors fitted on the training fold by `fit` and blended by `blend`.
struct UncertaintyVariant {
  std::string name, description;
  bool per_joint = false;
  JointUncertaintyOptions fit;
  JointVarianceBlend blend = JointVarianceBlend::kMixture;
};
/// The variants in report order: shared first; the product's default (posetrain's fit, the
/// Estimator's default blend) is named by kProductUncertaintyVariant.
const std::vector<UncertaintyVariant>& uncertainty_variants();
inline const char* const kProductUncertaintyVariant = "scale+calibration";

/// Accumulates the coverage counts and frame pairs of one variant over frames and folds.
class CoverageAccumulator {
 public:
  explicit CoverageAccumulator(std::size_t chains = 0);
  /// One frame: estimate and truth (D, radians), variance (D values, or 1 shared by all joints),
  /// chain of each dof; `low_confidence_sigma` > 0: count the frame as flagged when its RMS σ (rad)
  /// exceeds it.
  void add_frame(const Eigen::Ref<const Eigen::VectorXd>& estimate,
                 const Eigen::Ref<const Eigen::VectorXd>& truth,
                 const Eigen::Ref<const Eigen::VectorXd>& variance, const std::vector<int>& dof_chain,
                 double low_confidence_sigma = 0.0);
  void merge(const CoverageAccumulator& other);
  [[nodiscard]] CalibrationVariant summary(const std::string& name, const std::string& description,
                                           const std::vector<std::string>& chain_names) const;

 private:
  std::vector<std::size_t> in1_, in2_, count_;  // per chain
  std::vector<std::size_t> level_hits_;         // per reliability level, all chains
  std::size_t values_ = 0;
  double sigma_sum_ = 0;
  std::vector<double> frame_sigma_, frame_error_;
  std::vector<float> value_sigma_, value_error_;  // every joint value (float: millions of them)
  std::size_t thresholded_ = 0, flagged_ = 0;
  double flagged_error_ = 0, unflagged_error_ = 0;
  std::vector<double> level_quantiles_;
};

}  // namespace imupose::eval
