// Gaussian-process regression per activity (paper Section 2.2-2.3, Eq. 1-6).
//
// Training (fit_gp): inputs are standardised per feature (Standardizer, unless disabled), targets are
// centred by their mean ȳ (Section 2.1), θ = (α, β, γ) of the SE kernel (Eq. 1) is shared by all D
// outputs and found by minimising the negative log marginal likelihood (Eq. 5, GpLikelihood) with
// nonlinear conjugate gradients (minimize_cg, after Rasmussen's minimize.m). The trained GpModel keeps
// what prediction needs: the standardised training inputs X, the weights K⁻¹(Y − ȳ) and the lower
// Cholesky factor L of K for the variance.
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
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "imupose/cg_minimizer.hpp"
#include "imupose/detail/kernel_exp.hpp"
#include "imupose/detail/lower_solve.hpp"
#include "imupose/detail/squared_distances.hpp"
#include "imupose/error.hpp"
#include "imupose/gp_likelihood.hpp"
#include "imupose/se_kernel.hpp"
#include "imupose/standardizer.hpp"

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
  }
};

enum class VarianceKind : std::uint8_t {
  kObservation,  ///< k(z*,z*) = α² + γ²: variance of a new noisy observation (scikit-learn's)
  kLatent,       ///< k(z*,z*) = α²: variance of the noise-free function
};

