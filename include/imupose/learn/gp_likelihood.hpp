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
// Cost of one evaluation. The value needs the Cholesky factor K = LLᵀ (M³/3 flops) and Z = L⁻¹Yc
// (quad = |Z|², M²D). The gradient needs K⁻¹ itself, not only its trace: the β term is the elementwise
// sum Σ_ij (K⁻¹)_ij (K_f ∘ R²)_ij, and R² is not a function of K. So a gradient evaluation adds
// A = L⁻ᵀZ (M²D), L⁻¹ and K⁻¹ = L⁻ᵀL⁻¹ (LAPACK's trtri + lauum, 2M³/3 together, the cheapest explicit
// inverse from the factor), W by one rank-D update, and O(M²) traces (O(M²d) for ARD): about M³ flops
// in all, a value alone a third of that. The dense kernels are blocked (detail/blocked_cholesky.hpp)
// and run on the likelihood's worker threads; the traces are reduced per block column in a fixed order,
// so the result is bitwise the same for any thread count. A gradient requested at the θ (and jitter)
// of the previous call reuses its factor, and its gradient when that was computed too. The squared distances
// of the training inputs are computed once per likelihood object (isotropic case). Only lower triangles are
// formed (K, W and the kernel are symmetric).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "imupose/learn/detail/blocked_cholesky.hpp"
#include "imupose/learn/detail/kernel_exp.hpp"
#include "imupose/learn/se_kernel.hpp"

namespace imupose {

class GpLikelihood {
 public:
  /// `x`: M×d inputs (already standardised if wanted), `y_centred`: M×D targets minus their mean.
  /// `threads`: worker threads of the dense kernels, the caller's included (0: hardware concurrency).
  GpLikelihood(const Eigen::Ref<const Eigen::MatrixXd>& x, const Eigen::Ref<const Eigen::MatrixXd>& y_centred,
               KernelKind kind, unsigned threads = 1)
      : x_(x), y_(y_centred), kind_(kind), workers_(threads) {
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
    z_.resize(m, y_.cols());
  }

  [[nodiscard]] Eigen::Index num_train() const noexcept { return x_.rows(); }
  [[nodiscard]] Eigen::Index input_dim() const noexcept { return x_.cols(); }
  [[nodiscard]] Eigen::Index output_dim() const noexcept { return y_.cols(); }
  [[nodiscard]] KernelKind kind() const noexcept { return kind_; }
  [[nodiscard]] unsigned threads() const noexcept { return workers_.pool.size(); }

  /// NLL at θ (Eq. 5 for D outputs) with `jitter` added to K's diagonal. Writes the gradient w.r.t.
  /// θ.to_vector() = [log α, log β.., log γ] when `grad` is non-null (jitter is held constant).
  /// Returns +infinity when K + jitter·I is not numerically positive definite.
  double evaluate(const SeKernelParams& p, Eigen::VectorXd* grad, double jitter = 0.0) {
    p.validate(input_dim());
    if (p.kind != kind_)
      throw InvalidArgument("GpLikelihood::evaluate: kernel kind differs from the likelihood's");
    const Eigen::Index m = num_train();
    const double dd = static_cast<double>(output_dim());
    const Eigen::VectorXd theta = p.to_vector();
    const bool reuse = factor_valid_ && jitter == last_jitter_ && theta == last_theta_;
    if (!reuse) {
      factor_valid_ = false;
      gradient_valid_ = false;
      last_theta_ = theta;
      last_jitter_ = jitter;
      form_kernel(p, jitter);
      if (!detail::cholesky_lower(chol_, workers_)) {
        last_nll_ = std::numeric_limits<double>::infinity();
      } else {
        const double log_det = 2.0 * chol_.diagonal().array().log().sum();
        z_ = y_;
        detail::solve_lower(chol_, z_, workers_);
        last_nll_ = 0.5 * z_.squaredNorm() + 0.5 * dd * log_det +
                    0.5 * static_cast<double>(m) * dd * std::log(2.0 * kPi);
        factor_valid_ = std::isfinite(last_nll_);
      }
    }
    if (grad == nullptr) return last_nll_;
    if (!factor_valid_) {
      grad->setConstant(p.num_params(), std::numeric_limits<double>::quiet_NaN());
      return std::numeric_limits<double>::infinity();
    }
    if (!gradient_valid_) {
      gradient(p, last_grad_);
      gradient_valid_ = true;
    }
    *grad = last_grad_;
    return last_nll_;
  }

