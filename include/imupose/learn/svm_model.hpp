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
// Training with fixed (C, gamma) is train_one_vs_all() in svm_training.hpp; the grid search by
// cross-validation and the one-call training API (train_svm) are in svm_cross_validation.hpp.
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
#include "imupose/core/standardizer.hpp"
#include "imupose/learn/detail/kernel_exp.hpp"
#include "imupose/learn/detail/squared_distances.hpp"
#include "imupose/model/detail/binary_io.hpp"

namespace imupose {

/// Per-frame scratch memory for SvmModel prediction (make one per stream with SvmModel::workspace()).
struct SvmWorkspace {
  Eigen::VectorXd z;         ///< standardised input (d)
  Eigen::VectorXd kernel;    ///< K(sv_s, z) for every support vector (S)
  Eigen::VectorXd decision;  ///< decision values (N)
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
    w.kernel.resize(num_support_vectors());
    w.decision.resize(num_classes());
    return w;
  }

  /// Decision values of the N machines for one raw (unstandardised) frame. Allocation-free.
  /// Preconditions: x.size() == dim(), `ws` from workspace(), out.size() == num_classes().
  void decision_values(const Eigen::Ref<const Eigen::VectorXd>& x, SvmWorkspace& ws,
                       Eigen::Ref<Eigen::VectorXd> out) const noexcept {
    standardizer.apply_to(x, ws.z);
    detail::weighted_squared_distances(support_vectors, ws.z.data(), nullptr, ws.kernel);  // |sv_s - z|^2
    ws.kernel.array() = -gamma * ws.kernel.array();
    detail::kernel_exp(ws.kernel.data(), ws.kernel.size());
    out.noalias() = coefficients.transpose() * ws.kernel;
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

  // ---- payload codec of the model file's SVM section (kind 3; layout in models/README.md) ----
  //   u32 N, u32 d, u32 S, u8 standardised, u8 probability, u16 reserved (0), f64 gamma, f64 C,
  //   N x str class names, d x f64 mean, d x f64 scale, S*d x f64 support vectors (row-major),
  //   S*N x f64 coefficients (row-major), N x f64 biases, [N x f64 Platt A, N x f64 Platt B].

  void encode(detail::ByteWriter& w) const {
    validate();
    const Eigen::Index n = num_classes();
    const Eigen::Index d = dim();
    const Eigen::Index s = num_support_vectors();
    w.u32(static_cast<std::uint32_t>(n));
    w.u32(static_cast<std::uint32_t>(d));
    w.u32(static_cast<std::uint32_t>(s));
    w.u8(standardizer.enabled ? 1 : 0);
    w.u8(has_probability() ? 1 : 0);
    w.u16(0);
    w.f64(gamma);
    w.f64(c);
    for (const auto& name : class_names) w.str(name);
    for (Eigen::Index k = 0; k < d; ++k) w.f64(standardizer.mean(k));
    for (Eigen::Index k = 0; k < d; ++k) w.f64(standardizer.scale(k));
    for (Eigen::Index i = 0; i < s; ++i)
      for (Eigen::Index k = 0; k < d; ++k) w.f64(support_vectors(i, k));
    for (Eigen::Index i = 0; i < s; ++i)
      for (Eigen::Index k = 0; k < n; ++k) w.f64(coefficients(i, k));
    for (Eigen::Index k = 0; k < n; ++k) w.f64(bias(k));
    if (has_probability()) {
      for (Eigen::Index k = 0; k < n; ++k) w.f64(platt_a(k));
      for (Eigen::Index k = 0; k < n; ++k) w.f64(platt_b(k));
    }
  }

  /// Reads what encode() wrote. The counts are checked against the exact remaining payload size before
  /// anything is allocated; NaN/Inf, gamma/C/scale <= 0, empty or duplicate class names, non-zero
  /// reserved bits and trailing bytes are FormatErrors naming the absolute byte offset.
  static SvmModel decode(detail::ByteReader& r) {
    constexpr std::size_t kMaxName = 1U << 16U;
    const std::size_t at_counts = r.position();
    const std::uint64_t n = r.u32();
    const std::uint64_t d = r.u32();
    const std::uint64_t s = r.u32();
    if (n < 2 || n > 65536) r.fail_at(at_counts, "class count " + std::to_string(n) + " not in [2, 65536]");
    if (d < 1 || d > 65536)
      r.fail_at(at_counts + 4, "feature count " + std::to_string(d) + " not in [1, 65536]");
    const std::size_t at_flags = r.position();
    const std::uint8_t enabled = r.u8();
    const std::uint8_t prob = r.u8();
    if (enabled > 1)
      r.fail_at(at_flags, "standardisation flag " + std::to_string(enabled) + " is not 0 or 1");
    if (prob > 1) r.fail_at(at_flags + 1, "probability flag " + std::to_string(prob) + " is not 0 or 1");
    if (r.u16() != 0) r.fail_at(at_flags + 2, "reserved field is not zero");
    // Every class name takes >= 5 bytes (length + one character); then the doubles, counted term by
    // term in u64 (each product of two u32 fits) and compared with what remains.
    const std::uint64_t avail = r.remaining() / 8U;
    const std::uint64_t terms[] = {2U, 2U * d, s * d, s * n, n, prob == 1 ? 2U * n : 0U};
    std::uint64_t need = 0;
    for (const std::uint64_t t : terms) {
      if (t > avail || need > avail - t)
        r.fail_at(at_counts, "counts N=" + std::to_string(n) + " d=" + std::to_string(d) +
                                 " S=" + std::to_string(s) + " need more bytes than the section holds (" +
                                 std::to_string(r.remaining()) + ")");
      need += t;
    }
    if (need * 8U + 5U * n > r.remaining())
      r.fail_at(at_counts, "counts N=" + std::to_string(n) + " d=" + std::to_string(d) + " S=" +
                               std::to_string(s) + " need at least " + std::to_string(need * 8U + 5U * n) +
                               " bytes, section holds " + std::to_string(r.remaining()));
    SvmModel m;
    const std::size_t at_gamma = r.position();
    m.gamma = r.finite_f64("gamma");
    if (m.gamma <= 0) r.fail_at(at_gamma, "gamma must be > 0");
    m.c = r.finite_f64("C");
    if (m.c <= 0) r.fail_at(at_gamma + 8, "C must be > 0");
    std::set<std::string> seen;
    m.class_names.reserve(static_cast<std::size_t>(n));
    for (std::uint64_t k = 0; k < n; ++k) {
      const std::size_t at = r.position();
      std::string name = r.str(kMaxName);
      if (name.empty() || !seen.insert(name).second)
        r.fail_at(at, "class name '" + name + "' is empty or not unique");
      m.class_names.push_back(std::move(name));
    }
    const std::uint64_t need_after_names = (need - 2U) * 8U;  // gamma and C are read
    if (need_after_names != r.remaining())
      r.fail_at(at_counts, "counts N=" + std::to_string(n) + " d=" + std::to_string(d) +
                               " S=" + std::to_string(s) + " need " + std::to_string(need_after_names) +
                               " bytes after the class names, section has " + std::to_string(r.remaining()));
    const auto ni = static_cast<Eigen::Index>(n);
    const auto di = static_cast<Eigen::Index>(d);
    const auto si = static_cast<Eigen::Index>(s);
    m.standardizer.enabled = enabled == 1;
    m.standardizer.mean.resize(di);
    m.standardizer.scale.resize(di);
    for (Eigen::Index k = 0; k < di; ++k) m.standardizer.mean(k) = r.finite_f64("feature mean");
    for (Eigen::Index k = 0; k < di; ++k) {
      const std::size_t at = r.position();
      m.standardizer.scale(k) = r.finite_f64("feature scale");
      if (m.standardizer.scale(k) <= 0) r.fail_at(at, "feature scale is not positive");
    }
    m.support_vectors.resize(si, di);
    for (Eigen::Index i = 0; i < si; ++i)
      for (Eigen::Index k = 0; k < di; ++k) m.support_vectors(i, k) = r.finite_f64("support vector");
    m.coefficients.resize(si, ni);
    for (Eigen::Index i = 0; i < si; ++i)
      for (Eigen::Index k = 0; k < ni; ++k) m.coefficients(i, k) = r.finite_f64("coefficient");
    m.bias.resize(ni);
    for (Eigen::Index k = 0; k < ni; ++k) m.bias(k) = r.finite_f64("bias");
    if (prob == 1) {
      m.platt_a.resize(ni);
      m.platt_b.resize(ni);
      for (Eigen::Index k = 0; k < ni; ++k) m.platt_a(k) = r.finite_f64("Platt A");
      for (Eigen::Index k = 0; k < ni; ++k) m.platt_b(k) = r.finite_f64("Platt B");
    }
    return m;
  }
};

}  // namespace imupose
