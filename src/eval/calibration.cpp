#include "eval/calibration.hpp"

#include "imupose/core/angles.hpp"
#include "imupose/learn/joint_uncertainty_fit.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace imupose::eval {

using nlohmann::json;

namespace {

std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> idx(v.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
    const double mean_rank = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) r[idx[k]] = mean_rank;
    i = j + 1;
  }
  return r;
}

double fraction(std::size_t hits, std::size_t n) {
  return n == 0 ? kNan : static_cast<double>(hits) / static_cast<double>(n);
}

}  // namespace

double spearman_rho(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.size() < 2) return kNan;
  const std::vector<double> ra = ranks(a), rb = ranks(b);
  const double n = static_cast<double>(a.size());
  const double mean = (n + 1.0) / 2.0;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - mean) * (rb[i] - mean);
    saa += (ra[i] - mean) * (ra[i] - mean);
    sbb += (rb[i] - mean) * (rb[i] - mean);
  }
  if (saa == 0 || sbb == 0) return kNan;
  return sab / std::sqrt(saa * sbb);
}

const std::vector<UncertaintyVariant>& uncertainty_variants() {
  static const std::vector<UncertaintyVariant> v = [] {
    JointUncertaintyOptions scale_only, calibration_only, both;
    scale_only.calibrate = false;
    calibration_only.signal_scale = false;
    std::vector<UncertaintyVariant> out;
    out.push_back({"shared", "one variance for all joints (Eq. 4, θ shared), blended Σλσ²", false, both,
                   JointVarianceBlend::kWeighted});
    out.push_back({"scale", "(a) per-output signal scale c_j, mixture blend", true, scale_only,
                   JointVarianceBlend::kMixture});
    out.push_back({"calibration",
                   "(b) leave-one-take-out calibration b_j of the shared variance, mixture blend", true,
                   calibration_only, JointVarianceBlend::kMixture});
    out.push_back({"scale+calibration", "(c) c_j then b_j, mixture blend Σλ(σ²+μ²) − μ̄²", true, both,
                   JointVarianceBlend::kMixture});
    out.push_back({"scale+calibration, weighted", "(c) c_j then b_j, weighted blend Σλσ²", true, both,
                   JointVarianceBlend::kWeighted});
    return out;
  }();
  return v;
}

std::vector<double> reliability_levels() {
  std::vector<double> p = calibration_levels();
  p.push_back(0.99);
  return p;
}

void to_json(json& j, const CoverageSummary& c) {
  j = json{{"within_1sigma", number_json(c.within_1sigma)},
           {"within_2sigma", number_json(c.within_2sigma)},
           {"values", c.values}};
}

void from_json(const json& j, CoverageSummary& c) {
  c.within_1sigma = number_at(j, "within_1sigma");
  c.within_2sigma = number_at(j, "within_2sigma");
  c.values = value_at<std::size_t>(j, "values", 0);
}

void to_json(json& j, const CalibrationVariant& v) {
  json observed = json::array();
  for (double o : v.observed) observed.push_back(number_json(o));
  j = json{{"name", v.name},
           {"description", v.description},
           {"overall", v.overall},
           {"per_chain", v.per_chain},
           {"nominal", v.nominal},
           {"observed", observed},
           {"spearman_frames", number_json(v.spearman_frames)},
           {"spearman_values", number_json(v.spearman_values)},
           {"mean_sigma_deg", number_json(v.mean_sigma_deg)},
           {"frames", v.frames},
           {"flagged_fraction", number_json(v.flagged_fraction)},
           {"flagged_error_deg", number_json(v.flagged_error_deg)},
           {"unflagged_error_deg", number_json(v.unflagged_error_deg)}};
}

void from_json(const json& j, CalibrationVariant& v) {
  v.name = string_at(j, "name");
  v.description = string_at(j, "description");
  v.overall = j.at("overall").get<CoverageSummary>();
  v.per_chain = j.at("per_chain").get<std::map<std::string, CoverageSummary>>();
  v.nominal = j.at("nominal").get<std::vector<double>>();
  v.observed.clear();
  for (const auto& o : j.at("observed")) v.observed.push_back(o.is_number() ? o.get<double>() : kNan);
  v.spearman_frames = number_at(j, "spearman_frames");
  v.spearman_values = number_at(j, "spearman_values");
  v.mean_sigma_deg = number_at(j, "mean_sigma_deg");
  v.frames = value_at<std::size_t>(j, "frames", 0);
  v.flagged_fraction = number_at(j, "flagged_fraction");
  v.flagged_error_deg = number_at(j, "flagged_error_deg");
  v.unflagged_error_deg = number_at(j, "unflagged_error_deg");
}

void to_json(json& j, const CalibrationResult& r) {
  j = json{{"variants", r.variants}, {"chosen", r.chosen}};
}

void from_json(const json& j, CalibrationResult& r) {
  r.variants = j.at("variants").get<std::vector<CalibrationVariant>>();
  r.chosen = string_at(j, "chosen");
}

