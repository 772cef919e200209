// Multi-class activity classifier: N one-against-all RBF C-SVCs (paper Section 2.4) sharing one set of
// support vectors.
//
// Machine n separates class n (+1) from all others (-1); its decision value is
//     f_n(x) = sum_s coef(s, n) K(sv_s, z) + bias(n),   z = standardised x,  K = exp(-gamma |a-b|^2),
// and the frame class is argmax_n f_n(x). The support vectors of all machines are stored once (their
// union, in training order) with an S x N coefficient matrix (coef = alpha y, zero where a vector is not
// a support vector of that machine), so one frame evaluates each kernel once, whatever N is.
//
// Optional Platt probabilities (off by default): machine n's decision value is mapped by a sigmoid
// P_n = 1 / (1 + exp(A_n f_n + B_n)) fitted on held-out (cross-validated) decision values with the
// robust Newton method of Lin, Lin & Weng, "A note on Platt's probabilistic outputs for support vector
// machines", Machine Learning 68 (2007). The N one-vs-all sigmoids are not a distribution; probabilities()
// normalises them to sum 1, which is what the activity window and the HMM filter consume.
//
// Training with fixed (C, gamma) and the Platt fit are train_one_vs_all() and fit_platt() in
// svm_training.hpp; the grid search by cross-validation and the one-call training API (train_svm) are
// in svm_cross_validation.hpp. The model file's SVM section codec is model/detail/model_file_sections.hpp.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "imupose/core/error.hpp"
#include "imupose/core/standardizer.hpp"
#include "imupose/learn/detail/kernel_exp.hpp"
#include "imupose/learn/detail/kernel_expansion.hpp"
#include "imupose/learn/detail/squared_distances.hpp"

namespace imupose {

/// Per-frame scratch memory for SvmModel prediction (make one per stream with SvmModel::workspace()).
struct SvmWorkspace {
  Eigen::VectorXd z;         ///< standardised input (d)
  Eigen::VectorXd u;         ///< z scaled for the packed expansion (d)
  Eigen::VectorXd kernel;    ///< K(sv_s, z) for every support vector (S)
  Eigen::VectorXd decision;  ///< decision values (N)
  /// The model's support vectors, γ and coefficients re-laid for the per-frame decision values
  /// (detail/kernel_expansion.hpp), built by workspace(): make a new workspace after changing them.
  /// Null (or sized for another model): decision_values() reads the model's matrices directly.
  std::shared_ptr<const detail::PackedKernelExpansion> expansion;
};

struct SvmModel {
  std::vector<std::string> class_names;  ///< N >= 2, unique, non-empty
  Standardizer standardizer;             ///< feature normalisation (d)
  double gamma = 0.0;                    ///< RBF width in the standardised space
  double c = 0.0;                        ///< box constraint used in training (informational)
  Eigen::MatrixXd support_vectors;       ///< S x d, standardised space
  Eigen::MatrixXd coefficients;          ///< S x N, alpha_i y_i per machine
  Eigen::VectorXd bias;                  ///< N, b_n = -rho_n (libsvm)
  Eigen::VectorXd platt_a;               ///< N, empty when no probability model
  Eigen::VectorXd platt_b;               ///< N

  [[nodiscard]] Eigen::Index num_classes() const noexcept {
    return static_cast<Eigen::Index>(class_names.size());
  }
  [[nodiscard]] Eigen::Index dim() const noexcept { return support_vectors.cols(); }
  [[nodiscard]] Eigen::Index num_support_vectors() const noexcept { return support_vectors.rows(); }
  [[nodiscard]] bool has_probability() const noexcept { return platt_a.size() > 0; }

