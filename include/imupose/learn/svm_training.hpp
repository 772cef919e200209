// Training the one-vs-all classifier of svm_model.hpp with fixed (C, gamma): the N machines by the SMO
// solver (smo_solver.hpp), in parallel, and optional Platt sigmoids on held-out decision values. The
// grid search by cross-validation and the one-call training API (train_svm) are in
// svm_cross_validation.hpp. Prediction needs none of this.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "imupose/core/error.hpp"
#include "imupose/learn/detail/parallel_for.hpp"
#include "imupose/learn/smo_solver.hpp"
#include "imupose/learn/svm_model.hpp"

namespace imupose {

/// Sigmoid parameters of P(y=+1 | f) = 1 / (1 + exp(A f + B)).
struct PlattSigmoid {
  double a = 0;
  double b = 0;
  int iterations = 0;
  bool converged = false;  ///< gradient below 1e-5 (false: iteration limit or line search failure)
};

/// Platt scaling fitted by Lin-Lin-Weng's Newton method with backtracking (their Algorithm 1, the code
/// libsvm uses): targets regularised to (N+ + 1)/(N+ + 2) and 1/(N- + 2), a Hessian shifted by 1e-12.
inline PlattSigmoid fit_platt(const Eigen::Ref<const Eigen::VectorXd>& decision,
                              const Eigen::Ref<const Eigen::VectorXi>& y) {
  if (decision.size() != y.size() || decision.size() == 0)
    throw InvalidArgument("fit_platt: " + std::to_string(decision.size()) + " decision values, " +
                          std::to_string(y.size()) + " labels");
  if (!decision.allFinite()) throw InvalidArgument("fit_platt: decision values contain NaN/Inf");
  double prior1 = 0;
  double prior0 = 0;
  for (Eigen::Index i = 0; i < y.size(); ++i) (y(i) > 0 ? prior1 : prior0) += 1;
  constexpr int kMaxIter = 100;
  constexpr double kMinStep = 1e-10;
  constexpr double kSigma = 1e-12;
  constexpr double kEps = 1e-5;
  const double hi = (prior1 + 1.0) / (prior1 + 2.0);
  const double lo = 1.0 / (prior0 + 2.0);
  const Eigen::Index l = decision.size();
  auto target = [&](Eigen::Index i) { return y(i) > 0 ? hi : lo; };
  auto objective = [&](double a, double b) {
    double f = 0;
    for (Eigen::Index i = 0; i < l; ++i) {
      const double t = decision(i) * a + b;
      f += t >= 0 ? target(i) * t + std::log1p(std::exp(-t)) : (target(i) - 1) * t + std::log1p(std::exp(t));
    }
    return f;
  };
  PlattSigmoid out;
  double a = 0;
  double b = std::log((prior0 + 1.0) / (prior1 + 1.0));
  double fval = objective(a, b);
  for (out.iterations = 0; out.iterations < kMaxIter; ++out.iterations) {
    double h11 = kSigma;
    double h22 = kSigma;
    double h21 = 0;
    double g1 = 0;
    double g2 = 0;
    for (Eigen::Index i = 0; i < l; ++i) {
      const double t = decision(i) * a + b;
      double p = 0;
      double q = 0;
      if (t >= 0) {
        p = std::exp(-t) / (1.0 + std::exp(-t));
        q = 1.0 / (1.0 + std::exp(-t));
      } else {
        p = 1.0 / (1.0 + std::exp(t));
        q = std::exp(t) / (1.0 + std::exp(t));
      }
      const double d2 = p * q;
      h11 += decision(i) * decision(i) * d2;
      h22 += d2;
      h21 += decision(i) * d2;
      const double d1 = target(i) - p;
      g1 += decision(i) * d1;
      g2 += d1;
    }
    if (std::abs(g1) < kEps && std::abs(g2) < kEps) {
      out.converged = true;
      break;
    }
    const double det = h11 * h22 - h21 * h21;
    const double da = -(h22 * g1 - h21 * g2) / det;
    const double db = -(-h21 * g1 + h11 * g2) / det;
    const double gd = g1 * da + g2 * db;
    double step = 1;
    while (step >= kMinStep) {
      const double na = a + step * da;
      const double nb = b + step * db;
      const double nf = objective(na, nb);
      if (nf < fval + 1e-4 * step * gd) {
        a = na;
        b = nb;
        fval = nf;
        break;
      }
      step /= 2;
    }
    if (step < kMinStep) {
      // Line search failed (libsvm warns here). Near the optimum this only means the Newton decrement
      // is below the rounding of the objective: count that as converged, anything else is not.
      out.converged = std::abs(gd) <= 1e-9 * (1.0 + std::abs(fval));
      break;
    }
  }
  out.a = a;
  out.b = b;
  return out;
}

/// Per-class summary of one one-vs-all training.
struct OneVsAllReport {
  std::vector<SmoResult> machines;  ///< alpha vectors dropped (empty) to keep the report small
  Eigen::Index union_support_vectors = 0;
  int hit_iteration_limit = 0;  ///< number of machines stopped by the iteration limit
};

struct OneVsAllOptions {
  double c = 1.0;
  double gamma = 1.0;
  double epsilon = 1e-3;
  std::size_t cache_bytes = 100U << 20U;  ///< total; divided among concurrently running machines
  bool shrinking = true;
  std::int64_t max_iterations = 0;
  unsigned threads = 1;  ///< machines trained in parallel (0: hardware concurrency)
  /// Optional shared kernel matrix and the table row of each frame of `z` (see SmoOptions).
  const detail::RbfKernelTable* kernel_table = nullptr;
  const std::vector<Eigen::Index>* kernel_rows = nullptr;
};

/// Trains N one-vs-all machines on already standardised features `z` (rows = frames) with labels in
/// [0, N). Classes absent from `label` get a constant machine (no support vectors, bias -1), so the
/// model can still be built on a cross-validation fold that lacks a class. Returns the model with an
/// identity standardizer (the caller sets it) and fills `report` if given.
inline SvmModel train_one_vs_all(const Eigen::Ref<const Eigen::MatrixXd>& z,
                                 const Eigen::Ref<const Eigen::VectorXi>& label,
                                 const std::vector<std::string>& class_names, const OneVsAllOptions& opt,
                                 OneVsAllReport* report = nullptr) {
  const Eigen::Index n_classes = static_cast<Eigen::Index>(class_names.size());
  const Eigen::Index l = z.rows();
  if (label.size() != l)
    throw InvalidArgument("train_one_vs_all: " + std::to_string(l) + " frames but " +
                          std::to_string(label.size()) + " labels");
  std::vector<Eigen::Index> count(static_cast<std::size_t>(n_classes), 0);
  for (Eigen::Index i = 0; i < l; ++i) {
    if (label(i) < 0 || label(i) >= n_classes)
      throw InvalidArgument("train_one_vs_all: label " + std::to_string(label(i)) + " at row " +
                            std::to_string(i) + " outside [0, " + std::to_string(n_classes) + ")");
    ++count[static_cast<std::size_t>(label(i))];
  }
  const unsigned threads = std::min<unsigned>(detail::resolve_threads(opt.threads),
                                              static_cast<unsigned>(std::max<Eigen::Index>(1, n_classes)));
  SmoOptions so;
  so.c = opt.c;
  so.gamma = opt.gamma;
  so.epsilon = opt.epsilon;
  so.cache_bytes = opt.cache_bytes / threads;
  so.shrinking = opt.shrinking;
  so.max_iterations = opt.max_iterations;
  so.kernel_table = opt.kernel_table;
  so.kernel_rows = opt.kernel_rows;
  std::vector<SmoResult> results(static_cast<std::size_t>(n_classes));
  std::vector<Eigen::VectorXi> ys(static_cast<std::size_t>(n_classes));
  detail::parallel_for(static_cast<std::size_t>(n_classes), threads, [&](std::size_t k) {
    Eigen::VectorXi& y = ys[k];
    y.resize(l);
    for (Eigen::Index i = 0; i < l; ++i) y(i) = label(i) == static_cast<int>(k) ? 1 : -1;
    if (count[k] == 0 || count[k] == l) {
      // Degenerate machine: constant decision -1 (class absent) or +1 (only class present).
      results[k].alpha = Eigen::VectorXd::Zero(l);
      results[k].b = count[k] == 0 ? -1.0 : 1.0;
      return;
    }
    results[k] = train_csvc(z, y, so);
  });
  std::vector<Eigen::Index> sv_rows;
  for (Eigen::Index i = 0; i < l; ++i)
    for (Eigen::Index k = 0; k < n_classes; ++k)
      if (results[static_cast<std::size_t>(k)].alpha(i) > 0) {
        sv_rows.push_back(i);
        break;
      }
  SvmModel m;
  m.class_names = class_names;
  m.standardizer = Standardizer::identity(z.cols());
  m.gamma = opt.gamma;
  m.c = opt.c;
  const Eigen::Index s = static_cast<Eigen::Index>(sv_rows.size());
  m.support_vectors.resize(s, z.cols());
  m.coefficients.resize(s, n_classes);
  m.bias.resize(n_classes);
  for (Eigen::Index r = 0; r < s; ++r) {
    const Eigen::Index i = sv_rows[static_cast<std::size_t>(r)];
    m.support_vectors.row(r) = z.row(i);
    for (Eigen::Index k = 0; k < n_classes; ++k)
      m.coefficients(r, k) =
          results[static_cast<std::size_t>(k)].alpha(i) * ys[static_cast<std::size_t>(k)](i);
  }
  for (Eigen::Index k = 0; k < n_classes; ++k) m.bias(k) = results[static_cast<std::size_t>(k)].b;
  if (report != nullptr) {
    report->machines = std::move(results);
    report->union_support_vectors = s;
    report->hit_iteration_limit = 0;
    for (auto& r : report->machines) {
      r.alpha = Eigen::VectorXd();
      if (r.hit_iteration_limit) ++report->hit_iteration_limit;
    }
  }
  return m;
}

}  // namespace imupose