CoverageAccumulator::CoverageAccumulator(std::size_t chains)
    : in1_(chains, 0), in2_(chains, 0), count_(chains, 0) {
  for (double p : reliability_levels()) level_quantiles_.push_back(gaussian_coverage_quantile(p));
  level_hits_.assign(level_quantiles_.size(), 0);
}

void CoverageAccumulator::add_frame(const Eigen::Ref<const Eigen::VectorXd>& estimate,
                                    const Eigen::Ref<const Eigen::VectorXd>& truth,
                                    const Eigen::Ref<const Eigen::VectorXd>& variance,
                                    const std::vector<int>& dof_chain, double low_confidence_sigma) {
  const Eigen::Index d = estimate.size();
  const bool shared = variance.size() == 1;
  double error_sum = 0, variance_sum = 0;
  for (Eigen::Index j = 0; j < d; ++j) {
    const double e = std::abs(wrap_angle(estimate(j) - truth(j)));
    const double v = std::max(shared ? variance(0) : variance(j), 0.0);
    const double s = std::sqrt(v);
    const auto c = static_cast<std::size_t>(dof_chain[static_cast<std::size_t>(j)]);
    if (c < count_.size()) {
      ++count_[c];
      in1_[c] += e < s ? 1 : 0;
      in2_[c] += e < 2 * s ? 1 : 0;
    }
    for (std::size_t k = 0; k < level_quantiles_.size(); ++k)
      level_hits_[k] += e < level_quantiles_[k] * s ? 1 : 0;
    value_sigma_.push_back(static_cast<float>(s));
    value_error_.push_back(static_cast<float>(e));
    error_sum += e;
    variance_sum += v;
    sigma_sum_ += s;
    ++values_;
  }
  const double frame_error = error_sum / static_cast<double>(d) * kDegPerRad;
  const double rms_sigma = std::sqrt(variance_sum / static_cast<double>(d));
  frame_error_.push_back(frame_error);
  frame_sigma_.push_back(rms_sigma * kDegPerRad);
  if (low_confidence_sigma > 0) {
    ++thresholded_;
    const bool flagged = rms_sigma > low_confidence_sigma;
    flagged_ += flagged ? 1 : 0;
    (flagged ? flagged_error_ : unflagged_error_) += frame_error;
  }
}

void CoverageAccumulator::merge(const CoverageAccumulator& o) {
  if (count_.empty()) {
    *this = o;
    return;
  }
  for (std::size_t c = 0; c < count_.size() && c < o.count_.size(); ++c) {
    in1_[c] += o.in1_[c];
    in2_[c] += o.in2_[c];
    count_[c] += o.count_[c];
  }
  for (std::size_t k = 0; k < level_hits_.size(); ++k) level_hits_[k] += o.level_hits_[k];
  values_ += o.values_;
  sigma_sum_ += o.sigma_sum_;
  frame_sigma_.insert(frame_sigma_.end(), o.frame_sigma_.begin(), o.frame_sigma_.end());
  frame_error_.insert(frame_error_.end(), o.frame_error_.begin(), o.frame_error_.end());
  value_sigma_.insert(value_sigma_.end(), o.value_sigma_.begin(), o.value_sigma_.end());
  value_error_.insert(value_error_.end(), o.value_error_.begin(), o.value_error_.end());
  thresholded_ += o.thresholded_;
  flagged_ += o.flagged_;
  flagged_error_ += o.flagged_error_;
  unflagged_error_ += o.unflagged_error_;
}

CalibrationVariant CoverageAccumulator::summary(const std::string& name, const std::string& description,
                                                const std::vector<std::string>& chain_names) const {
  CalibrationVariant v;
  v.name = name;
  v.description = description;
  std::size_t in1 = 0, in2 = 0, n = 0;
  for (std::size_t c = 0; c < count_.size(); ++c) {
    in1 += in1_[c];
    in2 += in2_[c];
    n += count_[c];
    if (c < chain_names.size())
      v.per_chain[chain_names[c]] = {fraction(in1_[c], count_[c]), fraction(in2_[c], count_[c]), count_[c]};
  }
  v.overall = {fraction(in1, n), fraction(in2, n), n};
  v.nominal = reliability_levels();
  for (std::size_t hits : level_hits_) v.observed.push_back(fraction(hits, values_));
  v.spearman_frames = spearman_rho(frame_sigma_, frame_error_);
  v.spearman_values = spearman_rho(std::vector<double>(value_sigma_.begin(), value_sigma_.end()),
                                   std::vector<double>(value_error_.begin(), value_error_.end()));
  v.mean_sigma_deg = values_ == 0 ? kNan : sigma_sum_ / static_cast<double>(values_) * kDegPerRad;
  v.frames = frame_sigma_.size();
  v.flagged_fraction = fraction(flagged_, thresholded_);
  v.flagged_error_deg = flagged_ == 0 ? kNan : flagged_error_ / static_cast<double>(flagged_);
  v.unflagged_error_deg =
      thresholded_ == flagged_ ? kNan : unflagged_error_ / static_cast<double>(thresholded_ - flagged_);
  return v;
}

}  // namespace imupose::eval
