// The GP fit's objective in the optimiser's coordinates: the NLL of Eq. 5 (GpLikelihood) as a function
// of u = [log α, log β.., u_γ] with γ² = γ_min² + exp(2u_γ), so that the lower bound γ ≥ γ_min
// (GpTrainOptions) holds while the optimiser stays unconstrained. The chain rule for the last
// coordinate is d log γ / du_γ = exp(2u_γ) / (γ_min² + exp(2u_γ)).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

#include "imupose/learn/gp_likelihood.hpp"
#include "imupose/learn/se_kernel.hpp"

namespace imupose {

class GpObjective {
 public:
  /// `xs`: standardised M×d inputs, `yc`: centred M×D targets, `gamma_min`: the lower bound on γ;
  /// `threads` as GpLikelihood's.
  GpObjective(const Eigen::Ref<const Eigen::MatrixXd>& xs, const Eigen::Ref<const Eigen::MatrixXd>& yc,
              KernelKind kind, double gamma_min, unsigned threads)
      : likelihood_(xs, yc, kind, threads), kind_(kind), g2min_(gamma_min * gamma_min) {}

  [[nodiscard]] GpLikelihood& likelihood() noexcept { return likelihood_; }
  [[nodiscard]] Eigen::Index num_train() const noexcept { return likelihood_.num_train(); }

  /// Jitter added to K's diagonal by every evaluation (held constant during a fit).
  void set_jitter(double jitter) noexcept { jitter_ = jitter; }
  [[nodiscard]] double jitter() const noexcept { return jitter_; }

  [[nodiscard]] Eigen::VectorXd to_u(const SeKernelParams& p) const {
    Eigen::VectorXd u = p.to_vector();
    const double g2 = std::exp(2.0 * p.log_gamma);
    u(u.size() - 1) = 0.5 * std::log(std::max(g2 - g2min_, 1e-300));
    return u;
  }

  [[nodiscard]] SeKernelParams from_u(const Eigen::VectorXd& u) const {
    Eigen::VectorXd v = u;
    v(v.size() - 1) = 0.5 * std::log(g2min_ + std::exp(2.0 * u(u.size() - 1)));
    return SeKernelParams::from_vector(kind_, v);
  }

  /// NLL at u; the gradient w.r.t. u when `grad` is non-null. +infinity (and a NaN gradient) where θ is
  /// not finite or K is not numerically positive definite.
  double operator()(const Eigen::VectorXd& u, Eigen::VectorXd* grad) {
    const SeKernelParams p = from_u(u);
    if (!p.to_vector().allFinite()) {
      if (grad != nullptr) grad->setConstant(u.size(), std::numeric_limits<double>::quiet_NaN());
      return std::numeric_limits<double>::infinity();
    }
    if (grad == nullptr) return likelihood_.evaluate(p, nullptr, jitter_);
    const double f = likelihood_.evaluate(p, grad, jitter_);
    const double e2u = std::exp(2.0 * u(u.size() - 1));
    (*grad)(grad->size() - 1) *= e2u / (g2min_ + e2u);
    return f;
  }

 private:
  GpLikelihood likelihood_;
  KernelKind kind_;
  double g2min_;
  double jitter_ = 0.0;
};

}  // namespace imupose
