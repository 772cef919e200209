// Squared-exponential covariance of the paper's Eq. 1:
//
//     k(x_i, x_j) = α² exp(-|x_i - x_j|² / (2β²)) + γ² δ_ij
//
// α is the signal amplitude, β the length-scale, γ the noise standard deviation (in output units). The
// paper's kernel is isotropic (one β); the ARD variant (Rasmussen & Williams 2006, Eq. 5.1) has one β_k
// per input dimension: |x_i - x_j|²/β² becomes Σ_k (x_ik - x_jk)²/β_k².
//
// Hyperparameters are held as logarithms: every real vector is then a valid θ, so the likelihood can be
// minimised without constraints, and the gradient is taken w.r.t. log θ (R&W 2006, Section 5.4.1).
// The optimisation vector layout is [log α, log β_1 .. log β_n, log γ] with n = 1 (isotropic) or d (ARD).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <string>

#include "imupose/core/error.hpp"
#include "imupose/learn/detail/kernel_exp.hpp"
#include "imupose/learn/detail/squared_distances.hpp"

namespace imupose {

enum class KernelKind : std::uint8_t {
  kIsotropic = 0,  ///< one length-scale β for all inputs (the paper's Eq. 1)
  kArd = 1,        ///< one length-scale β_k per input dimension
};

inline const char* kernel_kind_name(KernelKind kind) noexcept {
  return kind == KernelKind::kArd ? "ard" : "isotropic";
}

/// θ = (α, β, γ) of Eq. 1 in log space.
struct SeKernelParams {
  KernelKind kind = KernelKind::kIsotropic;
  double log_alpha = 0.0;
  Eigen::VectorXd log_beta = Eigen::VectorXd::Zero(1);  ///< 1 entry (isotropic) or d entries (ARD)
  double log_gamma = std::log(0.1);

  static SeKernelParams isotropic(double alpha, double beta, double gamma) {
    SeKernelParams p;
    p.kind = KernelKind::kIsotropic;
    p.log_alpha = std::log(alpha);
    p.log_beta = Eigen::VectorXd::Constant(1, std::log(beta));
    p.log_gamma = std::log(gamma);
    return p;
  }
  static SeKernelParams ard(double alpha, const Eigen::Ref<const Eigen::VectorXd>& beta, double gamma) {
    SeKernelParams p;
    p.kind = KernelKind::kArd;
    p.log_alpha = std::log(alpha);
    p.log_beta = beta.array().log().matrix();
    p.log_gamma = std::log(gamma);
    return p;
  }

  [[nodiscard]] double alpha() const noexcept { return std::exp(log_alpha); }
  [[nodiscard]] double gamma() const noexcept { return std::exp(log_gamma); }
  [[nodiscard]] double beta(Eigen::Index k = 0) const noexcept {
    return std::exp(log_beta(kind == KernelKind::kArd ? k : 0));
  }
  /// Number of optimisation coordinates: 3 (isotropic) or d + 2 (ARD).
  [[nodiscard]] Eigen::Index num_params() const noexcept { return log_beta.size() + 2; }

  /// [log α, log β..., log γ].
  [[nodiscard]] Eigen::VectorXd to_vector() const {
    Eigen::VectorXd v(num_params());
    v(0) = log_alpha;
    v.segment(1, log_beta.size()) = log_beta;
    v(v.size() - 1) = log_gamma;
    return v;
  }
  /// Inverse of to_vector(); `v` must have 3 (isotropic) or >= 3 (ARD, d + 2) entries.
  static SeKernelParams from_vector(KernelKind kind, const Eigen::Ref<const Eigen::VectorXd>& v) {
    if (v.size() < 3 || (kind == KernelKind::kIsotropic && v.size() != 3))
      throw InvalidArgument("SeKernelParams::from_vector: " + std::to_string(v.size()) + " values for a " +
                            kernel_kind_name(kind) + " kernel");
    SeKernelParams p;
    p.kind = kind;
    p.log_alpha = v(0);
    p.log_beta = v.segment(1, v.size() - 2);
    p.log_gamma = v(v.size() - 1);
    return p;
  }

  /// Throws InvalidArgument unless the values are finite and the length-scale count fits input_dim.
  void validate(Eigen::Index input_dim) const {
    const Eigen::Index want = kind == KernelKind::kArd ? input_dim : 1;
    if (log_beta.size() != want)
      throw InvalidArgument(std::string("SE kernel: ") + kernel_kind_name(kind) + " kernel has " +
                            std::to_string(log_beta.size()) + " length-scales, expected " +
                            std::to_string(want) + " for input dimension " + std::to_string(input_dim));
    if (!std::isfinite(log_alpha) || !std::isfinite(log_gamma) || !log_beta.allFinite())
      throw InvalidArgument("SE kernel: hyperparameters (log alpha, log beta, log gamma) are not finite");
  }

  /// Per-input weights w_k = 1/β_k², expanded to `input_dim` entries (isotropic: all equal).
  [[nodiscard]] Eigen::VectorXd inverse_sq_length_scales(Eigen::Index input_dim) const {
    if (kind == KernelKind::kArd) return (-2.0 * log_beta.array()).exp().matrix();
    return Eigen::VectorXd::Constant(input_dim, std::exp(-2.0 * log_beta(0)));
  }
};

/// Noise-free part of Eq. 1 for two inputs, α² exp(-½ Σ_k w_k (a_k - b_k)²); the γ²δ_ij term belongs to
/// the training covariance K only (it is the observation noise of training frame i).
inline double se_covariance(const SeKernelParams& p, const Eigen::Ref<const Eigen::VectorXd>& a,
                            const Eigen::Ref<const Eigen::VectorXd>& b) {
  const Eigen::VectorXd w = p.inverse_sq_length_scales(a.size());
  const double r2 = (w.array() * (a - b).array().square()).sum();
  return std::exp(2.0 * p.log_alpha - 0.5 * r2);
}

/// Cross-covariance K(A, B) (rows are inputs), without noise: entry (i, j) = k(A_i, B_j) - γ²δ.
inline Eigen::MatrixXd se_cross_covariance(const SeKernelParams& p,
                                           const Eigen::Ref<const Eigen::MatrixXd>& a,
                                           const Eigen::Ref<const Eigen::MatrixXd>& b) {
  if (a.cols() != b.cols())
    throw InvalidArgument("se_cross_covariance: inputs have " + std::to_string(a.cols()) + " and " +
                          std::to_string(b.cols()) + " columns");
  const Eigen::VectorXd w = p.inverse_sq_length_scales(a.cols());
  const Eigen::MatrixXd bt = b.transpose();  // B's rows as contiguous columns
  Eigen::MatrixXd r2(a.rows(), b.rows());
  // Column j: the distances of B_j to every row of A, from exact differences (no |a|²+|b|²-2ab
  // cancellation, so nearby points get accurate covariances).
  for (Eigen::Index j = 0; j < b.rows(); ++j)
    detail::weighted_squared_distances(a, bt.col(j).data(), w.data(), r2.col(j));
  r2.array() = 2.0 * p.log_alpha - 0.5 * r2.array();
  detail::kernel_exp(r2.data(), r2.size());
  return r2;
}

/// Training covariance K of Eq. 1 for inputs X (M×d): noise-free part plus γ² on the diagonal.
inline Eigen::MatrixXd se_kernel_matrix(const SeKernelParams& p, const Eigen::Ref<const Eigen::MatrixXd>& x) {
  Eigen::MatrixXd k = se_cross_covariance(p, x, x);
  k.diagonal().array() += std::exp(2.0 * p.log_gamma);
  return k;
}

}  // namespace imupose