  /// What a GpModel keeps at θ: the lower Cholesky factor of K + jitter·I (strict upper part zero) and
  /// K⁻¹Yc, from the factor of the last value when that was at θ and jitter (so the fit's final model
  /// costs no factorisation of its own). Returns false when K + jitter·I is not numerically positive
  /// definite.
  bool factor_and_weights(const SeKernelParams& p, double jitter, Eigen::MatrixXd& chol_lower,
                          Eigen::MatrixXd& weights) {
    if (!std::isfinite(evaluate(p, nullptr, jitter))) return false;
    chol_lower = chol_.triangularView<Eigen::Lower>();
    if (gradient_valid_) {
      weights = a_;
    } else {
      weights = z_;
      detail::solve_lower_transposed(chol_, weights, workers_);
    }
    return true;
  }

 private:
  /// kf_ = K_f and chol_ = K_f + (γ² + jitter)·I (lower triangles), one task per block column.
  void form_kernel(const SeKernelParams& p, double jitter) {
    const Eigen::Index m = num_train();
    const Eigen::VectorXd w = p.inverse_sq_length_scales(input_dim());
    const double log_a2 = 2.0 * p.log_alpha;
    const double diag = std::exp(2.0 * p.log_gamma) + jitter;
    const bool ard = kind_ == KernelKind::kArd;
    const double scale = ard ? 1.0 : w(0);
    workers_.pool.run(static_cast<std::size_t>(detail::block_count(m)), [&](std::size_t t, unsigned) {
      const Eigen::Index j0 = detail::block_start(static_cast<Eigen::Index>(t), m);
      const Eigen::Index j1 = j0 + detail::block_size(static_cast<Eigen::Index>(t), m);
      for (Eigen::Index j = j0; j < j1; ++j) {
        const Eigen::Index n = m - j;
        if (ard) lower_sq_distance_column(x_, j, r2_.col(j).tail(n), &w);  // r2_ holds Σ w_k Δ_k² then
        auto kf = kf_.col(j).tail(n);
        kf.array() = log_a2 - 0.5 * scale * r2_.col(j).tail(n).array();
        detail::kernel_exp(kf.data(), n);
        chol_.col(j).tail(n) = kf;
        chol_(j, j) += diag;
      }
    });
  }

