// Gaussian-process regression per activity (paper Section 2.2-2.3, Eq. 1-6).
//
// A trained GpModel keeps what prediction needs: the standardised training inputs X, the weights
// K⁻¹(Y − ȳ) and the lower Cholesky factor L of K for the variance. Training it (Eq. 5, train_gp) is in
// gp_training.hpp, which the real-time path does not include.
//
// Prediction for a frame x* (standardised to z*), k* = [k(z*, X_i)] (noise-free part of Eq. 1):
//   mean     (Eq. 6)  f* = ȳ + (K⁻¹(Y − ȳ))ᵀ k*              (D values)
//   variance (Eq. 4)  σ*² = k(z*, z*) − k*ᵀ K⁻¹ k* = k(z*, z*) − |L⁻¹k*|²   (one value: θ is shared)
// with k(z*, z*) = α² + γ² for VarianceKind::kObservation (the variance of a new noisy observation; this
// is what scikit-learn's predict(return_std=True) returns with a WhiteKernel term) or α² for
// kLatent (the variance of the noise-free function). Far from the training data k* → 0 and σ*² tends
// to the prior variance α² + γ² (observation) or α² (latent); at densely sampled training inputs the
// latent variance tends to 0 and the observation variance to γ². If jitter was needed for the
// factorisation, K includes it (K = K_f + (γ² + jitter) I), and so does everything derived from L.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "imupose/core/error.hpp"
#include "imupose/core/standardizer.hpp"
#include "imupose/learn/detail/kernel_exp.hpp"
#include "imupose/learn/detail/kernel_expansion.hpp"
#include "imupose/learn/detail/lower_solve.hpp"
#include "imupose/learn/detail/squared_distances.hpp"
#include "imupose/learn/se_kernel.hpp"

namespace imupose {

/// A trained GP for one activity. All matrices are in the standardised input space.
struct GpModel {
  std::string activity;
  SeKernelParams params;            ///< θ (log space), for standardised inputs
  Standardizer input_standardizer;  ///< raw frame → standardised input
  Eigen::VectorXd y_mean;           ///< ȳ (D)
  Eigen::MatrixXd x_train;          ///< X (M×d), standardised
  Eigen::MatrixXd weights;          ///< K⁻¹(Y − ȳ) (M×D)
  Eigen::MatrixXd chol_lower;       ///< L (M×M, lower triangle; upper part zero), K = LLᵀ
  double jitter = 0.0;              ///< added to K's diagonal beyond γ² (0 if none was needed)

  [[nodiscard]] Eigen::Index num_train() const noexcept { return x_train.rows(); }
  [[nodiscard]] Eigen::Index input_dim() const noexcept { return x_train.cols(); }
  [[nodiscard]] Eigen::Index output_dim() const noexcept { return y_mean.size(); }

  /// Throws InvalidArgument unless every size and value is consistent (used by the model-file loader).
  void validate() const {
    const std::string who = "GpModel '" + activity + "': ";
    const Eigen::Index m = num_train();
    const Eigen::Index d = input_dim();
    if (m < 1 || d < 1 || output_dim() < 1) throw InvalidArgument(who + "empty model");
    params.validate(d);
    input_standardizer.validate();
    if (input_standardizer.dim() != d)
      throw InvalidArgument(who + "standardizer has " + std::to_string(input_standardizer.dim()) +
                            " features, X has " + std::to_string(d));
    if (weights.rows() != m || weights.cols() != output_dim())
      throw InvalidArgument(who + "weights are " + std::to_string(weights.rows()) + "x" +
                            std::to_string(weights.cols()) + ", expected " + std::to_string(m) + "x" +
                            std::to_string(output_dim()));
    if (chol_lower.rows() != m || chol_lower.cols() != m)
      throw InvalidArgument(who + "Cholesky factor is not " + std::to_string(m) + "x" + std::to_string(m));
    if (!x_train.allFinite() || !weights.allFinite() || !chol_lower.allFinite() || !y_mean.allFinite() ||
        !std::isfinite(jitter) || jitter < 0)
      throw InvalidArgument(who + "non-finite values");
    if ((chol_lower.diagonal().array() <= 0.0).any())
      throw InvalidArgument(who + "Cholesky factor has a non-positive diagonal");
    for (Eigen::Index i = 0; i < m; ++i) {
      const std::string problem = cholesky_pivot_problem(i);
      if (!problem.empty()) throw InvalidArgument(who + problem);
    }
  }

  /// Relative rounding allowance on the upper pivot bound, and the smallest pivot ratio accepted when
  /// γ² + jitter gives no usable floor (a condition number of K beyond 1e30 means no digit of K⁻¹ is
  /// right in double precision).
  static constexpr double kPivotUpperSlack = 1e-6;
  static constexpr double kMinPivotRatio = 1e-30;

