// Quasi-Newton (BFGS) minimiser for smooth objectives of a few variables, such as the GP's three log
// hyperparameters, where an evaluation is expensive and a value costs less than a gradient.
//
// Each iteration steps along d = −H g, H the BFGS inverse-Hessian approximation (Nocedal & Wright 2006,
// Eq. 6.17), scaled after the first step by sᵀy / yᵀy (their Eq. 6.20). The line search is a backtracking
// Armijo search on values only (sufficient decrease f(x + t d) ≤ f(x) + c₁ t gᵀd, c₁ = 1e-4; a rejected
// step is shortened by the minimiser of the quadratic through f(x), gᵀd and the trial value, kept within
// [0.1 t, 0.5 t]); the gradient is requested only at the accepted point. Near the optimum the unit step
// is accepted, so an iteration costs one value and one gradient, against the 2-4 gradient evaluations of
// a line search that checks the curvature condition as CG's must. An update that would break positive
// definiteness (sᵀy ≤ 0, possible without the curvature condition) is skipped. A step is capped so that
// no coordinate moves by more than max_step (log θ: a factor e^max_step).
//
// The objective is `double f(const Eigen::VectorXd& x, Eigen::VectorXd* grad)`: it returns the value and
// writes the gradient when grad is non-null; a non-finite value means "x is not usable" (e.g. the
// Cholesky factorisation failed there) and makes the line search step back. Stop reasons are those of
// the CG minimiser (CgStop), so callers report both alike.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "imupose/core/error.hpp"
#include "imupose/learn/cg_minimizer.hpp"