/// Per-model scratch for allocation-free single-frame prediction. Size it once (constructor or
/// reserve()) at start-up; an Estimator keeps one per activity model.
struct GpScratch {
  Eigen::VectorXd z;  ///< standardised input (d)
  Eigen::VectorXd w;  ///< per-input weights 1/β_f² (d)
  Eigen::VectorXd k;  ///< cross-covariances k*, then L⁻¹k* (M)
  /// Optional: m.chol_lower re-laid for the AVX2 variance solve (detail/lower_solve.hpp), built by
  /// whoever owns the model and keeps it unchanged (the Estimator does). Null: the solve reads L.
  std::shared_ptr<const detail::PackedLowerFactor> packed_factor;
  GpScratch() = default;
  explicit GpScratch(const GpModel& m) { reserve(m); }
  void reserve(const GpModel& m) {
    z.resize(m.input_dim());
    w.resize(m.input_dim());
    k.resize(m.num_train());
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
  // Squared scaled distances Σ_f (z_f − X_if)²/β_f² to the M training inputs.
  const Eigen::Index n = m.num_train();
  auto& k = scratch.k;
  const bool ard = m.params.kind == KernelKind::kArd;
  const double w_iso = std::exp(-2.0 * m.params.log_beta(0));
  for (Eigen::Index f = 0; f < d; ++f) scratch.w(f) = ard ? std::exp(-2.0 * m.params.log_beta(f)) : w_iso;
  detail::weighted_squared_distances(m.x_train, scratch.z.data(), scratch.w.data(), k);
  const double log_a2 = 2.0 * m.params.log_alpha;
  k.array() = log_a2 - 0.5 * k.array();
  detail::kernel_exp(k.data(), n);
  mean.noalias() = m.weights.transpose() * k;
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

// ---------------------------------------------------------------------------------------------------
// Training

struct GpFitOptions {
  KernelKind kernel = KernelKind::kIsotropic;
  bool standardize_inputs = true;
  /// Starting θ (standardised input space). Default: from the data (see fit_gp).
  std::optional<SeKernelParams> initial;
  /// false: use `initial` (or the data-driven start) as the final θ without optimisation.
  bool optimize = true;
  /// Lower bound on γ: γ ≥ max(min_gamma, min_gamma_fraction · s_y), s_y = RMS standard deviation of
  /// the targets. On clean, time-correlated frames (mocap with noise-free virtual sensors) the
  /// likelihood otherwise prefers a tiny γ and a short β, i.e. it interpolates neighbouring frames and
  /// generalises worse than with a little noise. Enforced by the reparameterisation
  /// γ² = γ_min² + exp(2u), so the optimiser stays unconstrained. Set both to 0 for the pure ML fit.
  double min_gamma = 0.0;
  double min_gamma_fraction = 1e-2;
  /// Additional CG runs from perturbed starting points (log θ + N(0, restart_spread²)); best NLL wins.
  int restarts = 0;
  double restart_spread = 1.0;
  std::uint64_t seed = 1;
  /// CG limits and tolerances. The effective gradient tolerance is
  /// max(cg.gradient_tolerance, relative_gradient_tolerance · M · D): the NLL is a sum over M·D terms,
  /// so its gradient and curvature grow with M·D and an absolute tolerance would be needlessly strict
  /// for large problems (a remaining gradient g changes the NLL by about g²/(2·curvature)).
  CgOptions cg{200, 600, 1e-6, 1e-12, 1.0};
  double relative_gradient_tolerance = 1e-6;
  /// Jitter ladder for a failing Cholesky factorisation: 0, then relative_jitter_start · s, ×10 per step
  /// up to relative_jitter_max · s, with s = α² + γ² (the diagonal of K). Beyond: NumericalError.
  double relative_jitter_start = 1e-10;
  double relative_jitter_max = 1e-4;
};

struct GpFitReport {
  std::string activity;
  int iterations = 0;   ///< CG line searches (all runs)
  int evaluations = 0;  ///< likelihood evaluations (all runs)
  int restarts = 0;     ///< additional runs done
  double nll = 0.0;     ///< final NLL (Eq. 5 with constant, D/2·log|K|)
  double initial_nll = 0.0;
  double gradient_norm = 0.0;  ///< |∂NLL/∂log θ| at the result (γ-bound coordinate, see GpFitOptions)
  bool converged = false;
  std::string stop_reason;  ///< cg_stop_name() of the best run, or "not_optimized"
  double jitter = 0.0;      ///< absolute jitter added to K's diagonal (0 if none needed)
  double seconds = 0.0;
  double gamma_lower_bound = 0.0;
  SeKernelParams params;  ///< θ found (standardised input space)
};

struct GpFitResult {
  GpModel model;
  GpFitReport report;
};

namespace detail {

inline void validate_training_data(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                   const Eigen::Ref<const Eigen::MatrixXd>& y, const std::string& who) {
  if (x.rows() != y.rows())
    throw InvalidArgument(who + ": X has " + std::to_string(x.rows()) + " rows but Y has " +
                          std::to_string(y.rows()));
  if (x.rows() < 2)
    throw InvalidArgument(who + ": need at least 2 training rows, got " + std::to_string(x.rows()));
  if (x.cols() < 1) throw InvalidArgument(who + ": X has no feature columns");
  if (y.cols() < 1) throw InvalidArgument(who + ": Y has no target columns");
  for (Eigen::Index c = 0; c < x.cols(); ++c)
    for (Eigen::Index r = 0; r < x.rows(); ++r)
      if (!std::isfinite(x(r, c)))
        throw InvalidArgument(who + ": X(" + std::to_string(r) + ", " + std::to_string(c) +
                              ") is NaN or Inf");
  for (Eigen::Index c = 0; c < y.cols(); ++c)
    for (Eigen::Index r = 0; r < y.rows(); ++r)
      if (!std::isfinite(y(r, c)))
        throw InvalidArgument(who + ": Y(" + std::to_string(r) + ", " + std::to_string(c) +
                              ") is NaN or Inf");
}

/// Reproducible standard normal from a 64-bit LCG/xorshift (std::normal_distribution is not portable).
class NormalStream {
 public:
  explicit NormalStream(std::uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ULL + 1) {}
  double next() {
    const double u1 = (static_cast<double>(bits() >> 11U) + 0.5) * 0x1.0p-53;
    const double u2 = (static_cast<double>(bits() >> 11U) + 0.5) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }

 private:
  std::uint64_t bits() {  // splitmix64
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
  }
  std::uint64_t state_;
};

/// Data-driven start: β = median distance between (a deterministic subsample of) the standardised
/// inputs (per input for ARD: median |Δ_k|), α² = mean target variance, γ = max(0.3·α, γ_min·1.5)
/// (a moderate noise share; the optimiser moves it).
inline SeKernelParams initial_params(const Eigen::MatrixXd& xs, const Eigen::MatrixXd& yc, KernelKind kind,
                                     double gamma_min) {
  const Eigen::Index m = xs.rows();
  const Eigen::Index d = xs.cols();
  const Eigen::Index step = std::max<Eigen::Index>(1, m / 64);
  std::vector<double> dist;
  std::vector<std::vector<double>> per_dim(static_cast<std::size_t>(d));
  for (Eigen::Index i = 0; i < m; i += step) {
    for (Eigen::Index j = i + step; j < m; j += step) {
      dist.push_back((xs.row(i) - xs.row(j)).norm());
      for (Eigen::Index k = 0; k < d; ++k)
        per_dim[static_cast<std::size_t>(k)].push_back(std::abs(xs(i, k) - xs(j, k)));
    }
  }
  auto median = [](std::vector<double>& v) {
    if (v.empty()) return 1.0;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    const double med = v[v.size() / 2];
    return med > 1e-12 ? med : 1.0;
  };
  const double var = std::max(yc.array().square().mean(), 1e-12);
  const double alpha = std::sqrt(var);
  const double gamma = std::max(0.3 * alpha, 1.5 * gamma_min);
  if (kind == KernelKind::kArd) {
    Eigen::VectorXd beta(d);
    // ARD length-scales: per-dimension median spread times sqrt(d), so the kernel starts as wide as the
    // isotropic one.
    for (Eigen::Index k = 0; k < d; ++k)
      beta(k) = median(per_dim[static_cast<std::size_t>(k)]) * std::sqrt(static_cast<double>(d));
    return SeKernelParams::ard(alpha, beta, gamma);
  }
  return SeKernelParams::isotropic(alpha, median(dist), gamma);
}

/// Factorises K = K_f + (γ² + jitter)·I, stepping jitter through the ladder of GpFitOptions.
/// Returns the jitter used; throws NumericalError beyond the bound.
inline double factorize_with_jitter(const SeKernelParams& p, const Eigen::MatrixXd& xs, double first_jitter,
                                    const GpFitOptions& opt, Eigen::MatrixXd& chol, const std::string& who) {
  const Eigen::MatrixXd k = se_kernel_matrix(p, xs);
  const double s = std::exp(2.0 * p.log_alpha) + std::exp(2.0 * p.log_gamma);
  double jitter = first_jitter;
  const double max_jitter = opt.relative_jitter_max * s;
  while (true) {
    chol = k;
    chol.diagonal().array() += jitter;
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(chol);
    if (llt.info() == Eigen::Success && chol.diagonal().allFinite() && (chol.diagonal().array() > 0).all()) {
      chol.triangularView<Eigen::StrictlyUpper>().setZero();
      return jitter;
    }
    const double next = jitter == 0.0 ? opt.relative_jitter_start * s : jitter * 10.0;
    if (next > max_jitter * (1 + 1e-12))
      throw NumericalError(who + ": Cholesky factorisation of K failed even with jitter " +
                           std::to_string(jitter) + " (bound " + std::to_string(max_jitter) +
                           " = relative_jitter_max " + std::to_string(opt.relative_jitter_max) +
                           " x (alpha^2 + gamma^2)); inputs may be duplicated with gamma ~ 0");
    jitter = next;
  }
}

}  // namespace detail

/// Builds the model at a fixed θ (standardised input space) without optimisation. `x` raw inputs, `y`
/// targets, `standardizer` fitted beforehand (Standardizer::identity for none).
inline GpModel make_gp_model(const std::string& activity, const Eigen::Ref<const Eigen::MatrixXd>& x,
                             const Eigen::Ref<const Eigen::MatrixXd>& y, const SeKernelParams& params,
                             const Standardizer& standardizer, const GpFitOptions& opt = {},
                             double first_jitter = 0.0) {
  const std::string who = "GP '" + activity + "'";
  detail::validate_training_data(x, y, who);
  params.validate(x.cols());
  GpModel m;
  m.activity = activity;
  m.params = params;
  m.input_standardizer = standardizer;
  m.x_train = standardizer.apply(x);
  m.y_mean = y.colwise().mean().transpose();
  m.jitter = detail::factorize_with_jitter(params, m.x_train, first_jitter, opt, m.chol_lower, who);
  m.weights = y.rowwise() - m.y_mean.transpose();
  m.chol_lower.triangularView<Eigen::Lower>().solveInPlace(m.weights);
  m.chol_lower.triangularView<Eigen::Lower>().transpose().solveInPlace(m.weights);
  return m;
}

/// Trains one activity's GP: validates (NaN/Inf, row mismatch, < 2 rows → InvalidArgument), standardises,
/// centres, minimises the NLL over log θ with CG (plus optional restarts), and factorises K at the optimum.
inline GpFitResult fit_gp(const std::string& activity, const Eigen::Ref<const Eigen::MatrixXd>& x,
                          const Eigen::Ref<const Eigen::MatrixXd>& y, const GpFitOptions& opt = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string who = "GP '" + activity + "'";
  detail::validate_training_data(x, y, who);
  if (opt.min_gamma < 0 || opt.min_gamma_fraction < 0 || !std::isfinite(opt.min_gamma) ||
      !std::isfinite(opt.min_gamma_fraction))
    throw InvalidArgument(who + ": min_gamma and min_gamma_fraction must be finite and >= 0");
  if (opt.restarts < 0) throw InvalidArgument(who + ": restarts must be >= 0");
  const Standardizer stdz = Standardizer::fit(x, opt.standardize_inputs);
  const Eigen::MatrixXd xs = stdz.apply(x);
  const Eigen::VectorXd y_mean = y.colwise().mean().transpose();
  const Eigen::MatrixXd yc = y.rowwise() - y_mean.transpose();
  const double s_y = std::sqrt(yc.array().square().mean());
  const double gamma_min = std::max(opt.min_gamma, opt.min_gamma_fraction * s_y);

  SeKernelParams start = opt.initial ? *opt.initial : detail::initial_params(xs, yc, opt.kernel, gamma_min);
  if (opt.initial && opt.initial->kind != opt.kernel && opt.optimize)
    throw InvalidArgument(who + ": initial θ kernel kind differs from GpFitOptions::kernel");
  start.validate(x.cols());
  if (opt.optimize && start.gamma() <= gamma_min) start.log_gamma = std::log(gamma_min * 1.5);

  GpFitReport rep;
  rep.activity = activity;
  rep.gamma_lower_bound = gamma_min;
  GpLikelihood lik(xs, yc, start.kind);
  const double g2min = gamma_min * gamma_min;

  // Optimisation coordinates u: θ's vector with the last entry replaced by u, γ² = γ_min² + exp(2u).
  auto to_u = [&](const SeKernelParams& p) {
    Eigen::VectorXd u = p.to_vector();
    const double g2 = std::exp(2.0 * p.log_gamma);
    u(u.size() - 1) = 0.5 * std::log(std::max(g2 - g2min, 1e-300));
    return u;
  };
  auto from_u = [&](const Eigen::VectorXd& u) {
    Eigen::VectorXd v = u;
    v(v.size() - 1) = 0.5 * std::log(g2min + std::exp(2.0 * u(u.size() - 1)));
    return SeKernelParams::from_vector(start.kind, v);
  };

  // Jitter for the whole optimisation: the smallest ladder step that factorises K at the start.
  double jitter = 0.0;
  {
    Eigen::MatrixXd chol;
    jitter = detail::factorize_with_jitter(start, xs, 0.0, opt, chol, who);
  }

  Eigen::VectorXd grad_theta;
  auto objective = [&](const Eigen::VectorXd& u, Eigen::VectorXd& grad) {
    const SeKernelParams p = from_u(u);
    if (!p.to_vector().allFinite()) {
      grad.setConstant(u.size(), std::numeric_limits<double>::quiet_NaN());
      return std::numeric_limits<double>::infinity();
    }
    const double f = lik.evaluate(p, &grad_theta, jitter);
    grad = grad_theta;
    // Chain rule for the γ coordinate: d log γ / du = exp(2u) / (γ_min² + exp(2u)).
    const double e2u = std::exp(2.0 * u(u.size() - 1));
    grad(grad.size() - 1) *= e2u / (g2min + e2u);
    return f;
  };

  SeKernelParams best = start;
  {
    Eigen::VectorXd g;
    rep.initial_nll = objective(to_u(start), g);
    rep.nll = rep.initial_nll;
    rep.gradient_norm = g.norm();
  }
  rep.stop_reason = "not_optimized";
  if (opt.optimize) {
    detail::NormalStream normal(opt.seed);
    CgOptions cg = opt.cg;
    cg.gradient_tolerance = std::max(
        cg.gradient_tolerance, opt.relative_gradient_tolerance * static_cast<double>(x.rows() * y.cols()));
    double best_f = std::numeric_limits<double>::infinity();
    for (int run = 0; run <= opt.restarts; ++run) {
      Eigen::VectorXd u0 = to_u(start);
      if (run > 0) {
        for (Eigen::Index i = 0; i < u0.size(); ++i) u0(i) += opt.restart_spread * normal.next();
      }
      const CgResult r = minimize_cg(objective, u0, cg);
      rep.iterations += r.iterations;
      rep.evaluations += r.evaluations;
      if (run > 0) ++rep.restarts;
      if (std::isfinite(r.f) && r.f < best_f) {
        best_f = r.f;
        best = from_u(r.x);
        rep.nll = r.f;
        rep.gradient_norm = r.gradient_norm();
        rep.converged = r.converged();
        rep.stop_reason = cg_stop_name(r.stop);
      }
    }
    if (!std::isfinite(best_f))
      throw NumericalError(who + ": the likelihood is not finite at any point the optimiser tried");
  }
  GpFitResult res;
  res.model = make_gp_model(activity, x, y, best, stdz, opt, jitter);
  rep.jitter = res.model.jitter;
  rep.params = best;
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.report = rep;
  return res;
}

}  // namespace imupose
