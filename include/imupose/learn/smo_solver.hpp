// Binary C-SVC with an RBF kernel, solved by SMO with second-order working-set selection.
//
// Dual problem (y_i in {-1,+1}, K(a,b) = exp(-gamma*|a-b|^2), Q_ij = y_i y_j K(x_i, x_j)):
//
//     min_alpha  f(alpha) = 1/2 alpha' Q alpha - e' alpha
//     s.t.       0 <= alpha_i <= C_i,   y' alpha = 0,
//
// with C_i = C * positive_weight for y_i = +1 and C * negative_weight for y_i = -1. The solver is the
// algorithm of libsvm's Solver class (Chang & Lin), i.e. decomposition with two-variable subproblems
// where the pair (i, j) is chosen by WSS 3 of Fan, Chen & Lin, "Working set selection using second
// order information for training SVM", JMLR 6 (2005): i maximises -y_i grad_i over I_up, j minimises the
// second-order decrease -(b_ij^2)/a_ij over I_low with b_ij > 0. It stops when the maximal violation
// m(alpha) - M(alpha) < epsilon (Fan-Chen-Lin Eq. 11), and uses libsvm's shrinking heuristic: variables
// that sit at a bound and are unlikely to move are removed from the active set; when the violation
// first falls below 10*epsilon all variables are restored (gradient reconstructed from G_bar), and
// before the final stop the full gradient is reconstructed and the stopping test is repeated on the
// whole set, so shrinking never changes which optimality condition the returned solution satisfies.
//
// Conventions: the decision function is f(x) = sum_i alpha_i y_i K(x_i, x) + b. libsvm stores
// rho = -b (its decision value is sum - rho); SmoResult::b is ours, SmoResult::rho() gives libsvm's.
//
// Differences from libsvm, on purpose: kernel rows are stored in double (libsvm: float), so the
// gradient and the KKT conditions are exact to rounding; samples are dense row-major vectors and a row
// is computed with |a-b|^2 directly (never negative, exactly 0 on the diagonal), and its exponentials
// all take Eigen's packet exp (rbf_kernel_row), so a kernel entry depends on its two samples only: rows
// read from a shared kernel table (a cross-validation's, rbf_kernel_table.hpp) give the same doubles.
// Everything is deterministic: the same input gives bit-identical output (no threads, no randomness;
// ties in the working-set selection resolve as in libsvm, to the later index).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "imupose/core/error.hpp"
#include "imupose/learn/detail/kernel_row_cache.hpp"
#include "imupose/learn/detail/kernel_row_gather.hpp"
#include "imupose/learn/detail/rbf_kernel_table.hpp"
#include "imupose/learn/detail/smo_working_set.hpp"

