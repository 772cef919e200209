// Per-feature standardisation z = (x - mean) / scale, fitted on training rows and stored with a model so
// prediction applies the same transform. Used for GP inputs (one isotropic length-scale only makes sense
// when the features have comparable spread) and reusable for any feature vector (e.g. SVM features).
//
// scale is the population standard deviation (ddof = 0, as scikit-learn's StandardScaler); a feature
// whose spread is below kMinScale (constant in the training set) keeps scale 1 so it is centred but
// not blown up. A disabled standardizer is the identity (mean 0, scale 1) of the right dimension.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "imupose/core/error.hpp"

namespace imupose {

struct Standardizer {
  static constexpr double kMinScale = 1e-12;

  bool enabled = false;
  Eigen::VectorXd mean;   ///< per feature (d)
  Eigen::VectorXd scale;  ///< per feature (d), > 0

  /// Identity transform for `dim` features.
  static Standardizer identity(Eigen::Index dim) {
    Standardizer s;
    s.enabled = false;
    s.mean = Eigen::VectorXd::Zero(dim);
    s.scale = Eigen::VectorXd::Ones(dim);
    return s;
  }

  /// Largest |feature| accepted: squared differences (|Δ| ≤ 2e100) summed over any realistic number of
  /// rows stay finite, so mean and scale cannot overflow. Orientation features are radians or unit
  /// gravity components; anything near this bound is a broken recording, not a measurement.
  static constexpr double kMaxMagnitude = 1e100;

  /// Throws InvalidArgument naming the first entry of `x` (row, column or `names[column]`) that is NaN,
  /// Inf or beyond ±kMaxMagnitude; `who` starts the message. Callers run it before any expensive work.
  static void check_inputs(const Eigen::Ref<const Eigen::MatrixXd>& x, const std::string& who,
                           const std::vector<std::string>& names = {}) {
    for (Eigen::Index c = 0; c < x.cols(); ++c)
      for (Eigen::Index r = 0; r < x.rows(); ++r) {
        const double v = x(r, c);
        if (std::isfinite(v) && std::abs(v) <= kMaxMagnitude) continue;
        const std::string column = static_cast<std::size_t>(c) < names.size()
                                       ? "feature '" + names[static_cast<std::size_t>(c)] + "'"
                                       : "feature column " + std::to_string(c);
        char value[32];
        std::snprintf(value, sizeof value, "%.6g", v);
        throw InvalidArgument(who + ": row " + std::to_string(r) + ", " + column + " is " + value +
                              "; features must be finite with |x| <= 1e100");
      }
  }

  /// Fits mean and scale per column of `x` (rows are samples); `enable = false` gives identity(x.cols()).
  static Standardizer fit(const Eigen::Ref<const Eigen::MatrixXd>& x, bool enable = true) {
    if (!enable) return identity(x.cols());
    if (x.rows() < 1) throw InvalidArgument("Standardizer::fit: no rows");
    check_inputs(x, "Standardizer::fit");
    Standardizer s;
    s.enabled = true;
    s.mean = x.colwise().mean().transpose();
    s.scale.resize(x.cols());
    for (Eigen::Index k = 0; k < x.cols(); ++k) {
      const double sd = std::sqrt((x.col(k).array() - s.mean(k)).square().mean());
      s.scale(k) = sd > kMinScale ? sd : 1.0;
    }
    return s;
  }

  [[nodiscard]] Eigen::Index dim() const noexcept { return mean.size(); }

  /// Throws InvalidArgument unless mean/scale are finite, of equal size and scale > 0.
  void validate() const {
    if (mean.size() != scale.size())
      throw InvalidArgument("Standardizer: mean has " + std::to_string(mean.size()) + " entries, scale " +
                            std::to_string(scale.size()));
    if (!mean.allFinite() || !scale.allFinite() || (scale.array() <= 0.0).any())
      throw InvalidArgument("Standardizer: mean/scale must be finite and scale > 0");
  }

  /// Standardises rows of `x` (N×d).
  [[nodiscard]] Eigen::MatrixXd apply(const Eigen::Ref<const Eigen::MatrixXd>& x) const {
    check_cols(x.cols(), "apply");
    return ((x.rowwise() - mean.transpose()).array().rowwise() / scale.transpose().array()).matrix();
  }
  /// Maps standardised rows back to the original units.
  [[nodiscard]] Eigen::MatrixXd inverse(const Eigen::Ref<const Eigen::MatrixXd>& z) const {
    check_cols(z.cols(), "inverse");
    return ((z.array().rowwise() * scale.transpose().array()).matrix().rowwise() + mean.transpose());
  }
  /// One sample, allocation-free; precondition: x.size() == out.size() == dim().
  void apply_to(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const noexcept {
    out.array() = (x - mean).array() / scale.array();
  }

 private:
  void check_cols(Eigen::Index cols, const char* what) const {
    if (cols != dim())
      throw InvalidArgument(std::string("Standardizer::") + what + ": input has " + std::to_string(cols) +
                            " features, expected " + std::to_string(dim()));
  }
};

}  // namespace imupose
