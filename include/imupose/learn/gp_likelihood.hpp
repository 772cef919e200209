// Negative log marginal likelihood of a GP with D outputs that share one covariance K (paper Eq. 5,
// Rasmussen & Williams 2006 Eq. 2.30 summed over outputs), and its analytic gradient w.r.t. log θ.
//
//   NLL(θ) = ½ tr(Ycᵀ K⁻¹ Yc) + (D/2) log|K| + (M·D/2) log 2π
//
// Yc = Y - ȳ is the centred M×D target matrix. The paper prints ½·log|K|, which is the single-output
// formula; with D independent outputs sharing K each output contributes its own ½·log|K|, so the
// correct term is (D/2)·log|K| (scikit-learn's log_marginal_likelihood does the same for multi-output
// y). The constant is included so values are comparable across implementations.
//
// Gradient (R&W Eq. 5.9, summed over outputs), with A = K⁻¹Yc and W = D·K⁻¹ − A Aᵀ:
//
//   ∂NLL/∂θ_k = ½ tr(W ∂K/∂θ_k)
//   ∂K/∂log α   = 2 K_f                          (K_f = noise-free part)
//   ∂K/∂log β   = K_f ∘ R²/β²                    (isotropic; ARD: K_f ∘ Δ_k²/β_k² per input k)
//   ∂K/∂log γ   = 2γ² I
//
// One evaluation costs one Cholesky factorisation K = LLᵀ, one triangular inverse L⁻¹ and the product
// K⁻¹ = L⁻ᵀL⁻¹ (both blocked to exploit the triangle), i.e. about M³ flops, plus O(M²(D + d)). The
// squared distances of the training inputs are computed once per likelihood object (isotropic case).
// Only lower triangles are formed (K, W and the kernel are symmetric).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <string>

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "imupose/learn/detail/triangular.hpp"
#include "imupose/learn/se_kernel.hpp"

namespace imupose {

class GpLikelihood {
 public:
  /// `x`: M×d inputs (already standardised if wanted), `y_centred`: M×D targets minus their mean.
  GpLikelihood(const Eigen::Ref<const Eigen::MatrixXd>& x, const Eigen::Ref<const Eigen::MatrixXd>& y_centred,
               KernelKind kind)
      : x_(x), y_(y_centred), kind_(kind) {
    if (x.rows() != y_centred.rows())
      throw InvalidArgument("GpLikelihood: X has " + std::to_string(x.rows()) + " rows, Y has " +
                            std::to_string(y_centred.rows()));
    if (x.rows() < 1 || x.cols() < 1 || y_centred.cols() < 1)
      throw InvalidArgument("GpLikelihood: empty inputs or targets");
    const Eigen::Index m = x.rows();
    r2_.resize(m, m);
    if (kind_ == KernelKind::kIsotropic) lower_sq_distances(x_, r2_);
    kf_.resize(m, m);
    chol_.resize(m, m);
    inv_.resize(m, m);
    w_.resize(m, m);
    a_.resize(m, y_.cols());
  }

  [[nodiscard]] Eigen::Index num_train() const noexcept { return x_.rows(); }
  [[nodiscard]] Eigen::Index input_dim() const noexcept { return x_.cols(); }
  [[nodiscard]] Eigen::Index output_dim() const noexcept { return y_.cols(); }
  [[nodiscard]] KernelKind kind() const noexcept { return kind_; }