namespace imupose {
struct SmoOptions {
  double c = 1.0;                ///< box constraint C (> 0)
  double gamma = 1.0;            ///< RBF kernel width gamma (> 0), k = exp(-gamma |a-b|^2)
  double epsilon = 1e-3;         ///< stopping tolerance on m(alpha) - M(alpha) (libsvm -e)
  double positive_weight = 1.0;  ///< C multiplier for y = +1 (libsvm -w1)
  double negative_weight = 1.0;  ///< C multiplier for y = -1 (libsvm -w-1)
  /// Kernel-row cache budget (raised to two full rows); with a kernel table at most
  /// kTableBackedCacheBytes.
  std::size_t cache_bytes = 100U << 20U;
  bool shrinking = true;            ///< libsvm -h
  std::int64_t max_iterations = 0;  ///< 0: libsvm's default max(10^7, 100 l)
  /// Optional precomputed kernel matrix of a superset of the samples (shared by many runs, e.g. a
  /// cross-validation) and the table row of each sample (x.rows() entries); its gamma must be `gamma`.
  /// Both null: the solver computes kernel rows from x. The result is bit-identical either way (see
  /// rbf_kernel_table.hpp); only the work differs.
  const detail::RbfKernelTable* kernel_table = nullptr;
  const std::vector<Eigen::Index>* kernel_rows = nullptr;
};

/// The row cache of a solver that reads a kernel table holds at most this much. A miss there is a
/// gather from the table, not d distances and an exponential per entry, so a large cache saves little,
/// and it costs: every index swap of the shrinking walks all cached rows, and the cache competes with
/// the table for the last-level cache. Measured on posetrain's cross-validation (2400-frame problems,
/// rows of 19 KB): 10-20 MB per solver ran about 10 % faster than 100 MB (docs/training.md).
inline constexpr std::size_t kTableBackedCacheBytes = std::size_t{16} << 20U;

struct SmoResult {
  Eigen::VectorXd alpha;   ///< dual variables in the input order, 0 <= alpha_i <= C_i
  double b = 0.0;          ///< bias of f(x) = sum alpha_i y_i K(x_i, x) + b
  double objective = 0.0;  ///< dual objective 1/2 alpha'Q alpha - e'alpha at the solution
  std::int64_t iterations = 0;
  bool hit_iteration_limit = false;          ///< true: stopped by max_iterations, not by the epsilon test
  double final_violation = 0.0;              ///< m(alpha) - M(alpha) over all variables at return
  Eigen::Index support_vectors = 0;          ///< alpha_i > 0
  Eigen::Index bounded_support_vectors = 0;  ///< alpha_i == C_i
  [[nodiscard]] double rho() const noexcept { return -b; }  ///< libsvm's convention
};

/// RBF kernel exp(-gamma |a-b|^2).
template <typename A, typename B>
double rbf_kernel(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, double gamma) {
  return std::exp(-gamma * (a - b).squaredNorm());
}

namespace detail {

/// libsvm's Solver specialised to C-SVC with an RBF kernel on dense features.
class SmoSolver {
 public:
  SmoSolver(const Eigen::Ref<const Eigen::MatrixXd>& x, const Eigen::Ref<const Eigen::VectorXi>& y,
            const SmoOptions& opt)
      : l_(static_cast<std::size_t>(x.rows())),
        opt_(opt),
        table_(opt.kernel_table),
        y_(l_),
        alpha_(l_, 0.0),
        g_(l_),
        g_bar_(l_, 0.0),
        status_(l_, kAtLower),
        active_set_(l_),
        qd_(l_, 1.0),
        tmp_(static_cast<Eigen::Index>(l_) + 1),
        cache_(l_, opt.kernel_table != nullptr ? std::min(opt.cache_bytes, kTableBackedCacheBytes)
                                               : opt.cache_bytes) {
    for (std::size_t i = 0; i < l_; ++i) {
      y_[i] = static_cast<signed char>(y(static_cast<Eigen::Index>(i)) > 0 ? 1 : -1);
      active_set_[i] = i;
    }
    if (table_ != nullptr)
      table_row_ = *opt.kernel_rows;
    else
      x_ = x;
    c_pos_ = opt.c * opt.positive_weight;
    c_neg_ = opt.c * opt.negative_weight;
    active_size_ = l_;
  }

  SmoResult solve() {
    // Gradient of f at alpha = 0 is -e; G_bar (sum over upper-bounded j of C_j Q_ij) is 0.
    std::fill(g_.begin(), g_.end(), -1.0);
    const std::int64_t l64 = static_cast<std::int64_t>(l_);
    const std::int64_t max_iter =
        opt_.max_iterations > 0 ? opt_.max_iterations : std::max<std::int64_t>(10000000, 100 * l64);
    std::int64_t iter = 0;
    std::int64_t counter = std::min<std::int64_t>(l64, 1000) + 1;
    while (iter < max_iter) {
      if (--counter == 0) {
        counter = std::min<std::int64_t>(l64, 1000);
        if (opt_.shrinking) do_shrinking();
      }
      std::size_t i = 0;
      std::size_t j = 0;
      if (!select_working_set(i, j)) {
        // Optimal on the active set: reconstruct the whole gradient and test again on all variables.
        reconstruct_gradient();
        active_size_ = l_;
        if (!select_working_set(i, j)) break;
        counter = 1;  // shrink again at the next iteration
      }
      ++iter;
      update_pair(i, j);
    }
    SmoResult r;
    r.hit_iteration_limit = iter >= max_iter;
    if (active_size_ < l_) {
      reconstruct_gradient();
      active_size_ = l_;
    }
    r.iterations = iter;
    r.b = -calculate_rho();
    r.final_violation = violation();
    double v = 0.0;
    for (std::size_t i = 0; i < l_; ++i) v += alpha_[i] * (g_[i] - 1.0);  // f = 1/2 a'(G + p), p = -e
    r.objective = v / 2.0;
    r.alpha.resize(static_cast<Eigen::Index>(l_));
    for (std::size_t i = 0; i < l_; ++i) {
      r.alpha(static_cast<Eigen::Index>(active_set_[i])) = alpha_[i];
      if (alpha_[i] > 0.0) ++r.support_vectors;
      if (status_[i] == kAtUpper) ++r.bounded_support_vectors;
    }
    return r;
  }