  /// ∂NLL/∂log θ from the factor of the last value (see the top of this file). One task per block
  /// column J forms W[J0:, J] = D·K⁻¹ − AAᵀ and that column's share of the three traces.
  void gradient(const SeKernelParams& p, Eigen::VectorXd& grad) {
    const Eigen::Index m = num_train();
    const Eigen::Index d = input_dim();
    const double dd = static_cast<double>(output_dim());
    const bool ard = kind_ == KernelKind::kArd;
    const Eigen::VectorXd w = p.inverse_sq_length_scales(d);
    a_ = z_;
    detail::solve_lower_transposed(chol_, a_, workers_);
    detail::invert_lower(chol_, inv_, workers_);
    const auto blocks = static_cast<std::size_t>(detail::block_count(m));
    // Per block column: [tr part of α, β_1..β_n, γ], n = 1 or d.
    const Eigen::Index nb = ard ? d : 1;
    Eigen::MatrixXd partial = Eigen::MatrixXd::Zero(nb + 2, static_cast<Eigen::Index>(blocks));
    workers_.pool.run(blocks, [&](std::size_t t, unsigned worker) {
      const auto jb = static_cast<Eigen::Index>(t);
      const Eigen::Index j0 = detail::block_start(jb, m);
      const Eigen::Index nj = detail::block_size(jb, m);
      auto& scratch = workers_.scratch[worker];
      detail::lower_gram_block_column(inv_, jb, w_, scratch);
      w_.block(j0, j0, m - j0, nj) *= dd;
      detail::gemm_add(m - j0, nj, output_dim(), -1.0, detail::StridedView::col_major(a_.data(), m, j0, 0),
                       detail::StridedView::col_major_transposed(a_.data(), m, j0, 0),
                       w_.data() + j0 + j0 * m, m, scratch);
      auto out = partial.col(jb);
      Eigen::VectorXd tj(m);
      for (Eigen::Index j = j0; j < j0 + nj; ++j) {
        const Eigen::Index n = m - j;
        // Off-diagonal entries appear twice in the full-matrix trace.
        auto t_col = tj.head(n);
        t_col.array() = 2.0 * w_.col(j).tail(n).array() * kf_.col(j).tail(n).array();
        t_col(0) *= 0.5;
        out(0) += t_col.sum();  // ½ tr(W·2K_f)
        if (ard) {
          for (Eigen::Index k = 0; k < d; ++k)
            out(1 + k) += w(k) * (t_col.array() * (x_.col(k).tail(n).array() - x_(j, k)).square()).sum();
        } else {
          out(1) += (t_col.array() * r2_.col(j).tail(n).array()).sum();
        }
        out(nb + 1) += w_(j, j);
      }
    });
    Eigen::VectorXd total = Eigen::VectorXd::Zero(nb + 2);
    for (Eigen::Index b = 0; b < partial.cols(); ++b) total += partial.col(b);  // in block order
    const Eigen::Index last = p.num_params() - 1;
    grad.resize(p.num_params());
    grad(0) = total(0);
    if (ard) {
      grad.segment(1, d) = 0.5 * total.segment(1, d);
    } else {
      grad(1) = 0.5 * w(0) * total(1);
    }
    grad(last) = std::exp(2.0 * p.log_gamma) * total(nb + 1);  // ½ tr(W·2γ²I)
  }

  /// Column j (rows j..M-1) of the squared (optionally weighted) distances between the rows of x.
  static void lower_sq_distance_column(const Eigen::MatrixXd& x, Eigen::Index j,
                                       Eigen::Ref<Eigen::VectorXd> col,
                                       const Eigen::VectorXd* weights = nullptr) {
    const Eigen::Index n = x.rows() - j;
    col.setZero();
    for (Eigen::Index k = 0; k < x.cols(); ++k) {
      const double wk = weights != nullptr ? (*weights)(k) : 1.0;
      col.array() += wk * (x.col(k).tail(n).array() - x(j, k)).square();
    }
  }

  /// Lower triangle of squared (optionally weighted) distances between the rows of x.
  static void lower_sq_distances(const Eigen::MatrixXd& x, Eigen::MatrixXd& out) {
    for (Eigen::Index j = 0; j < x.rows(); ++j) lower_sq_distance_column(x, j, out.col(j).tail(x.rows() - j));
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
  Eigen::MatrixXd z_;     // L⁻¹ Yc
  detail::DenseWorkers workers_;
  // The θ and jitter whose factor chol_ (and z_) hold, for a gradient requested after a value; and
  // whether last_grad_ (and a_) belong to them too, for a second gradient at the same θ (the fit's
  // report of the start and the optimiser's first step ask for the same one).
  Eigen::VectorXd last_theta_;
  double last_jitter_ = 0.0;
  double last_nll_ = std::numeric_limits<double>::infinity();
  bool factor_valid_ = false;
  Eigen::VectorXd last_grad_;
  bool gradient_valid_ = false;
};

}  // namespace imupose
