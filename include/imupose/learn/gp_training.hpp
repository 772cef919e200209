// Training a GP for one activity (paper Section 2.3, Eq. 5): the model type and its prediction are in
// gp_model.hpp; this header is what training adds on top of it.
//
// train_gp: inputs are standardised per feature (Standardizer, unless disabled), targets are centred by
// their mean ȳ (Section 2.1), and θ = (α, β, γ) of the SE kernel (Eq. 1), shared by all D outputs, is
// found by minimising the negative log marginal likelihood (Eq. 5, GpObjective) from a data-driven
// start, refined first by a fit on a subset of the rows (gp_warm_start.hpp), and optional random
// restarts. The optimiser is BFGS (minimize_bfgs: one value and one gradient per step near the optimum,
// so about half the likelihood work of CG) or, as an option, the paper's nonlinear conjugate gradients
// (minimize_cg, after Rasmussen's minimize.m). The result is the GpModel prediction needs, taken from
// the likelihood's factor at the optimum, and a fit report.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "imupose/core/detail/random.hpp"
#include "imupose/core/error.hpp"
#include "imupose/core/standardizer.hpp"
#include "imupose/learn/bfgs_minimizer.hpp"
#include "imupose/learn/cg_minimizer.hpp"
#include "imupose/learn/gp_likelihood.hpp"
#include "imupose/learn/gp_model.hpp"
#include "imupose/learn/gp_objective.hpp"
#include "imupose/learn/gp_warm_start.hpp"
#include "imupose/learn/se_kernel.hpp"