 private:
  static constexpr double kTau = kSmoTau;
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  static Eigen::Map<Eigen::ArrayXd> column(std::vector<double>& v, Eigen::Index n) { return {v.data(), n}; }
  static Eigen::Map<const Eigen::ArrayXd> column(const double* p, Eigen::Index n) { return {p, n}; }

  [[nodiscard]] double c_of(std::size_t i) const { return y_[i] > 0 ? c_pos_ : c_neg_; }
  void update_status(std::size_t i) {
    if (alpha_[i] >= c_of(i))
      status_[i] = kAtUpper;
    else if (alpha_[i] <= 0)
      status_[i] = kAtLower;
    else
      status_[i] = kFree;
  }
  [[nodiscard]] bool upper(std::size_t i) const { return status_[i] == kAtUpper; }
  [[nodiscard]] bool lower(std::size_t i) const { return status_[i] == kAtLower; }
  [[nodiscard]] bool is_free(std::size_t i) const { return status_[i] == kFree; }

  /// Row i of Q over the first len (permuted) indices. Pointer valid until the second-next get_q.
  const double* get_q(std::size_t i, std::size_t len) {
    std::size_t have = 0;
    double* row = cache_.get(i, len, have);
    if (have < len) {
      const Eigen::Index a = static_cast<Eigen::Index>(have);
      const Eigen::Index n = static_cast<Eigen::Index>(len - have);
      const double yi = y_[i];
      if (table_ != nullptr) {
        // The same doubles rbf_kernel_row() gives below, read instead of recomputed.
        gather_q_row(table_->row(table_row_[i]), static_cast<std::size_t>(table_->rows()), table_row_.data(),
                     y_.data(), y_[i], have, len, row);
        return row;
      }
      rbf_kernel_row(x_.middleRows(a, n), x_.row(static_cast<Eigen::Index>(i)), opt_.gamma, tmp_);
      for (Eigen::Index k = 0; k < n; ++k)
        row[a + k] = yi * static_cast<double>(y_[have + static_cast<std::size_t>(k)]) * tmp_(k);
    }
    return row;
  }

  /// Exchanges variables i and j (libsvm's swap_index) except in the row cache, which the caller
  /// updates (KernelRowCache::swap_indices for all of a shrinking's swaps at once).
  void swap_variables(std::size_t i, std::size_t j) {
    std::swap(y_[i], y_[j]);
    std::swap(g_[i], g_[j]);
    std::swap(status_[i], status_[j]);
    std::swap(alpha_[i], alpha_[j]);
    std::swap(active_set_[i], active_set_[j]);
    std::swap(g_bar_[i], g_bar_[j]);
    if (table_ != nullptr)
      std::swap(table_row_[i], table_row_[j]);
    else
      x_.row(static_cast<Eigen::Index>(i)).swap(x_.row(static_cast<Eigen::Index>(j)));
    // qd_ is 1 for every RBF sample; nothing to swap.
  }

  /// Fan-Chen-Lin WSS 3 (libsvm select_working_set, detail/smo_working_set.hpp). Returns false when
  /// optimal within epsilon.
  bool select_working_set(std::size_t& out_i, std::size_t& out_j) {
    const SmoVariables vars{g_.data(), y_.data(), status_.data(), active_size_};
    const MaxViolator up = next_up_known_ ? next_up_ : find_max_violator(vars);
    next_up_known_ = false;
    if (up.index == -1) return false;  // I_up empty: m(alpha) = -inf, optimal
    const auto i = static_cast<std::size_t>(up.index);
    const SecondChoice low = find_second_choice(vars, up, get_q(i, active_size_), qd_.data());
    if (up.gmax + low.gmax2 < opt_.epsilon || low.index == -1) return false;
    out_i = i;
    out_j = static_cast<std::size_t>(low.index);
    return true;
  }