  /// L_ii² is the Schur complement of K's leading block, so in exact arithmetic it lies between K's
  /// smallest and largest eigenvalue bounds: γ² + jitter ≤ L_ii² ≤ K_ii = α² + γ² + jitter (Eq. 1's
  /// diagonal plus the noise term). A factor outside these bounds does not belong to this θ (a corrupt
  /// file: a diagonal of 6.6e-312 made every variance NaN). The bounds allow for the rounding of the
  /// factorisation (about ε·M·s, covered by 1e-12·s up to M ≈ 5000) and a factor 2 on the floor; never
  /// below kMinPivotRatio·s. Returns "" when L(i, i) is within them, else the problem.
  [[nodiscard]] std::string cholesky_pivot_problem(Eigen::Index i) const {
    const double floor = std::exp(2.0 * params.log_gamma) + jitter;
    const double s = std::exp(2.0 * params.log_alpha) + floor;
    const double hi = s * (1.0 + kPivotUpperSlack);
    const double lo = std::max(0.5 * floor - 1e-12 * s, kMinPivotRatio * s);
    const double l = chol_lower(i, i);
    if (l * l >= lo && l * l <= hi) return {};
    char buf[240];
    std::snprintf(
        buf, sizeof buf,
        "Cholesky factor diagonal L(%ld,%ld) = %.3g: its square must lie in [%.3g, %.3g] "
        "(gamma^2 + jitter .. alpha^2 + gamma^2 + jitter); the factor does not belong to this kernel",
        static_cast<long>(i), static_cast<long>(i), l, lo, hi);
    return buf;
  }
};

enum class VarianceKind : std::uint8_t {
  kObservation,  ///< k(z*,z*) = α² + γ²: variance of a new noisy observation (scikit-learn's)
  kLatent,       ///< k(z*,z*) = α²: variance of the noise-free function
};

namespace detail {
/// The posterior mean (Eq. 6) minus ȳ as a kernel expansion: Σ_i (K⁻¹(Y − ȳ))_ij α² exp(−Σ_f
/// (z_f − X_if)²/(2β_f²)), i.e. scales s_f = 1/(√2 β_f) and offset log α².
inline PackedKernelExpansion gp_mean_expansion(const GpModel& m) {
  const Eigen::Index d = m.input_dim();
  Eigen::VectorXd scale(d);
  for (Eigen::Index f = 0; f < d; ++f)
    scale(f) = std::sqrt(0.5) * std::exp(-m.params.log_beta(m.params.kind == KernelKind::kArd ? f : 0));
  return PackedKernelExpansion(m.x_train, scale, 2.0 * m.params.log_alpha, m.weights);
}
}  // namespace detail

/// Per-model scratch for allocation-free single-frame prediction. Size it once (constructor or
/// reserve()) at start-up, from the model it will serve; an Estimator keeps one per activity model.
struct GpScratch {
  Eigen::VectorXd z;  ///< standardised input (d)
  Eigen::VectorXd w;  ///< per-input weights 1/β_f² (d; the direct path without `mean_expansion`)
  Eigen::VectorXd u;  ///< z scaled for the packed mean (d)
  Eigen::VectorXd k;  ///< cross-covariances k*, then L⁻¹k* (M)
  /// The model's X, θ and weights re-laid for the per-frame mean (detail/kernel_expansion.hpp), built
  /// by reserve() from the model; it stays valid while that model's X, θ and weights do. Null (or
  /// sized for another model): predict_frame computes k* and the mean directly from the model.
  std::shared_ptr<const detail::PackedKernelExpansion> mean_expansion;
  /// Optional: m.chol_lower re-laid for the AVX2 variance solve (detail/lower_solve.hpp), built by
  /// whoever owns the model and keeps it unchanged (the Estimator does). Null: the solve reads L.
  std::shared_ptr<const detail::PackedLowerFactor> packed_factor;
  GpScratch() = default;
  explicit GpScratch(const GpModel& m) { reserve(m); }
  void reserve(const GpModel& m) {
    z.resize(m.input_dim());
    w.resize(m.input_dim());
    u.resize(m.input_dim());
    k.resize(m.num_train());
    mean_expansion = std::make_shared<const detail::PackedKernelExpansion>(detail::gp_mean_expansion(m));
  }
  [[nodiscard]] bool fits(const GpModel& m) const noexcept {
    return z.size() == m.input_dim() && w.size() == m.input_dim() && k.size() == m.num_train();
  }
};

/// Single frame, noexcept and allocation-free: writes the posterior mean (Eq. 6) of raw frame `x` (d)
/// into `mean` (D) and, if `variance` is non-null, the predictive variance (Eq. 4) into *variance.
/// Returns false without writing anything when a size is wrong (x, mean, scratch) or x is not finite.
inline bool predict_frame(const GpModel& m, const Eigen::Ref<const Eigen::VectorXd>& x,
                          Eigen::Ref<Eigen::VectorXd> mean, GpScratch& scratch, double* variance = nullptr,
                          VarianceKind kind = VarianceKind::kObservation) noexcept {
  const Eigen::Index d = m.input_dim();
  if (x.size() != d || mean.size() != m.output_dim() || !scratch.fits(m) || !x.allFinite()) return false;
  m.input_standardizer.apply_to(x, scratch.z);
  const Eigen::Index n = m.num_train();
  auto& k = scratch.k;
  const double log_a2 = 2.0 * m.params.log_alpha;
  const detail::PackedKernelExpansion* packed = scratch.mean_expansion.get();
  if (packed != nullptr && packed->size() == n && packed->dim() == d && packed->outputs() == m.output_dim() &&
      scratch.u.size() == d) {
    // k* (into scratch.k, as on the direct path) and (K⁻¹(Y − ȳ))ᵀk* in one pass.
    packed->evaluate(scratch.z.data(), scratch.u.data(), k.data(), mean.data());
  } else {
    // Squared scaled distances Σ_f (z_f − X_if)²/β_f² to the M training inputs.
    const bool ard = m.params.kind == KernelKind::kArd;
    const double w_iso = std::exp(-2.0 * m.params.log_beta(0));
    for (Eigen::Index f = 0; f < d; ++f) scratch.w(f) = ard ? std::exp(-2.0 * m.params.log_beta(f)) : w_iso;
    detail::weighted_squared_distances(m.x_train, scratch.z.data(), scratch.w.data(), k);
    k.array() = log_a2 - 0.5 * k.array();
    detail::kernel_exp(k.data(), n);
    mean.noalias() = m.weights.transpose() * k;
  }
  mean += m.y_mean;
  if (variance != nullptr) {
    detail::lower_solve_in_place(m.chol_lower.topLeftCorner(n, n), scratch.packed_factor.get(), k);
    const double latent = std::max(std::exp(log_a2) - k.squaredNorm(), 0.0);
    *variance = kind == VarianceKind::kObservation ? latent + std::exp(2.0 * m.params.log_gamma) : latent;
  }
  return true;
}

namespace detail {
inline void check_prediction_input(const GpModel& m, const Eigen::Ref<const Eigen::MatrixXd>& x) {
  if (x.cols() != m.input_dim())
    throw InvalidArgument("GP '" + m.activity + "': input has " + std::to_string(x.cols()) +
                          " features, the model expects " + std::to_string(m.input_dim()));
  if (!x.allFinite()) throw InvalidArgument("GP '" + m.activity + "': input contains NaN or Inf");
}
}  // namespace detail

/// Checked single frame: mean (D). Throws InvalidArgument on a wrong dimension or non-finite input.
inline Eigen::VectorXd predict_frame_mean(const GpModel& m, const Eigen::Ref<const Eigen::VectorXd>& x) {
  detail::check_prediction_input(m, x.transpose());
  GpScratch scratch(m);
  Eigen::VectorXd out(m.output_dim());
  predict_frame(m, x, out, scratch);
  return out;
}

/// Batch mean (Eq. 6): rows of `x` (N×d, raw) → rows of the result (N×D).
inline Eigen::MatrixXd predict_mean(const GpModel& m, const Eigen::Ref<const Eigen::MatrixXd>& x) {
  detail::check_prediction_input(m, x);
  const Eigen::MatrixXd ks = se_cross_covariance(m.params, m.input_standardizer.apply(x), m.x_train);
  Eigen::MatrixXd out = ks * m.weights;
  out.rowwise() += m.y_mean.transpose();
  return out;
}

/// Batch variance (Eq. 4): one value per row of `x`.
inline Eigen::VectorXd predict_variance(const GpModel& m, const Eigen::Ref<const Eigen::MatrixXd>& x,
                                        VarianceKind kind = VarianceKind::kObservation) {
  detail::check_prediction_input(m, x);
  Eigen::MatrixXd v = se_cross_covariance(m.params, m.input_standardizer.apply(x), m.x_train).transpose();
  m.chol_lower.triangularView<Eigen::Lower>().solveInPlace(v);
  const double a2 = std::exp(2.0 * m.params.log_alpha);
  Eigen::VectorXd var = (a2 - v.colwise().squaredNorm().transpose().array()).cwiseMax(0.0).matrix();
  if (kind == VarianceKind::kObservation) var.array() += std::exp(2.0 * m.params.log_gamma);
  return var;
}

}  // namespace imupose