  /// Throws InvalidArgument naming the first inconsistency (sizes, NaN, gamma <= 0, names).
  void validate() const {
    const Eigen::Index n = num_classes();
    if (n < 2) throw InvalidArgument("SvmModel: needs >= 2 classes, has " + std::to_string(n));
    std::set<std::string> seen;
    for (const auto& name : class_names) {
      if (name.empty()) throw InvalidArgument("SvmModel: empty class name");
      if (!seen.insert(name).second) throw InvalidArgument("SvmModel: duplicate class name '" + name + "'");
    }
    if (dim() < 1) throw InvalidArgument("SvmModel: support vectors have no features");
    if (standardizer.dim() != dim())
      throw InvalidArgument("SvmModel: standardizer has " + std::to_string(standardizer.dim()) +
                            " features, support vectors " + std::to_string(dim()));
    standardizer.validate();
    if (coefficients.rows() != num_support_vectors() || coefficients.cols() != n)
      throw InvalidArgument("SvmModel: coefficients are " + std::to_string(coefficients.rows()) + "x" +
                            std::to_string(coefficients.cols()) + ", expected " +
                            std::to_string(num_support_vectors()) + "x" + std::to_string(n));
    if (bias.size() != n)
      throw InvalidArgument("SvmModel: " + std::to_string(bias.size()) + " biases for " + std::to_string(n) +
                            " classes");
    if (!(std::isfinite(gamma) && gamma > 0)) throw InvalidArgument("SvmModel: gamma must be finite and > 0");
    if (!(std::isfinite(c) && c > 0)) throw InvalidArgument("SvmModel: C must be finite and > 0");
    if (!support_vectors.allFinite() || !coefficients.allFinite() || !bias.allFinite())
      throw InvalidArgument("SvmModel: support vectors, coefficients or biases contain NaN/Inf");
    if (platt_a.size() != platt_b.size() || (platt_a.size() != 0 && platt_a.size() != n))
      throw InvalidArgument("SvmModel: Platt parameters have sizes " + std::to_string(platt_a.size()) + "/" +
                            std::to_string(platt_b.size()) + ", expected 0 or " + std::to_string(n));
    if (!platt_a.allFinite() || !platt_b.allFinite())
      throw InvalidArgument("SvmModel: Platt parameters not finite");
  }

  [[nodiscard]] SvmWorkspace workspace() const {
    SvmWorkspace w;
    w.z.resize(dim());
    w.u.resize(dim());
    w.kernel.resize(num_support_vectors());
    w.decision.resize(num_classes());
    // exp(−γ|sv − z|²) = exp(−Σ_f (√γ sv_f − √γ z_f)²): scales √γ, offset 0.
    w.expansion = std::make_shared<const detail::PackedKernelExpansion>(
        support_vectors, Eigen::VectorXd::Constant(dim(), std::sqrt(gamma)), 0.0, coefficients);
    return w;
  }

  /// Decision values of the N machines for one raw (unstandardised) frame. Allocation-free.
  /// Preconditions: x.size() == dim(), `ws` from workspace(), out.size() == num_classes().
  void decision_values(const Eigen::Ref<const Eigen::VectorXd>& x, SvmWorkspace& ws,
                       Eigen::Ref<Eigen::VectorXd> out) const noexcept {
    standardizer.apply_to(x, ws.z);
    const detail::PackedKernelExpansion* packed = ws.expansion.get();
    if (packed != nullptr && packed->size() == num_support_vectors() && packed->dim() == dim() &&
        packed->outputs() == num_classes() && ws.u.size() == dim() &&
        ws.kernel.size() == num_support_vectors()) {
      packed->evaluate(ws.z.data(), ws.u.data(), ws.kernel.data(), out.data());
    } else {
      detail::weighted_squared_distances(support_vectors, ws.z.data(), nullptr, ws.kernel);  // |sv_s - z|^2
      ws.kernel.array() = -gamma * ws.kernel.array();
      detail::kernel_exp(ws.kernel.data(), ws.kernel.size());
      out.noalias() = coefficients.transpose() * ws.kernel;
    }
    out += bias;
  }

  /// argmax of the decision values (ties: the lower index). Allocation-free.
  [[nodiscard]] Eigen::Index predict(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     SvmWorkspace& ws) const noexcept {
    decision_values(x, ws, ws.decision);
    return argmax(ws.decision);
  }

  /// Platt probabilities from decision values, normalised over the classes to sum 1. Requires
  /// has_probability(); out.size() == num_classes(). Allocation-free.
  void probabilities(const Eigen::Ref<const Eigen::VectorXd>& decision,
                     Eigen::Ref<Eigen::VectorXd> out) const noexcept {
    double sum = 0;
    for (Eigen::Index n = 0; n < num_classes(); ++n) {
      out(n) = sigmoid(platt_a(n) * decision(n) + platt_b(n));
      sum += out(n);
    }
    if (sum > 0)
      out /= sum;
    else
      out.setConstant(1.0 / static_cast<double>(num_classes()));
  }

  [[nodiscard]] static Eigen::Index argmax(const Eigen::Ref<const Eigen::VectorXd>& v) noexcept {
    Eigen::Index best = 0;
    for (Eigen::Index i = 1; i < v.size(); ++i)
      if (v(i) > v(best)) best = i;
    return best;
  }

  /// 1 / (1 + exp(t)) computed without overflow (libsvm sigmoid_predict with t = A f + B).
  [[nodiscard]] static double sigmoid(double t) noexcept {
    return t >= 0 ? std::exp(-t) / (1.0 + std::exp(-t)) : 1.0 / (1.0 + std::exp(t));
  }
};

}  // namespace imupose