  /// NLL at θ (Eq. 5 for D outputs) with `jitter` added to K's diagonal. Writes the gradient w.r.t.
  /// θ.to_vector() = [log α, log β.., log γ] when `grad` is non-null (jitter is held constant).
  /// Returns +infinity when K + jitter·I is not numerically positive definite.
  double evaluate(const SeKernelParams& p, Eigen::VectorXd* grad, double jitter = 0.0) {
    p.validate(input_dim());
    if (p.kind != kind_)
      throw InvalidArgument("GpLikelihood::evaluate: kernel kind differs from the likelihood's");
    const Eigen::Index m = num_train();
    const double dd = static_cast<double>(output_dim());
    const Eigen::VectorXd w = p.inverse_sq_length_scales(input_dim());
    const double log_a2 = 2.0 * p.log_alpha;
    const double gamma2 = std::exp(2.0 * p.log_gamma);

    if (kind_ == KernelKind::kArd) lower_sq_distances(x_, r2_, &w);  // r2_ holds Σ w_k Δ_k² then
    const double scale = kind_ == KernelKind::kArd ? 1.0 : w(0);
    for (Eigen::Index j = 0; j < m; ++j) {
      kf_.col(j).tail(m - j).array() = (log_a2 - 0.5 * scale * r2_.col(j).tail(m - j).array()).exp();
      chol_.col(j).tail(m - j) = kf_.col(j).tail(m - j);
    }
    chol_.diagonal().array() += gamma2 + jitter;
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(chol_);
    if (llt.info() != Eigen::Success || !chol_.diagonal().allFinite() ||
        (chol_.diagonal().array() <= 0).any()) {
      if (grad != nullptr) grad->setConstant(p.num_params(), std::numeric_limits<double>::quiet_NaN());
      return std::numeric_limits<double>::infinity();
    }
    const double log_det = 2.0 * chol_.diagonal().array().log().sum();
    a_ = y_;
    llt.solveInPlace(a_);
    const double quad = (y_.array() * a_.array()).sum();
    const double nll =
        0.5 * quad + 0.5 * dd * log_det + 0.5 * static_cast<double>(m) * dd * std::log(2.0 * kPi);
    if (grad == nullptr) return nll;

    // W = D·K⁻¹ − A Aᵀ (lower triangle).
    detail::invert_lower_triangular(chol_, inv_);
    w_.setZero();
    detail::add_lower_gram_of_lower(inv_, w_, dd);
    w_.selfadjointView<Eigen::Lower>().rankUpdate(a_, -1.0);

    grad->setZero(p.num_params());
    double g_alpha = 0.0;
    double g_beta_iso = 0.0;
    Eigen::VectorXd g_beta_ard = Eigen::VectorXd::Zero(kind_ == KernelKind::kArd ? input_dim() : 0);
    Eigen::VectorXd t(m);
    for (Eigen::Index j = 0; j < m; ++j) {
      const Eigen::Index n = m - j;
      // Off-diagonal entries appear twice in the full-matrix trace.
      auto tj = t.head(n);
      tj.array() = 2.0 * w_.col(j).tail(n).array() * kf_.col(j).tail(n).array();
      tj(0) *= 0.5;
      g_alpha += tj.sum();  // ½ tr(W·2K_f)
      if (kind_ == KernelKind::kIsotropic) {
        g_beta_iso += (tj.array() * r2_.col(j).tail(n).array()).sum();
      } else {
        for (Eigen::Index k = 0; k < input_dim(); ++k) {
          g_beta_ard(k) += w(k) * (tj.array() * (x_.col(k).tail(n).array() - x_(j, k)).square()).sum();
        }
      }
    }
    (*grad)(0) = g_alpha;
    if (kind_ == KernelKind::kIsotropic) {
      (*grad)(1) = 0.5 * scale * g_beta_iso;
    } else {
      grad->segment(1, input_dim()) = 0.5 * g_beta_ard;
    }
    (*grad)(p.num_params() - 1) = gamma2 * w_.diagonal().sum();  // ½ tr(W·2γ²I)
    return nll;
  }

 private:
  /// Lower triangle of squared (optionally weighted) distances between the rows of x.
  static void lower_sq_distances(const Eigen::MatrixXd& x, Eigen::MatrixXd& out,
                                 const Eigen::VectorXd* weights = nullptr) {
    const Eigen::Index m = x.rows();
    for (Eigen::Index j = 0; j < m; ++j) {
      auto col = out.col(j).tail(m - j);
      col.setZero();
      for (Eigen::Index k = 0; k < x.cols(); ++k) {
        const double wk = weights != nullptr ? (*weights)(k) : 1.0;
        col.array() += wk * (x.col(k).tail(m - j).array() - x(j, k)).square();
      }
    }
  }

  Eigen::MatrixXd x_;
  Eigen::MatrixXd y_;
  KernelKind kind_;
  Eigen::MatrixXd r2_;    // lower triangle: squared distances (isotropic: unweighted, once)
  Eigen::MatrixXd kf_;    // lower triangle: noise-free kernel
  Eigen::MatrixXd chol_;  // lower triangle: Cholesky factor of K
  Eigen::MatrixXd inv_;   // L⁻¹
  Eigen::MatrixXd w_;     // lower triangle: D·K⁻¹ − AAᵀ
  Eigen::MatrixXd a_;     // K⁻¹ Yc
};

}  // namespace imupose
