// Nonlinear conjugate-gradient minimiser: Polak-Ribière directions with a line search that uses cubic
// extrapolation and quadratic/cubic interpolation until the strong Wolfe conditions hold
// (|f'(t)| <= -σ f'(0) and f(t) <= f(0) + ρ t f'(0), σ = 0.1, ρ = σ/2). This is a C++ transcription of
// Carl Rasmussen's `minimize.m` (the optimiser shipped with Rasmussen & Williams, "Gaussian Processes
// for Machine Learning", MIT Press 2006; gpml toolbox), with the same constants, the same handling of
// failed evaluations (non-finite f or gradient: bisect back towards the last good point), the same
// slope-ratio initial step guess, and the same restart to steepest descent when the PR direction is not a
// descent direction or a line search fails. Two consecutive failed line searches end the run.
//
// Added to minimize.m: explicit line-search and evaluation limits together, gradient and relative
// function-change tolerances, and a result struct saying why it stopped.
//
// The objective is any callable `double f(const Eigen::VectorXd& x, Eigen::VectorXd& grad)` that writes
// the gradient (same size as x) and returns the value; it may return a non-finite value to say "x is
// not usable" (e.g. a Cholesky factorisation failed there).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "imupose/core/error.hpp"

namespace imupose {

struct CgOptions {
  int max_iterations = 200;   ///< line searches
  int max_evaluations = 500;  ///< objective evaluations (including the first)
  /// Converged when the largest gradient component is <= gradient_tolerance.
  double gradient_tolerance = 1e-6;
  /// Converged when a successful line search lowers f by <= function_tolerance * max(1, |f|).
  double function_tolerance = 1e-12;
  /// First step length along -grad is initial_step / (1 + |grad|²) as in minimize.m (`red` there).
  double initial_step = 1.0;
};

enum class CgStop {
  kGradientTolerance,  ///< converged: gradient small
  kFunctionTolerance,  ///< converged: no relative progress
  kLineSearchFailed,   ///< two consecutive line searches found no acceptable point
  kIterationLimit,     ///< max_iterations line searches done
  kEvaluationLimit,    ///< max_evaluations reached
  kNonFiniteStart,     ///< f or its gradient is not finite at the starting point
};

inline const char* cg_stop_name(CgStop s) noexcept {
  switch (s) {
    case CgStop::kGradientTolerance:
      return "gradient_tolerance";
    case CgStop::kFunctionTolerance:
      return "function_tolerance";
    case CgStop::kLineSearchFailed:
      return "line_search_failed";
    case CgStop::kIterationLimit:
      return "iteration_limit";
    case CgStop::kEvaluationLimit:
      return "evaluation_limit";
    case CgStop::kNonFiniteStart:
      return "non_finite_start";
  }
  return "unknown";
}

struct CgResult {
  Eigen::VectorXd x;  ///< best point found
  double f = std::numeric_limits<double>::infinity();
  Eigen::VectorXd gradient;  ///< gradient at x
  int iterations = 0;        ///< line searches started
  int evaluations = 0;       ///< objective calls
  CgStop stop = CgStop::kIterationLimit;
  [[nodiscard]] bool converged() const noexcept {
    return stop == CgStop::kGradientTolerance || stop == CgStop::kFunctionTolerance;
  }
  [[nodiscard]] double gradient_norm() const { return gradient.size() ? gradient.norm() : 0.0; }
};

template <typename Objective>
CgResult minimize_cg(Objective&& objective, const Eigen::Ref<const Eigen::VectorXd>& x_start,
                     const CgOptions& opt = {}) {
  // Constants of minimize.m.
  constexpr double kInt = 0.1;       // don't reevaluate within 0.1 of the limit of the current bracket
  constexpr double kExt = 3.0;       // extrapolate maximum 3 times the current step size
  constexpr int kMax = 20;           // max 20 function evaluations per line search
  constexpr double kRatio = 10;      // maximum allowed slope ratio
  constexpr double kSig = 0.1;       // σ of the strong Wolfe curvature condition
  constexpr double kRho = kSig / 2;  // ρ of the sufficient-decrease condition
  constexpr double kTiny = std::numeric_limits<double>::min();

  if (opt.max_iterations < 1 || opt.max_evaluations < 1)
    throw InvalidArgument("minimize_cg: max_iterations and max_evaluations must be >= 1");
  const Eigen::Index n = x_start.size();
  CgResult res;
  Eigen::VectorXd x = x_start;
  Eigen::VectorXd df0(n);
  double f0 = objective(x, df0);
  res.evaluations = 1;
  res.x = x;
  res.f = f0;
  res.gradient = df0;
  auto finite = [](double f, const Eigen::VectorXd& g) { return std::isfinite(f) && g.allFinite(); };
  if (!finite(f0, df0)) {
    res.stop = CgStop::kNonFiniteStart;
    return res;
  }
  if (df0.size() == 0 || df0.cwiseAbs().maxCoeff() <= opt.gradient_tolerance) {
    res.stop = CgStop::kGradientTolerance;
    return res;
  }

  Eigen::VectorXd s = -df0;      // search direction
  double d0 = -s.squaredNorm();  // slope f'(0) along s
  double x3 = opt.initial_step / (1.0 - d0);
  bool ls_failed = false;
  Eigen::VectorXd df3(n), trial(n);
  Eigen::VectorXd best_x(n), best_df(n);

  while (true) {
    if (res.iterations >= opt.max_iterations) {
      res.stop = CgStop::kIterationLimit;
      break;
    }
    if (res.evaluations >= opt.max_evaluations) {
      res.stop = CgStop::kEvaluationLimit;
      break;
    }
    ++res.iterations;
    best_x = x;
    double best_f = f0;
    best_df = df0;
    int budget = std::min(kMax, opt.max_evaluations - res.evaluations);

    double x1 = 0, f1 = f0, d1 = d0;
    double x2 = 0, f2 = f0, d2 = d0;
    double f3 = f0, d3 = d0;
    double x4 = 0, f4 = f0, d4 = d0;
    df3 = df0;
    bool have_x4 = false;
    auto keep_if_best = [&](double f) {  // minimize.m keeps the best point of a failed line search
      if (f < best_f) {
        best_x = trial;
        best_f = f;
        best_df = df3;
      }
    };
    auto eval_at = [&](double t) {
      trial = x + t * s;
      const double f = objective(trial, df3);
      ++res.evaluations;
      --budget;
      return f;
    };

    // Extrapolation: grow the step until the slope becomes positive enough or f rises.
    while (true) {
      x2 = 0;
      f2 = f0;
      d2 = d0;
      f3 = f0;
      df3 = df0;
      bool success = false;
      while (!success && budget > 0) {
        f3 = eval_at(x3);
        if (finite(f3, df3)) {
          success = true;
        } else {
          x3 = (x2 + x3) / 2;  // bisect back towards the last good point
        }
      }
      if (!success) {  // no finite point found along s: treat as a failed line search
        f3 = std::numeric_limits<double>::infinity();
        d3 = std::numeric_limits<double>::infinity();
        break;
      }
      keep_if_best(f3);
      d3 = df3.dot(s);
      if (d3 > kSig * d0 || f3 > f0 + x3 * kRho * d0 || budget == 0) break;
      x1 = x2;
      f1 = f2;
      d1 = d2;
      x2 = x3;
      f2 = f3;
      d2 = d3;
      // Cubic extrapolation.
      const double a = 6 * (f1 - f2) + 3 * (d2 + d1) * (x2 - x1);
      const double b = 3 * (f2 - f1) - (2 * d1 + d2) * (x2 - x1);
      const double disc = b * b - a * d1 * (x2 - x1);
      double next = disc >= 0 ? x1 - d1 * (x2 - x1) * (x2 - x1) / (b + std::sqrt(disc))
                              : std::numeric_limits<double>::quiet_NaN();
      if (!std::isfinite(next) || next < 0 || next > x2 * kExt) {
        next = x2 * kExt;
      } else if (next < x2 + kInt * (x2 - x1)) {
        next = x2 + kInt * (x2 - x1);
      }
      x3 = next;
    }

    // Interpolation: shrink the bracket [x2, x4] until the strong Wolfe conditions hold.
    while (std::isfinite(f3) && (std::abs(d3) > -kSig * d0 || f3 > f0 + x3 * kRho * d0) && budget > 0) {
      if (d3 > 0 || f3 > f0 + x3 * kRho * d0) {
        x4 = x3;
        f4 = f3;
        d4 = d3;
        have_x4 = true;
      } else {
        x2 = x3;
        f2 = f3;
        d2 = d3;
      }
      if (!have_x4) {  // cannot happen after the extrapolation loop, kept for safety
        x4 = x2 * kExt;
        f4 = f2;
        d4 = d2;
      }
      double next;
      if (f4 > f0) {  // quadratic interpolation
        next = x2 - (0.5 * d2 * (x4 - x2) * (x4 - x2)) / (f4 - f2 - d2 * (x4 - x2));
      } else {  // cubic interpolation
        const double a = 6 * (f2 - f4) / (x4 - x2) + 3 * (d4 + d2);
        const double b = 3 * (f4 - f2) - (2 * d2 + d4) * (x4 - x2);
        const double disc = b * b - a * d2 * (x4 - x2) * (x4 - x2);
        next = disc >= 0 ? x2 + (std::sqrt(disc) - b) / a : std::numeric_limits<double>::quiet_NaN();
      }
      if (!std::isfinite(next)) next = (x2 + x4) / 2;
      next = std::max(std::min(next, x4 - kInt * (x4 - x2)), x2 + kInt * (x4 - x2));
      x3 = next;
      f3 = eval_at(x3);
      if (!finite(f3, df3)) {  // unusable point: treat it as "too far"
        f3 = std::numeric_limits<double>::infinity();
        d3 = std::numeric_limits<double>::infinity();
        continue;
      }
      keep_if_best(f3);
      d3 = df3.dot(s);
    }

    if (std::isfinite(f3) && std::abs(d3) < -kSig * d0 && f3 < f0 + x3 * kRho * d0) {
      // Line search succeeded: move, then Polak-Ribière direction.
      const double decrease = f0 - f3;
      x = x + x3 * s;
      f0 = f3;
      const double pr = (df3.squaredNorm() - df0.dot(df3)) / df0.squaredNorm();
      s = pr * s - df3;
      df0 = df3;
      const double d_old = d0;
      d0 = df0.dot(s);
      if (d0 > 0) {  // not a descent direction: restart along the negative gradient
        s = -df0;
        d0 = -s.squaredNorm();
      }
      x3 = x3 * std::min(kRatio, d_old / (d0 - kTiny));  // slope-ratio guess of the next step
      ls_failed = false;
      if (df0.cwiseAbs().maxCoeff() <= opt.gradient_tolerance) {
        res.stop = CgStop::kGradientTolerance;
        break;
      }
      if (decrease <= opt.function_tolerance * std::max(1.0, std::abs(f0))) {
        res.stop = CgStop::kFunctionTolerance;
        break;
      }
    } else {
      // Failed: go back to the best point seen and try steepest descent once.
      x = best_x;
      f0 = best_f;
      df0 = best_df;
      if (ls_failed) {
        res.stop = CgStop::kLineSearchFailed;
        break;
      }
      if (df0.cwiseAbs().maxCoeff() <= opt.gradient_tolerance) {
        res.stop = CgStop::kGradientTolerance;
        break;
      }
      s = -df0;
      d0 = -s.squaredNorm();
      x3 = 1.0 / (1.0 - d0);
      ls_failed = true;
    }
  }
  res.x = x;
  res.f = f0;
  res.gradient = df0;
  return res;
}

}  // namespace imupose