namespace imupose {

struct BfgsOptions {
  int max_iterations = 200;   ///< accepted steps
  int max_evaluations = 500;  ///< objective values (a gradient at an already evaluated point is not counted)
  /// Converged when the largest gradient component is <= gradient_tolerance.
  double gradient_tolerance = 1e-6;
  /// Converged when an accepted step lowers f by <= function_tolerance * max(1, |f|).
  double function_tolerance = 1e-12;
  /// No coordinate moves by more than this in one step.
  double max_step = 2.0;
  /// The first step (along −g) moves the largest coordinate by this much.
  double first_step = 0.5;
};

/// CG's result (best point, value, gradient, counts, stop reason) plus the gradients requested: BFGS asks
/// for a gradient only at accepted points, so evaluations counts values.
struct BfgsResult : CgResult {
  int gradient_evaluations = 0;
  /// The inverse-Hessian approximation at the end (empty when the start was not finite): the curvature
  /// a related problem can start from.
  Eigen::MatrixXd inverse_hessian;
};

/// Minimises from x_start. `initial_inverse_hessian` (optional, n×n, symmetric positive definite), e.g.
/// a scaled BfgsResult::inverse_hessian of a smaller problem of the same shape, replaces the first
/// steepest-descent step and the Eq. 6.20 scaling: the first step is then quasi-Newton already.
template <typename Objective>
BfgsResult minimize_bfgs(Objective&& objective, const Eigen::Ref<const Eigen::VectorXd>& x_start,
                         const BfgsOptions& opt = {},
                         const Eigen::MatrixXd* initial_inverse_hessian = nullptr) {
  constexpr double kArmijo = 1e-4;
  constexpr int kMaxBacktracks = 30;
  if (opt.max_iterations < 1 || opt.max_evaluations < 1)
    throw InvalidArgument("minimize_bfgs: max_iterations and max_evaluations must be >= 1");
  if (!(opt.max_step > 0) || !(opt.first_step > 0))
    throw InvalidArgument("minimize_bfgs: max_step and first_step must be > 0");
  const Eigen::Index n = x_start.size();
  if (initial_inverse_hessian != nullptr &&
      (initial_inverse_hessian->rows() != n || initial_inverse_hessian->cols() != n ||
       !initial_inverse_hessian->allFinite()))
    throw InvalidArgument("minimize_bfgs: the initial inverse Hessian must be a finite " + std::to_string(n) +
                          "x" + std::to_string(n) + " matrix");
  BfgsResult res;
  res.x = x_start;
  Eigen::VectorXd g(n);
  res.f = objective(res.x, &g);
  res.evaluations = 1;
  res.gradient_evaluations = 1;
  res.gradient = g;
  auto finite = [](double f, const Eigen::VectorXd& v) { return std::isfinite(f) && v.allFinite(); };
  if (!finite(res.f, g)) {
    res.stop = CgStop::kNonFiniteStart;
    return res;
  }
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
  if (n == 0 || g.cwiseAbs().maxCoeff() <= opt.gradient_tolerance) {
    res.stop = CgStop::kGradientTolerance;
    res.inverse_hessian = initial_inverse_hessian != nullptr ? *initial_inverse_hessian : identity;
    return res;
  }
  auto initial_h = [&](const Eigen::VectorXd& grad) {
    return Eigen::MatrixXd(identity * (opt.first_step / grad.cwiseAbs().maxCoeff()));
  };
  // A given H counts as curvature already learned: its direction failing falls back to −g (below).
  const bool given = initial_inverse_hessian != nullptr;
  Eigen::MatrixXd h = given ? *initial_inverse_hessian : initial_h(g);
  bool h_is_initial = !given;
  bool scaled = given;
  Eigen::VectorXd trial(n), g_new(n);
  while (true) {
    if (res.iterations >= opt.max_iterations) {
      res.stop = CgStop::kIterationLimit;
      break;
    }
    Eigen::VectorXd d = -h * g;
    double slope = g.dot(d);
    if (!(slope < 0)) {  // H lost positive definiteness to rounding: steepest descent
      h = initial_h(g);
      h_is_initial = true;
      d = -h * g;
      slope = g.dot(d);
    }
    double t = std::min(1.0, opt.max_step / d.cwiseAbs().maxCoeff());
    bool accepted = false;
    double f_new = std::numeric_limits<double>::infinity();
    for (int k = 0; k < kMaxBacktracks && res.evaluations < opt.max_evaluations; ++k) {
      trial = res.x + t * d;
      f_new = objective(trial, nullptr);
      ++res.evaluations;
      if (std::isfinite(f_new) && f_new <= res.f + kArmijo * t * slope) {
        accepted = true;
        break;
      }
      double next = 0.5 * t;
      if (std::isfinite(f_new)) {
        const double curvature = f_new - res.f - slope * t;
        if (curvature > 0) next = std::clamp(-slope * t * t / (2.0 * curvature), 0.1 * t, 0.5 * t);
      }
      t = next;
    }
    if (accepted) {
      f_new = objective(trial, &g_new);
      ++res.gradient_evaluations;
      accepted = finite(f_new, g_new);
    }
    if (!accepted) {
      if (res.evaluations >= opt.max_evaluations) {
        res.stop = CgStop::kEvaluationLimit;
        break;
      }
      if (h_is_initial) {  // even a short steepest-descent step does not decrease f
        res.stop = CgStop::kLineSearchFailed;
        break;
      }
      h = initial_h(g);  // the quasi-Newton direction failed: retry along −g once
      h_is_initial = true;
      continue;
    }
    ++res.iterations;
    const Eigen::VectorXd s = trial - res.x;
    const Eigen::VectorXd y = g_new - g;
    const double sy = s.dot(y);
    if (sy > 1e-12 * s.norm() * y.norm()) {
      if (!scaled) {  // Nocedal & Wright Eq. 6.20: H₀ = sᵀy / yᵀy · I before the first update
        h = identity * (sy / y.squaredNorm());
        scaled = true;
      }
      const double rho = 1.0 / sy;
      const Eigen::MatrixXd v = identity - rho * y * s.transpose();
      h = v.transpose() * h * v + rho * s * s.transpose();
      h_is_initial = false;
    }
    const double decrease = res.f - f_new;
    res.x = trial;
    res.f = f_new;
    g = g_new;
    res.gradient = g;
    if (g.cwiseAbs().maxCoeff() <= opt.gradient_tolerance) {
      res.stop = CgStop::kGradientTolerance;
      break;
    }
    if (decrease <= opt.function_tolerance * std::max(1.0, std::abs(res.f))) {
      res.stop = CgStop::kFunctionTolerance;
      break;
    }
    if (res.evaluations >= opt.max_evaluations) {
      res.stop = CgStop::kEvaluationLimit;
      break;
    }
  }
  res.inverse_hessian = h;
  return res;
}

}  // namespace imupose