  /// Solves the two-variable subproblem analytically and updates G and G_bar (libsvm Solve body).
  void update_pair(std::size_t i, std::size_t j) {
    const double* q_i = get_q(i, active_size_);
    const double* q_j = get_q(j, active_size_);
    const double c_i = c_of(i);
    const double c_j = c_of(j);
    const double old_ai = alpha_[i];
    const double old_aj = alpha_[j];
    double& ai = alpha_[i];
    double& aj = alpha_[j];
    if (y_[i] != y_[j]) {
      double quad = qd_[i] + qd_[j] + 2 * q_i[j];
      if (quad <= 0) quad = kTau;
      const double delta = (-g_[i] - g_[j]) / quad;
      const double diff = ai - aj;
      ai += delta;
      aj += delta;
      if (diff > 0) {
        if (aj < 0) {
          aj = 0;
          ai = diff;
        }
      } else if (ai < 0) {
        ai = 0;
        aj = -diff;
      }
      if (diff > c_i - c_j) {
        if (ai > c_i) {
          ai = c_i;
          aj = c_i - diff;
        }
      } else if (aj > c_j) {
        aj = c_j;
        ai = c_j + diff;
      }
    } else {
      double quad = qd_[i] + qd_[j] - 2 * q_i[j];
      if (quad <= 0) quad = kTau;
      const double delta = (g_[i] - g_[j]) / quad;
      const double sum = ai + aj;
      ai -= delta;
      aj += delta;
      if (sum > c_i) {
        if (ai > c_i) {
          ai = c_i;
          aj = sum - c_i;
        }
      } else if (aj < 0) {
        aj = 0;
        ai = sum;
      }
      if (sum > c_j) {
        if (aj > c_j) {
          aj = c_j;
          ai = sum - c_j;
        }
      } else if (ai < 0) {
        ai = 0;
        aj = sum;
      }
    }
    // The bounds first (they depend on alpha only), so that the pass that updates G (libsvm's loop
    // G_k += Q_ik dai + Q_jk daj) also finds the next iteration's i.
    const bool ui = upper(i);
    const bool uj = upper(j);
    update_status(i);
    update_status(j);
    const SmoVariables vars{g_.data(), y_.data(), status_.data(), active_size_};
    next_up_ = update_gradient_find_max_violator(g_.data(), vars, {q_i, q_j, ai - old_ai, aj - old_aj});
    next_up_known_ = true;
    if (ui != upper(i)) {
      const double* qi_full = get_q(i, l_);
      const double s = ui ? -c_i : c_i;
      column(g_bar_, static_cast<Eigen::Index>(l_)) += s * column(qi_full, static_cast<Eigen::Index>(l_));
    }
    if (uj != upper(j)) {
      const double* qj_full = get_q(j, l_);
      const double s = uj ? -c_j : c_j;
      column(g_bar_, static_cast<Eigen::Index>(l_)) += s * column(qj_full, static_cast<Eigen::Index>(l_));
    }
  }

  /// Recomputes G for the inactive variables from G_bar and the free variables (libsvm).
  void reconstruct_gradient() {
    if (active_size_ == l_) return;
    for (std::size_t j = active_size_; j < l_; ++j) g_[j] = g_bar_[j] - 1.0;
    // The free variables are listed first, so that the sums below run without a branch per entry (the
    // same terms in the same order: the same doubles).
    free_list_.clear();
    for (std::size_t j = 0; j < active_size_; ++j)
      if (is_free(j)) free_list_.push_back(j);
    const std::size_t nr_free = free_list_.size();
    // Pick the loop order that touches fewer kernel entries (libsvm's heuristic).
    if (nr_free * l_ > 2 * active_size_ * (l_ - active_size_)) {
      for (std::size_t i = active_size_; i < l_; ++i) {
        const double* q_i = get_q(i, active_size_);
        double g = g_[i];
        for (const std::size_t j : free_list_) g += alpha_[j] * q_i[j];
        g_[i] = g;
      }
    } else {
      const auto inactive = static_cast<Eigen::Index>(l_ - active_size_);
      for (const std::size_t i : free_list_) {
        const double* q_i = get_q(i, l_);
        column(g_, static_cast<Eigen::Index>(l_)).tail(inactive) +=
            alpha_[i] * column(q_i, static_cast<Eigen::Index>(l_)).tail(inactive);
      }
    }
  }