namespace imupose {

/// Minimiser of the NLL over log θ.
enum class GpOptimizer : std::uint8_t {
  kBfgs = 0,  ///< quasi-Newton with a value-only backtracking line search (bfgs_minimizer.hpp)
  kCg = 1,    ///< the paper's conjugate gradients after Rasmussen's minimize.m (cg_minimizer.hpp)
};

inline const char* gp_optimizer_name(GpOptimizer o) noexcept {
  return o == GpOptimizer::kCg ? "cg" : "bfgs";
}

struct GpTrainOptions {
  KernelKind kernel = KernelKind::kIsotropic;
  GpOptimizer optimizer = GpOptimizer::kBfgs;
  /// Threads of the likelihood's dense kernels, the caller's included (0: hardware concurrency). The
  /// fitted θ is bitwise the same for any number.
  unsigned threads = 1;
  bool standardize_inputs = true;
  /// Starting θ (standardised input space). Default: from the data (see train_gp).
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
  /// Rows of the warm-start fit (gp_warm_start.hpp: θ is first fitted on this many evenly spaced rows,
  /// at most M/4, and the full fit starts from there with that fit's curvature); below
  /// kMinWarmStartRows (e.g. 0, or M < 128) the fit starts from the data-driven θ directly. Restarts
  /// start from the data-driven θ either way.
  int warm_start_rows = 256;
  /// Additional CG runs from perturbed starting points (log θ + N(0, restart_spread²)); best NLL wins.
  int restarts = 0;
  double restart_spread = 1.0;
  std::uint64_t seed = 1;
  /// Limits and tolerances of the two optimisers. The effective gradient tolerance is
  /// max(gradient_tolerance, relative_gradient_tolerance · M · D): the NLL is a sum over M·D terms,
  /// so its gradient and curvature grow with M·D and an absolute tolerance would be needlessly strict
  /// for large problems (a remaining gradient g changes the NLL by about g²/(2·curvature)).
  CgOptions cg{200, 600, 1e-6, 1e-12, 1.0};
  BfgsOptions bfgs{200, 600, 1e-6, 1e-12, 2.0, 0.5};
  double relative_gradient_tolerance = 1e-6;
  /// Jitter ladder for a failing Cholesky factorisation: 0, then relative_jitter_start · s, ×10 per step
  /// up to relative_jitter_max · s, with s = α² + γ² (the diagonal of K). Beyond: NumericalError.
  double relative_jitter_start = 1e-10;
  double relative_jitter_max = 1e-4;
};

struct GpTrainReport {
  std::string activity;
  std::string optimizer;           ///< gp_optimizer_name() of the optimiser used ("" when not optimised)
  int iterations = 0;              ///< CG line searches or BFGS steps (all runs)
  int evaluations = 0;             ///< likelihood values, i.e. Cholesky factorisations (all runs)
  int gradient_evaluations = 0;    ///< likelihood gradients (CG: one per value; all runs)
  int restarts = 0;                ///< additional runs done
  int warm_start_rows = 0;         ///< rows of the warm-start fit (0: none)
  int warm_start_evaluations = 0;  ///< likelihood values of the warm-start fit (not in `evaluations`)
  double nll = 0.0;                ///< final NLL (Eq. 5 with constant, D/2·log|K|)
  double initial_nll = 0.0;        ///< NLL where the (first) optimisation started: the warm start's θ if any
  double gradient_norm = 0.0;  ///< |∂NLL/∂log θ| at the result (γ-bound coordinate, see GpTrainOptions)
  bool converged = false;
  std::string stop_reason;  ///< cg_stop_name() of the best run (both optimisers), or "not_optimized"
  double jitter = 0.0;      ///< absolute jitter added to K's diagonal (0 if none needed)
  double seconds = 0.0;
  double gamma_lower_bound = 0.0;
  SeKernelParams params;  ///< θ found (standardised input space)
};

struct GpTrainResult {
  GpModel model;
  GpTrainReport report;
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

/// Steps of the jitter ladder before giving up: the default ladder (1e-10 → 1e-4, ×10) needs 7; the cap
/// keeps the loop finite whatever the options say (a ratio max/start of 1e300 would be 300 steps).
inline constexpr int kMaxJitterSteps = 40;

/// Steps jitter through the ladder of GpTrainOptions, from `first_jitter`, until `try_factor(jitter)`
/// (a factorisation of K_f + (γ² + jitter)·I) succeeds, and returns that jitter. Throws NumericalError
/// beyond the bound, after kMaxJitterSteps, or when s = α² + γ² is not a finite positive number (then
/// no jitter bound is meaningful and ×10 would never exceed an infinite one).
template <typename TryFactor>
double climb_jitter_ladder(const SeKernelParams& p, double first_jitter, const GpTrainOptions& opt,
                           const std::string& who, TryFactor&& try_factor) {
  const double s = std::exp(2.0 * p.log_alpha) + std::exp(2.0 * p.log_gamma);
  const double max_jitter = opt.relative_jitter_max * s;
  if (!std::isfinite(s) || !(s > 0.0) || !std::isfinite(max_jitter) || !std::isfinite(first_jitter) ||
      first_jitter < 0.0)
    throw NumericalError(who + ": kernel diagonal alpha^2 + gamma^2 = " + std::to_string(s) + " (alpha " +
                         std::to_string(std::exp(p.log_alpha)) + ", gamma " +
                         std::to_string(std::exp(p.log_gamma)) +
                         ") is not a finite positive number; lower min_gamma or rescale the targets");
  if (!(opt.relative_jitter_start > 0.0) || !(opt.relative_jitter_max >= opt.relative_jitter_start))
    throw InvalidArgument(who + ": jitter ladder needs 0 < relative_jitter_start <= relative_jitter_max");
  double jitter = first_jitter;
  for (int step = 0;; ++step) {
    if (try_factor(jitter)) return jitter;
    const double next = jitter == 0.0 ? opt.relative_jitter_start * s : jitter * 10.0;
    if (next > max_jitter * (1 + 1e-12) || step >= kMaxJitterSteps)
      throw NumericalError(who + ": Cholesky factorisation of K failed even with jitter " +
                           std::to_string(jitter) + " (bound " + std::to_string(max_jitter) +
                           " = relative_jitter_max " + std::to_string(opt.relative_jitter_max) +
                           " x (alpha^2 + gamma^2), " + std::to_string(step + 1) +
                           " attempts); inputs may be duplicated with gamma ~ 0");
    jitter = next;
  }
}

/// Factorises K = K_f + (γ² + jitter)·I into `chol` (lower, strict upper part zero), stepping jitter
/// through the ladder (climb_jitter_ladder). Returns the jitter used.
inline double factorize_with_jitter(const SeKernelParams& p, const Eigen::MatrixXd& xs, double first_jitter,
                                    const GpTrainOptions& opt, Eigen::MatrixXd& chol,
                                    const std::string& who) {
  Eigen::MatrixXd k;
  return climb_jitter_ladder(p, first_jitter, opt, who, [&](double jitter) {
    if (k.size() == 0) k = se_kernel_matrix(p, xs);
    chol = k;
    chol.diagonal().array() += jitter;
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(chol);
    if (llt.info() != Eigen::Success || !chol.diagonal().allFinite() || (chol.diagonal().array() <= 0).any())
      return false;
    chol.triangularView<Eigen::StrictlyUpper>().setZero();
    return true;
  });
}

}  // namespace detail

/// Builds the model at a fixed θ (standardised input space) without optimisation. `x` raw inputs, `y`
/// targets, `standardizer` fitted beforehand (Standardizer::identity for none).
inline GpModel make_gp_model(const std::string& activity, const Eigen::Ref<const Eigen::MatrixXd>& x,
                             const Eigen::Ref<const Eigen::MatrixXd>& y, const SeKernelParams& params,
                             const Standardizer& standardizer, const GpTrainOptions& opt = {},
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
/// centres, minimises the NLL over log θ with BFGS or CG (plus optional restarts), and factorises K at the
/// optimum.
inline GpTrainResult train_gp(const std::string& activity, const Eigen::Ref<const Eigen::MatrixXd>& x,
                              const Eigen::Ref<const Eigen::MatrixXd>& y, const GpTrainOptions& opt = {}) {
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
  // γ_min² enters K's diagonal and the reparameterisation; beyond ~1e154 it is not a double.
  if (!std::isfinite(gamma_min * gamma_min)) {
    char value[32];
    std::snprintf(value, sizeof value, "%.3g", gamma_min);
    throw InvalidArgument(who + ": gamma lower bound " + value +
                          " is too large (its square overflows); min_gamma is in target units (radians)");
  }

  SeKernelParams start = opt.initial ? *opt.initial : detail::initial_params(xs, yc, opt.kernel, gamma_min);
  if (opt.initial && opt.initial->kind != opt.kernel && opt.optimize)
    throw InvalidArgument(who + ": initial θ kernel kind differs from GpTrainOptions::kernel");
  start.validate(x.cols());
  if (opt.optimize && start.gamma() <= gamma_min) start.log_gamma = std::log(gamma_min * 1.5);

  GpTrainReport rep;
  rep.activity = activity;
  rep.gamma_lower_bound = gamma_min;
  GpObjective objective(xs, yc, start.kind, gamma_min, opt.threads);
  GpLikelihood& lik = objective.likelihood();
  const Eigen::VectorXd u_start = objective.to_u(start);
  std::optional<GpWarmStart> warm;
  if (opt.optimize) {
    warm = gp_warm_start(xs, yc, start.kind, gamma_min, u_start,
                         warm_start_rows(xs.rows(), std::max(0, opt.warm_start_rows)), opt.bfgs,
                         opt.relative_gradient_tolerance);
  }
  // Where the first optimisation run starts: the warm start's optimum, else the data-driven start.
  // Probing the jitter exactly there (from_u(u_first), not start, which differs by rounding) leaves the
  // factor in the likelihood for the optimiser's first evaluation.
  const Eigen::VectorXd u_first = warm ? warm->u : u_start;
  const SeKernelParams first = opt.optimize ? objective.from_u(u_first) : start;
  // Jitter for the whole optimisation: the smallest ladder step that factorises K there.
  const auto probe = [&](double j) { return std::isfinite(lik.evaluate(first, nullptr, j)); };
  objective.set_jitter(detail::climb_jitter_ladder(first, 0.0, opt, who, probe));
  const double jitter = objective.jitter();

  SeKernelParams best = start;
  {
    Eigen::VectorXd g;
    rep.initial_nll = objective(opt.optimize ? u_first : u_start, &g);
    rep.nll = rep.initial_nll;
    rep.gradient_norm = g.norm();
  }
  if (warm) {
    rep.warm_start_rows = static_cast<int>(warm->rows);
    rep.warm_start_evaluations = warm->evaluations;
  }
  rep.stop_reason = "not_optimized";
  if (opt.optimize) {
    rep.optimizer = gp_optimizer_name(opt.optimizer);
    detail::SplitMix64Normals normal(opt.seed);  // reproducible on every platform
    const double tolerance_floor = opt.relative_gradient_tolerance * static_cast<double>(x.rows() * y.cols());
    CgOptions cg = opt.cg;
    cg.gradient_tolerance = std::max(cg.gradient_tolerance, tolerance_floor);
    BfgsOptions bfgs = opt.bfgs;
    bfgs.gradient_tolerance = std::max(bfgs.gradient_tolerance, tolerance_floor);
    auto cg_objective = [&](const Eigen::VectorXd& u, Eigen::VectorXd& grad) { return objective(u, &grad); };
    double best_f = std::numeric_limits<double>::infinity();
    for (int run = 0; run <= opt.restarts; ++run) {
      Eigen::VectorXd u0 = run == 0 ? u_first : u_start;
      if (run > 0) {
        for (Eigen::Index i = 0; i < u0.size(); ++i) u0(i) += opt.restart_spread * normal.next();
      }
      BfgsResult r;
      if (opt.optimizer == GpOptimizer::kCg) {
        static_cast<CgResult&>(r) = minimize_cg(cg_objective, u0, cg);
        r.gradient_evaluations = r.evaluations;  // CG takes a gradient with every value
      } else {
        r = minimize_bfgs(objective, u0, bfgs, run == 0 && warm ? &warm->inverse_hessian : nullptr);
      }
      rep.iterations += r.iterations;
      rep.evaluations += r.evaluations;
      rep.gradient_evaluations += r.gradient_evaluations;
      if (run > 0) ++rep.restarts;
      if (std::isfinite(r.f) && r.f < best_f) {
        best_f = r.f;
        best = objective.from_u(r.x);
        rep.nll = r.f;
        rep.gradient_norm = r.gradient_norm();
        rep.converged = r.converged();
        rep.stop_reason = cg_stop_name(r.stop);
      }
    }
    if (!std::isfinite(best_f))
      throw NumericalError(who + ": the likelihood is not finite at any point the optimiser tried");
  }
  GpTrainResult res;
  GpModel& model = res.model;
  model.activity = activity;
  model.params = best;
  model.input_standardizer = stdz;
  model.x_train = xs;
  model.y_mean = y_mean;
  model.jitter = jitter;
  // The likelihood's factor at the optimum (usually the last point evaluated) is the model's; should it
  // fail there after all, the model is factorised on its own, climbing the jitter ladder.
  if (!lik.factor_and_weights(best, jitter, model.chol_lower, model.weights))
    model = make_gp_model(activity, x, y, best, stdz, opt, jitter);
  rep.jitter = res.model.jitter;
  rep.params = best;
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.report = rep;
  return res;
}

}  // namespace imupose
