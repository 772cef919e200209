// Fitting the per-joint uncertainty factors of joint_uncertainty.hpp for trained activity GPs. Training
// side only (posetrain, poseeval): the real-time path does not include it.
//
// Everything comes from the trained GpModel itself, at its fixed θ: Y − ȳ = K·K⁻¹(Y − ȳ) = L(Lᵀ W) from
// the stored Cholesky factor L and weights W, so no training targets are needed.
//
// Signal scale (closed form): c_j = y_jᵀ K⁻¹ y_j / M = (Y − ȳ)_jᵀ W_j / M.
//
// Leave-one-take-out residuals at fixed θ (Rasmussen & Williams 2006, Eq. 5.12, for a block B of rows
// instead of one): with P = K⁻¹ and W = P(Y − ȳ), the prediction of the rows B from all other rows has
//
//     residual  y_B − μ_B = (P_BB)⁻¹ W_B        covariance  (P_BB)⁻¹   (observation variance, noise in K)
//
// so every take's held-out residuals cost one |B|×|B| solve after one O(M³) inverse, instead of a refit.
// θ is not refitted without the take (it is fitted on all takes), which makes the residuals slightly
// optimistic; the takes' own time correlation, which per-frame LOO would hide, is kept out.
//
// Calibration factor b_j: with z_ij² = r_ij² / (c_j v_i) the squared standardised LOO residuals of output
// j, b_j is the scale of the variance that brings the observed coverage P(z² < b q_p²) closest (least
// squares) to the nominal p for the levels p = 0.05, 0.10, ..., 0.95 (q_p: the two-sided Gaussian
// quantile). A Gaussian z gives b = 1; matching coverage rather than the mean square keeps a few large
// residuals (heavy tails of real motion) from inflating every σ.
//
// The activities are independent: fit_joint_uncertainty runs them on JointUncertaintyOptions::threads
// worker threads (training only), each into its own slot, so the factors and the threshold are the same
// for any number of threads.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "imupose/learn/detail/blocked_cholesky.hpp"
#include "imupose/learn/detail/parallel_for.hpp"
#include "imupose/learn/gp_model.hpp"
#include "imupose/learn/joint_uncertainty.hpp"