  [[nodiscard]] bool be_shrunk(std::size_t i, double gmax1, double gmax2) const {
    if (upper(i)) return y_[i] > 0 ? -g_[i] > gmax1 : -g_[i] > gmax2;
    if (lower(i)) return y_[i] > 0 ? g_[i] > gmax2 : g_[i] > gmax1;
    return false;
  }

  void do_shrinking() {
    next_up_known_ = false;  // the active set changes
    double gmax1 = -kInf;    // max { -y_i grad_i : i in I_up }
    double gmax2 = -kInf;    // max {  y_i grad_i : i in I_low }
    for (std::size_t i = 0; i < active_size_; ++i) {
      if (y_[i] > 0) {
        if (!upper(i)) gmax1 = std::max(gmax1, -g_[i]);
        if (!lower(i)) gmax2 = std::max(gmax2, g_[i]);
      } else {
        if (!upper(i)) gmax2 = std::max(gmax2, -g_[i]);
        if (!lower(i)) gmax1 = std::max(gmax1, g_[i]);
      }
    }
    if (!unshrink_ && gmax1 + gmax2 <= opt_.epsilon * 10) {
      unshrink_ = true;
      reconstruct_gradient();
      active_size_ = l_;
    }
    for (std::size_t i = 0; i < active_size_; ++i) {
      if (!be_shrunk(i, gmax1, gmax2)) continue;
      --active_size_;
      while (active_size_ > i) {
        if (!be_shrunk(active_size_, gmax1, gmax2)) {
          swap_variables(i, active_size_);
          shrink_swaps_.emplace_back(i, active_size_);
          break;
        }
        --active_size_;
      }
    }
    // Nothing reads the cache in the loop above: its rows follow all the swaps in one pass.
    cache_.swap_indices(shrink_swaps_);
    shrink_swaps_.clear();
  }

  /// libsvm calculate_rho: mean of y_i G_i over free variables, else midpoint of the feasible range.
  [[nodiscard]] double calculate_rho() const {
    std::size_t nr_free = 0;
    double ub = kInf;
    double lb = -kInf;
    double sum_free = 0;
    for (std::size_t i = 0; i < active_size_; ++i) {
      const double yg = y_[i] * g_[i];
      if (upper(i)) {
        if (y_[i] < 0)
          ub = std::min(ub, yg);
        else
          lb = std::max(lb, yg);
      } else if (lower(i)) {
        if (y_[i] > 0)
          ub = std::min(ub, yg);
        else
          lb = std::max(lb, yg);
      } else {
        ++nr_free;
        sum_free += yg;
      }
    }
    return nr_free > 0 ? sum_free / static_cast<double>(nr_free) : (ub + lb) / 2;
  }

  /// m(alpha) - M(alpha) over the active set (the quantity the stopping test compares to epsilon).
  [[nodiscard]] double violation() const {
    double up = -kInf;
    double low = -kInf;
    for (std::size_t t = 0; t < active_size_; ++t) {
      if (y_[t] > 0) {
        if (!upper(t)) up = std::max(up, -g_[t]);
        if (!lower(t)) low = std::max(low, g_[t]);
      } else {
        if (!lower(t)) up = std::max(up, g_[t]);
        if (!upper(t)) low = std::max(low, -g_[t]);
      }
    }
    return std::isfinite(up + low) ? up + low : 0.0;
  }

