// Baseline pose predictors, so the GP's benefit is measured rather than assumed (poseeval runs them on
// the same folds as the GP of Section 2.2-2.3):
//   - mean pose: predicts the training mean ȳ for every frame (what the GP tends to far from its data,
//     Eq. 6 with k* → 0), the floor any regression must beat;
//   - nearest neighbour(s) in the standardised sensor space: a non-parametric lookup without the GP's
//     smoothing and noise model;
//   - ridge regression: the best linear map from features to joint angles, λ chosen by cross-validation
//     on the training data only (folds by sequence when sequence ids are given, since neighbouring
//     frames of one take are strongly correlated and random folds would leak).
//
// They share the GP's shape: fit_*(x, y, options) with x M×d raw features and y M×D targets, and
// predict_mean(model, x) → N×D, so templates can swap them (predict_mean is overloaded like the GP's).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "imupose/core/error.hpp"
#include "imupose/core/standardizer.hpp"

namespace imupose {

namespace detail {

inline void check_baseline_training(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                    const Eigen::Ref<const Eigen::MatrixXd>& y, const char* who,
                                    Eigen::Index min_rows) {
  if (x.rows() != y.rows())
    throw InvalidArgument(std::string(who) + ": X has " + std::to_string(x.rows()) + " rows but Y has " +
                          std::to_string(y.rows()));
  if (x.rows() < min_rows)
    throw InvalidArgument(std::string(who) + ": need at least " + std::to_string(min_rows) +
                          " training rows, got " + std::to_string(x.rows()));
  if (y.cols() < 1) throw InvalidArgument(std::string(who) + ": Y has no target columns");
  if (!x.allFinite()) throw InvalidArgument(std::string(who) + ": X contains NaN or Inf");
  if (!y.allFinite()) throw InvalidArgument(std::string(who) + ": Y contains NaN or Inf");
}

inline void check_baseline_input(Eigen::Index expected_cols, const Eigen::Ref<const Eigen::MatrixXd>& x,
                                 const char* who) {
  if (x.cols() != expected_cols)
    throw InvalidArgument(std::string(who) + ": input has " + std::to_string(x.cols()) +
                          " features, expected " + std::to_string(expected_cols));
  if (!x.allFinite()) throw InvalidArgument(std::string(who) + ": input contains NaN or Inf");
}

}  // namespace detail

// ---- mean pose ----------------------------------------------------------------------------------

struct MeanPoseModel {
  Eigen::VectorXd y_mean;  ///< D
  Eigen::Index input_dim = 0;
};

inline MeanPoseModel fit_mean_pose(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                   const Eigen::Ref<const Eigen::MatrixXd>& y) {
  detail::check_baseline_training(x, y, "fit_mean_pose", 1);
  return MeanPoseModel{y.colwise().mean().transpose(), x.cols()};
}

inline Eigen::MatrixXd predict_mean(const MeanPoseModel& m, const Eigen::Ref<const Eigen::MatrixXd>& x) {
  detail::check_baseline_input(m.input_dim, x, "MeanPoseModel");
  return m.y_mean.transpose().replicate(x.rows(), 1);
}

// ---- nearest neighbours -------------------------------------------------------------------------

struct NearestNeighborOptions {
  int k = 1;                       ///< neighbours averaged (1 = the classic 1-NN)
  bool standardize_inputs = true;  ///< Euclidean distance in the standardised space (else raw units)
};

struct NearestNeighborModel {
  Standardizer input_standardizer;
  Eigen::MatrixXd x_train;  ///< M×d, standardised
  Eigen::MatrixXd y_train;  ///< M×D
  int k = 1;
};

inline NearestNeighborModel fit_nearest_neighbor(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                                 const Eigen::Ref<const Eigen::MatrixXd>& y,
                                                 const NearestNeighborOptions& options = {}) {
  detail::check_baseline_training(x, y, "fit_nearest_neighbor", 1);
  if (options.k < 1)
    throw InvalidArgument("fit_nearest_neighbor: k must be >= 1, got " + std::to_string(options.k));
  NearestNeighborModel m;
  m.input_standardizer = Standardizer::fit(x, options.standardize_inputs);
  m.x_train = m.input_standardizer.apply(x);
  m.y_train = y;
  m.k = static_cast<int>(std::min<Eigen::Index>(options.k, x.rows()));
  return m;
}

/// Mean of the targets of the k nearest training rows (ties: lowest index first, deterministic).
inline Eigen::MatrixXd predict_mean(const NearestNeighborModel& m,
                                    const Eigen::Ref<const Eigen::MatrixXd>& x) {
  detail::check_baseline_input(m.x_train.cols(), x, "NearestNeighborModel");
  const Eigen::MatrixXd z = m.input_standardizer.apply(x);
  const Eigen::VectorXd train_sq = m.x_train.rowwise().squaredNorm();
  Eigen::MatrixXd out(x.rows(), m.y_train.cols());
  std::vector<std::pair<double, Eigen::Index>> best;
  // Blocked |a|² + |b|² − 2a·b distances: one GEMM per block of test rows.
  constexpr Eigen::Index kBlock = 256;
  for (Eigen::Index r0 = 0; r0 < z.rows(); r0 += kBlock) {
    const Eigen::Index nb = std::min(kBlock, z.rows() - r0);
    const Eigen::MatrixXd cross = z.middleRows(r0, nb) * m.x_train.transpose();
    for (Eigen::Index i = 0; i < nb; ++i) {
      const double zi = z.row(r0 + i).squaredNorm();
      best.clear();
      for (Eigen::Index j = 0; j < m.x_train.rows(); ++j)
        best.emplace_back(zi + train_sq(j) - 2 * cross(i, j), j);
      const auto kth = best.begin() + (m.k - 1);
      std::nth_element(best.begin(), kth, best.end());
      std::sort(best.begin(), kth + 1);
      out.row(r0 + i).setZero();
      for (int q = 0; q < m.k; ++q)
        out.row(r0 + i) += m.y_train.row(best[static_cast<std::size_t>(q)].second);
      out.row(r0 + i) /= static_cast<double>(m.k);
    }
  }
  return out;
}

// ---- ridge regression ---------------------------------------------------------------------------

struct RidgeOptions {
  /// Candidate λ (on standardised inputs and centred targets: minimise |Y − XW|² + λ|W|²).
  std::vector<double> lambdas{1e-4, 1e-3, 1e-2, 1e-1, 1, 10, 100, 1000, 1e4};
  int folds = 5;  ///< CV folds (contiguous blocks or groups, see fit_ridge)
  bool standardize_inputs = true;
};

struct RidgeModel {
  Standardizer input_standardizer;
  Eigen::VectorXd intercept;  ///< D: prediction = intercept + z·coef, z the standardised input
  Eigen::MatrixXd coef;       ///< d×D on standardised inputs
  double lambda = 0;          ///< chosen λ
  std::vector<double> cv_lambdas;
  std::vector<double> cv_errors;  ///< mean absolute CV error per λ (target units), NaN if not evaluated
};

namespace detail {

inline Eigen::MatrixXd ridge_solve(const Eigen::MatrixXd& z, const Eigen::MatrixXd& yc, double lambda) {
  Eigen::MatrixXd a = z.transpose() * z;
  a.diagonal().array() += lambda;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(a);
  return ldlt.solve(z.transpose() * yc);
}

// Fold index per row: by group (sequence) when given, spreading groups round-robin over the folds;
// otherwise contiguous blocks (neighbouring frames of one recording stay together).
inline std::vector<int> cv_fold_ids(Eigen::Index rows, int folds, const std::vector<int>& groups) {
  std::vector<int> id(static_cast<std::size_t>(rows));
  if (!groups.empty()) {
    std::map<int, int> order;
    for (int g : groups) order.emplace(g, 0);
    int k = 0;
    for (auto& kv : order) kv.second = k++ % folds;
    for (Eigen::Index r = 0; r < rows; ++r)
      id[static_cast<std::size_t>(r)] = order[groups[static_cast<std::size_t>(r)]];
  } else {
    for (Eigen::Index r = 0; r < rows; ++r)
      id[static_cast<std::size_t>(r)] = static_cast<int>(r * folds / std::max<Eigen::Index>(1, rows));
  }
  return id;
}

}  // namespace detail

/// Fits ridge regression; λ is chosen among options.lambdas by k-fold CV on (x, y) only (lowest mean
/// absolute error), then the model is refit on all rows. `groups` (optional, one id per row, e.g. the
/// sequence/take) keeps each group inside one fold.
inline RidgeModel fit_ridge(const Eigen::Ref<const Eigen::MatrixXd>& x,
                            const Eigen::Ref<const Eigen::MatrixXd>& y, const RidgeOptions& options = {},
                            const std::vector<int>& groups = {}) {
  detail::check_baseline_training(x, y, "fit_ridge", 2);
  if (options.lambdas.empty()) throw InvalidArgument("fit_ridge: no candidate lambdas");
  for (double l : options.lambdas)
    if (!(l >= 0) || !std::isfinite(l)) throw InvalidArgument("fit_ridge: lambda must be finite and >= 0");
  if (!groups.empty() && static_cast<Eigen::Index>(groups.size()) != x.rows())
    throw InvalidArgument("fit_ridge: " + std::to_string(groups.size()) + " group ids for " +
                          std::to_string(x.rows()) + " rows");
  RidgeModel m;
  m.input_standardizer = Standardizer::fit(x, options.standardize_inputs);
  const Eigen::MatrixXd z = m.input_standardizer.apply(x);
  m.cv_lambdas = options.lambdas;
  m.cv_errors.assign(options.lambdas.size(), std::numeric_limits<double>::quiet_NaN());

  int folds = std::max(2, options.folds);
  if (!groups.empty()) {
    std::vector<int> distinct(groups);
    std::sort(distinct.begin(), distinct.end());
    folds = std::min<int>(folds,
                          static_cast<int>(std::unique(distinct.begin(), distinct.end()) - distinct.begin()));
  }
  folds = static_cast<int>(std::min<Eigen::Index>(folds, x.rows()));
  m.lambda = options.lambdas.front();
  if (options.lambdas.size() > 1 && folds >= 2) {
    const std::vector<int> fid = detail::cv_fold_ids(x.rows(), folds, groups);
    std::vector<double> abs_sum(options.lambdas.size(), 0.0);
    double count = 0;
    for (int f = 0; f < folds; ++f) {
      std::vector<Eigen::Index> tr, te;
      for (Eigen::Index r = 0; r < x.rows(); ++r)
        (fid[static_cast<std::size_t>(r)] == f ? te : tr).push_back(r);
      if (tr.size() < 2 || te.empty()) continue;
      Eigen::MatrixXd ztr(static_cast<Eigen::Index>(tr.size()), z.cols()), ytr(ztr.rows(), y.cols());
      Eigen::MatrixXd zte(static_cast<Eigen::Index>(te.size()), z.cols()), yte(zte.rows(), y.cols());
      for (std::size_t i = 0; i < tr.size(); ++i) {
        ztr.row(static_cast<Eigen::Index>(i)) = z.row(tr[i]);
        ytr.row(static_cast<Eigen::Index>(i)) = y.row(tr[i]);
      }
      for (std::size_t i = 0; i < te.size(); ++i) {
        zte.row(static_cast<Eigen::Index>(i)) = z.row(te[i]);
        yte.row(static_cast<Eigen::Index>(i)) = y.row(te[i]);
      }
      const Eigen::RowVectorXd zmu = ztr.colwise().mean(), ymu = ytr.colwise().mean();
      const Eigen::MatrixXd ztc = ztr.rowwise() - zmu, ytc = ytr.rowwise() - ymu;
      for (std::size_t li = 0; li < options.lambdas.size(); ++li) {
        const Eigen::MatrixXd w = detail::ridge_solve(ztc, ytc, options.lambdas[li]);
        const Eigen::MatrixXd pred = ((zte.rowwise() - zmu) * w).rowwise() + ymu;
        abs_sum[li] += (pred - yte).cwiseAbs().sum();
      }
      count += static_cast<double>(yte.size());
    }
    if (count > 0) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t li = 0; li < options.lambdas.size(); ++li) {
        m.cv_errors[li] = abs_sum[li] / count;
        if (m.cv_errors[li] < best) {
          best = m.cv_errors[li];
          m.lambda = options.lambdas[li];
        }
      }
    }
  }
  const Eigen::RowVectorXd zmu = z.colwise().mean();
  const Eigen::VectorXd y_mean = y.colwise().mean().transpose();
  const Eigen::MatrixXd zc = z.rowwise() - zmu;
  m.coef = detail::ridge_solve(zc, y.rowwise() - y_mean.transpose(), m.lambda);
  // Fold the centring of z into the intercept: pred = ȳ + (z − z̄)W (the intercept is not penalised).
  m.intercept = y_mean - (zmu * m.coef).transpose();
  return m;
}

inline Eigen::MatrixXd predict_mean(const RidgeModel& m, const Eigen::Ref<const Eigen::MatrixXd>& x) {
  detail::check_baseline_input(m.coef.rows(), x, "RidgeModel");
  return (m.input_standardizer.apply(x) * m.coef).rowwise() + m.intercept.transpose();
}

}  // namespace imupose