namespace imupose {

/// Two-sided Gaussian quantile: the k with P(|z| < k) = p for z ~ N(0, 1), 0 < p < 1 (bisection on erf,
/// exact to 1e-12).
inline double gaussian_coverage_quantile(double p) {
  if (!(p > 0.0 && p < 1.0)) throw InvalidArgument("gaussian_coverage_quantile: p must be in (0, 1)");
  double lo = 0.0, hi = 40.0;
  for (int i = 0; i < 200 && hi - lo > 1e-13; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erf(mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// The nominal coverage levels of the calibration fit and of poseeval's reliability plot: 0.05 .. 0.95.
inline std::vector<double> calibration_levels() {
  std::vector<double> p;
  for (int k = 1; k <= 19; ++k) p.push_back(0.05 * k);
  return p;
}

/// c_j = y_jᵀ K⁻¹ y_j / M for every output j of `m` (see the file comment).
inline Eigen::VectorXd output_signal_scales(const GpModel& m) {
  const Eigen::MatrixXd lw = m.chol_lower.transpose() * m.weights;  // L is stored with a zero upper part
  const Eigen::MatrixXd centred = m.chol_lower * lw;                // Y − ȳ = L Lᵀ K⁻¹(Y − ȳ)
  const Eigen::VectorXd c =
      (centred.cwiseProduct(m.weights).colwise().sum().transpose() / static_cast<double>(m.num_train()));
  if (c.size() == 0) return c;  // no outputs (and no mean of an empty vector)
  // y_jᵀK⁻¹y_j ≥ 0 exactly; a constant output gives 0 (and rounding could give a tiny negative): floor
  // it at a tiny fraction of the mean so the factor stays positive (such an output has no error anyway).
  const double floor = std::max(1e-12 * c.cwiseAbs().mean(), 1e-300);
  return c.cwiseMax(floor);
}

/// Held-out residuals and variances of every training row, one group of rows held out at a time.
struct LeaveGroupOut {
  Eigen::MatrixXd residual;  ///< M×D: y − μ of the row's group left out (angles wrapped to (−π, π])
  Eigen::VectorXd variance;  ///< M: shared predictive (observation) variance of the row, group left out
  int groups = 0;            ///< number of groups used
};

/// `groups` (M, any ints): which rows are held out together (e.g. the take of each row). With fewer
/// than two distinct groups, the rows (in time order) are cut into 5 contiguous blocks instead.
inline LeaveGroupOut leave_group_out(const GpModel& m, std::vector<int> groups) {
  const Eigen::Index n = m.num_train();
  if (static_cast<Eigen::Index>(groups.size()) != n)
    throw InvalidArgument("leave_group_out: " + std::to_string(groups.size()) + " group labels for " +
                          std::to_string(n) + " training rows of '" + m.activity + "'");
  if (n < 2) throw InvalidArgument("leave_group_out: '" + m.activity + "' has fewer than 2 training rows");
  std::map<int, std::vector<Eigen::Index>> rows_of;
  for (Eigen::Index i = 0; i < n; ++i) rows_of[groups[static_cast<std::size_t>(i)]].push_back(i);
  if (rows_of.size() < 2) {
    constexpr Eigen::Index kBlocks = 5;
    rows_of.clear();
    for (Eigen::Index i = 0; i < n; ++i) rows_of[static_cast<int>(i * kBlocks / n)].push_back(i);
  }
  LeaveGroupOut out;
  out.residual.resize(n, m.output_dim());
  out.variance.resize(n);
  out.groups = static_cast<int>(rows_of.size());
  // P = K⁻¹ = L⁻ᵀ L⁻¹, its lower triangle, by the GP fit's blocked kernels (a third of the flops of a
  // dense solve and product; one thread, since the activities run in parallel).
  detail::DenseWorkers dense(1);
  Eigen::MatrixXd linv(n, n);
  detail::invert_lower(m.chol_lower, linv, dense);
  Eigen::MatrixXd p(n, n);
  for (Eigen::Index jb = 0; jb < detail::block_count(n); ++jb)
    detail::lower_gram_block_column(linv, jb, p, dense.scratch[0]);
  const auto p_at = [&p](Eigen::Index a, Eigen::Index b) { return a >= b ? p(a, b) : p(b, a); };
  for (const auto& [g, rows] : rows_of) {
    const auto b = static_cast<Eigen::Index>(rows.size());
    Eigen::MatrixXd pbb(b, b);
    Eigen::MatrixXd wb(b, m.output_dim());
    for (Eigen::Index i = 0; i < b; ++i) {
      wb.row(i) = m.weights.row(rows[static_cast<std::size_t>(i)]);
      for (Eigen::Index k = 0; k < b; ++k)
        pbb(i, k) = p_at(rows[static_cast<std::size_t>(i)], rows[static_cast<std::size_t>(k)]);
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(pbb);
    if (llt.info() != Eigen::Success)
      throw NumericalError("leave_group_out: '" + m.activity +
                           "': the held-out block of K⁻¹ is not "
                           "positive definite");
    const Eigen::MatrixXd r = llt.solve(wb);
    const Eigen::MatrixXd cov = llt.solve(Eigen::MatrixXd::Identity(b, b));
    for (Eigen::Index i = 0; i < b; ++i) {
      const Eigen::Index row = rows[static_cast<std::size_t>(i)];
      for (Eigen::Index j = 0; j < r.cols(); ++j) out.residual(row, j) = wrap_angle(r(i, j));
      out.variance(row) = std::max(cov(i, i), 0.0);
    }
  }
  return out;
}

/// The variance scale b with observed coverage P(z² < b q_p²) closest to p over calibration_levels()
/// (least squares; the geometric middle of the best interval). `z2`: squared standardised residuals.
inline double coverage_calibration_factor(std::vector<double> z2) {
  z2.erase(std::remove_if(z2.begin(), z2.end(), [](double v) { return !std::isfinite(v); }), z2.end());
  if (z2.empty()) return 1.0;
  std::sort(z2.begin(), z2.end());
  const std::vector<double> levels = calibration_levels();
  std::vector<double> q2;
  for (double p : levels) q2.push_back(std::pow(gaussian_coverage_quantile(p), 2));
  // below[k]: how many z² lie under b q_k², kept from one grid step to the next. The grid's thresholds
  // rise with b, so each count moves by a few places per step instead of a binary search per level
  // (the same counts as std::lower_bound, hence the same cost values).
  std::vector<std::size_t> below(levels.size(), 0);
  auto cost = [&](double log_b) {
    const double b = std::exp(log_b);
    double s = 0.0;
    for (std::size_t k = 0; k < levels.size(); ++k) {
      const double threshold = b * q2[k];
      std::size_t& n = below[k];
      while (n > 0 && z2[n - 1] >= threshold) --n;
      while (n < z2.size() && z2[n] < threshold) ++n;
      const double cov = static_cast<double>(n) / static_cast<double>(z2.size());
      s += (cov - levels[k]) * (cov - levels[k]);
    }
    return s;
  };
  // The cost is piecewise constant in b: a fine grid over 10⁻⁸ .. 10⁸, then the middle of the best run.
  constexpr int kSteps = 3200;
  constexpr double kLo = -18.42, kHi = 18.42;  // ln(1e-8), ln(1e8)
  double best = cost(kLo);
  int first = 0, last = 0;
  for (int i = 1; i <= kSteps; ++i) {
    const double c = cost(kLo + (kHi - kLo) * i / kSteps);
    if (c < best - 1e-15) {
      best = c;
      first = last = i;
    } else if (c <= best + 1e-15 && last == i - 1) {
      last = i;
    }
  }
  return std::exp(kLo + (kHi - kLo) * 0.5 * (first + last) / kSteps);
}

/// b_j for every output: coverage_calibration_factor of r_ij² / (scale_j v_i).
inline Eigen::VectorXd calibration_factors(const LeaveGroupOut& loo, const Eigen::VectorXd& scale) {
  Eigen::VectorXd b(loo.residual.cols());
  std::vector<double> z2(static_cast<std::size_t>(loo.residual.rows()));
  for (Eigen::Index j = 0; j < b.size(); ++j) {
    for (Eigen::Index i = 0; i < loo.residual.rows(); ++i)
      z2[static_cast<std::size_t>(i)] =
          loo.residual(i, j) * loo.residual(i, j) / (scale(j) * std::max(loo.variance(i), 1e-300));
    b(j) = coverage_calibration_factor(z2);
  }
  return b;
}

struct JointUncertaintyOptions {
  bool signal_scale = true;  ///< (a): c_j from the closed form; false: c_j = 1
  bool calibrate = true;     ///< (b): b_j from the leave-one-take-out residuals; false: b_j = 1
  /// Quantile of the leave-one-take-out RMS σ over all training frames that becomes the default
  /// low-confidence threshold.
  double low_confidence_quantile = 0.99;
  /// Activities fitted in parallel (0: hardware concurrency). The GPs are independent, and each one's
  /// factors and σ go to its own slot, combined in activity order: the result does not depend on it.
  unsigned threads = 1;
};

/// The factors for `gps` (one JointVarianceScale each, same order) and the default low-confidence
/// threshold. `groups[n]`: the take (or sequence) of every training row of gps[n].
inline JointUncertainty fit_joint_uncertainty(const std::vector<GpModel>& gps,
                                              const std::vector<std::vector<int>>& groups,
                                              const JointUncertaintyOptions& o = {}) {
  if (groups.size() != gps.size())
    throw InvalidArgument("fit_joint_uncertainty: group labels for " + std::to_string(groups.size()) +
                          " GPs, expected " + std::to_string(gps.size()));
  if (!(o.low_confidence_quantile > 0.0 && o.low_confidence_quantile < 1.0))
    throw InvalidArgument("fit_joint_uncertainty: the low-confidence quantile must be in (0, 1)");
  JointUncertainty u;
  u.activities.resize(gps.size());
  std::vector<std::vector<double>> rms_sigma_of(gps.size());
  detail::parallel_for(gps.size(), o.threads, [&](std::size_t n) {
    const GpModel& g = gps[n];
    JointVarianceScale s;
    s.activity = g.activity;
    s.signal_scale = o.signal_scale ? output_signal_scales(g) : Eigen::VectorXd::Ones(g.output_dim());
    const LeaveGroupOut loo = leave_group_out(g, groups[n]);
    s.calibration =
        o.calibrate ? calibration_factors(loo, s.signal_scale) : Eigen::VectorXd::Ones(g.output_dim());
    const double mean_factor = s.factor().mean();
    std::vector<double>& rms = rms_sigma_of[n];
    rms.reserve(static_cast<std::size_t>(loo.variance.size()));
    for (Eigen::Index i = 0; i < loo.variance.size(); ++i)
      rms.push_back(std::sqrt(mean_factor * loo.variance(i)));
    u.activities[n] = std::move(s);
  });
  std::vector<double> rms_sigma;
  for (const auto& rms : rms_sigma_of) rms_sigma.insert(rms_sigma.end(), rms.begin(), rms.end());
  std::sort(rms_sigma.begin(), rms_sigma.end());
  const auto at = static_cast<std::size_t>(
      std::min<double>(static_cast<double>(rms_sigma.size()) - 1,
                       std::floor(o.low_confidence_quantile * static_cast<double>(rms_sigma.size()))));
  u.low_confidence_sigma = rms_sigma.empty() ? 0.0 : rms_sigma[at];
  u.low_confidence_quantile = o.low_confidence_quantile;
  return u;
}

}  // namespace imupose
