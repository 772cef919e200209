// Warm start of the GP fit from a fit on an evenly thinned subset of the training rows.
//
// Why it works: the NLL (Eq. 5) is a sum over the data, and on every k-th row of the same data its
// optimum in log θ lies close to the full one (the signal level α and the noise level γ are properties
// of the data; the length-scale β shrinks only slowly as the sampling gets denser), while its curvature
// grows with the number of rows. So the subset's optimum is a start a few steps from the full optimum,
// and the subset's BFGS inverse Hessian, scaled by (M_sub/M)^¾, a first curvature estimate that makes
// the full fit's first step quasi-Newton instead of a short steepest-descent step. The exponent is
// measured, not derived: the γ direction's curvature grows about like M (every row carries noise), the
// α and β directions' more slowly (denser samples of a smooth function add less about its scales);
// at M = 500, M_sub = 125 the full fit's final inverse Hessian is the subset's × 0.65 in α and × 0.18
// in γ, and ¾ took the fewest full evaluations at M = 250-1000. A subset of M/4 rows costs 1/64 of a full
// evaluation (the factorisations are O(M³)), and the full fit then needs about half the evaluations
// (docs/training.md).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <optional>

#include "imupose/learn/bfgs_minimizer.hpp"
#include "imupose/learn/gp_objective.hpp"
#include "imupose/learn/se_kernel.hpp"

namespace imupose {

/// Fewer rows than this make no useful subset (and problems that small are cheap to fit directly).
inline constexpr Eigen::Index kMinWarmStartRows = 32;

struct GpWarmStart {
  Eigen::VectorXd u;                ///< the subset's optimum, in GpObjective's coordinates
  Eigen::MatrixXd inverse_hessian;  ///< the subset's final BFGS inverse Hessian × (M_sub / M)^¾
  Eigen::Index rows = 0;            ///< M_sub
  int evaluations = 0;              ///< likelihood values on the subset
  int gradient_evaluations = 0;     ///< likelihood gradients on the subset
};

/// M_sub for M rows: min(max_rows, M / 4), or 0 (no warm start) when that is below kMinWarmStartRows.
[[nodiscard]] inline Eigen::Index warm_start_rows(Eigen::Index m, Eigen::Index max_rows) noexcept {
  const Eigen::Index rows = std::min(max_rows, m / 4);
  return rows >= kMinWarmStartRows ? rows : 0;
}

/// Fits θ on `rows` evenly spaced rows (i = ⌊k·M/rows⌋) of the standardised inputs `xs` and centred
/// targets `yc` with BFGS from `u_start`, with the full fit's γ lower bound and options (the gradient
/// tolerance scaled to the subset's M_sub·D as the full fit scales it). Single-threaded: at M_sub ≤ 256
/// the dense kernels are too small to share. Returns nothing when the subset's K is not positive
/// definite at the start without jitter or the fit ends on a non-finite value: the full fit then starts
/// from u_start as without a warm start.
[[nodiscard]] inline std::optional<GpWarmStart> gp_warm_start(const Eigen::Ref<const Eigen::MatrixXd>& xs,
                                                              const Eigen::Ref<const Eigen::MatrixXd>& yc,
                                                              KernelKind kind, double gamma_min,
                                                              const Eigen::VectorXd& u_start,
                                                              Eigen::Index rows, BfgsOptions bfgs,
                                                              double relative_gradient_tolerance) {
  const Eigen::Index m = xs.rows();
  if (rows < 1 || rows > m) return std::nullopt;
  Eigen::MatrixXd xsub(rows, xs.cols());
  Eigen::MatrixXd ysub(rows, yc.cols());
  for (Eigen::Index k = 0; k < rows; ++k) {
    const Eigen::Index i = k * m / rows;
    xsub.row(k) = xs.row(i);
    ysub.row(k) = yc.row(i);
  }
  GpObjective objective(xsub, ysub, kind, gamma_min, 1);
  if (!std::isfinite(objective(u_start, nullptr))) return std::nullopt;
  bfgs.gradient_tolerance =
      std::max(bfgs.gradient_tolerance, relative_gradient_tolerance * static_cast<double>(rows * yc.cols()));
  const BfgsResult r = minimize_bfgs(objective, u_start, bfgs);
  if (!std::isfinite(r.f) || !r.x.allFinite() || !r.inverse_hessian.allFinite() ||
      r.inverse_hessian.size() == 0)
    return std::nullopt;
  GpWarmStart w;
  w.u = r.x;
  w.inverse_hessian = r.inverse_hessian * std::pow(static_cast<double>(rows) / static_cast<double>(m), 0.75);
  w.rows = rows;
  w.evaluations = r.evaluations;
  w.gradient_evaluations = r.gradient_evaluations;
  return w;
}

}  // namespace imupose