  std::size_t l_;
  SmoOptions opt_;
  // Samples in the current permuted order (libsvm swaps its x pointers; we swap the d values), row
  // major so a kernel row is a contiguous sweep. Empty when a kernel table is used; then table_row_
  // holds each (permuted) sample's table row instead.
  RowMajorSamples x_;
  const RbfKernelTable* table_ = nullptr;
  std::vector<Eigen::Index> table_row_;
  std::vector<signed char> y_;
  std::vector<double> alpha_;
  std::vector<double> g_;
  std::vector<double> g_bar_;
  std::vector<SmoBound> status_;
  // i of the next working set, found by the last gradient update over the current active set; stale
  // once shrinking or a full-set test changes that set.
  MaxViolator next_up_;
  bool next_up_known_ = false;
  std::vector<std::size_t> active_set_;
  std::vector<double> qd_;
  Eigen::ArrayXd tmp_;
  KernelRowCache cache_;
  double c_pos_ = 0;
  double c_neg_ = 0;
  std::size_t active_size_ = 0;
  bool unshrink_ = false;
  std::vector<std::pair<std::size_t, std::size_t>> shrink_swaps_;  // do_shrinking's, for the cache
  std::vector<std::size_t> free_list_;                             // reconstruct_gradient's scratch
};

}  // namespace detail

/// Trains one binary C-SVC. `x`: one sample per row (already standardised); `y`: +1 / -1 per row.
/// Throws InvalidArgument on empty input, size mismatch, NaN/Inf, labels other than +-1, a missing
/// class, or non-positive C, gamma, epsilon, weights.
inline SmoResult train_csvc(const Eigen::Ref<const Eigen::MatrixXd>& x,
                            const Eigen::Ref<const Eigen::VectorXi>& y, const SmoOptions& options = {}) {
  if (x.rows() == 0 || x.cols() == 0)
    throw InvalidArgument("train_csvc: empty training set (" + std::to_string(x.rows()) + "x" +
                          std::to_string(x.cols()) + ")");
  if (y.size() != x.rows())
    throw InvalidArgument("train_csvc: " + std::to_string(x.rows()) + " samples but " +
                          std::to_string(y.size()) + " labels");
  if (!x.allFinite()) throw InvalidArgument("train_csvc: features contain NaN or Inf");
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(options.c) || !positive(options.gamma) || !positive(options.epsilon) ||
      !positive(options.positive_weight) || !positive(options.negative_weight))
    throw InvalidArgument("train_csvc: C, gamma, epsilon and class weights must be finite and > 0 (C=" +
                          std::to_string(options.c) + ", gamma=" + std::to_string(options.gamma) +
                          ", epsilon=" + std::to_string(options.epsilon) + ")");
  Eigen::Index n_pos = 0;
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    if (y(i) != 1 && y(i) != -1)
      throw InvalidArgument("train_csvc: label " + std::to_string(y(i)) + " at row " + std::to_string(i) +
                            " is not +1 or -1");
    if (y(i) == 1) ++n_pos;
  }
  if (n_pos == 0 || n_pos == y.size())
    throw InvalidArgument(std::string("train_csvc: all ") + std::to_string(y.size()) + " labels are " +
                          (n_pos == 0 ? "-1" : "+1") + "; both classes are needed");
  if ((options.kernel_table == nullptr) != (options.kernel_rows == nullptr))
    throw InvalidArgument("train_csvc: a kernel table needs its row indices and vice versa");
  if (options.kernel_table != nullptr) {
    if (options.kernel_table->gamma() != options.gamma)
      throw InvalidArgument(
          "train_csvc: kernel table of gamma=" + std::to_string(options.kernel_table->gamma()) +
          " for a problem of gamma=" + std::to_string(options.gamma));
    if (static_cast<Eigen::Index>(options.kernel_rows->size()) != x.rows())
      throw InvalidArgument("train_csvc: " + std::to_string(x.rows()) + " samples but " +
                            std::to_string(options.kernel_rows->size()) + " kernel-table rows");
    for (const Eigen::Index r : *options.kernel_rows)
      if (r < 0 || r >= options.kernel_table->rows())
        throw InvalidArgument("train_csvc: kernel-table row " + std::to_string(r) + " outside [0, " +
                              std::to_string(options.kernel_table->rows()) + ")");
  }
  detail::SmoSolver solver(x, y, options);
  return solver.solve();
}

}  // namespace imupose
