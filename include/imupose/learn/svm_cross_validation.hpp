// (C, gamma) selection by k-fold cross-validation over a log grid, and the one-call SVM training API.
//
// train_svm() standardises the features (the same per-feature z-score as the GP inputs, Standardizer),
// runs k-fold cross-validation of the one-vs-all classifier for every (C, gamma) of the grid in parallel
// (std::thread, one task per grid point and fold, results in per-task slots so the outcome does not
// depend on the thread count), picks the pair with the highest held-out frame accuracy (ties: smaller
// C, then smaller gamma: the simpler model), trains the final model on all frames and, when asked,
// fits the Platt sigmoids on the held-out decision values of the chosen pair (no extra training).
//
// Folds are deterministic. Without groups they are stratified and time-blocked: the frames of each
// class, in input order, are cut into k contiguous blocks, so neighbouring (strongly correlated) frames
// rarely sit on both sides of a split. With groups (e.g. the CSV's `sequence` column) whole groups are
// assigned to folds (largest first, to the fold with the fewest frames), which is the honest estimate
// for a classifier that will meet new sequences: frames of one sequence are correlated.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "imupose/core/error.hpp"
#include "imupose/core/standardizer.hpp"
#include "imupose/learn/detail/parallel_for.hpp"
#include "imupose/learn/detail/rbf_kernel_table.hpp"
#include "imupose/learn/svm_training.hpp"

namespace imupose {

/// `points` values spaced evenly in log10 from lo to hi (inclusive); points == 1 gives {lo}.
inline std::vector<double> log_grid(double lo, double hi, int points) {
  if (!(lo > 0 && hi >= lo && points >= 1 && std::isfinite(hi)))
    throw InvalidArgument("log_grid: need 0 < lo <= hi and points >= 1");
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i)
    v.push_back(points == 1
                    ? lo
                    : std::pow(10.0, std::log10(lo) + (std::log10(hi) - std::log10(lo)) * i / (points - 1)));
  return v;
}

struct CvProgress {
  std::size_t done = 0;      ///< finished (grid point, fold) tasks
  std::size_t total = 0;     ///< all tasks
  double best_accuracy = 0;  ///< best complete grid point so far (0 until one is complete)
};

struct SvmTrainOptions {
  bool standardize = true;  ///< z-score the features (stored in the model)
  std::vector<double> c_grid = log_grid(0.1, 1000, 5);
  std::vector<double> gamma_grid = log_grid(0.01, 1, 5);  ///< in the standardised space
  int folds = 5;
  /// Cross-validation runs on at most this many frames (an even stride over the input, so every class
  /// and sequence keeps its share); 0 = all. The final model always uses every frame.
  std::size_t cv_max_frames = 3000;
  double epsilon = 1e-3;
  std::size_t cache_bytes = 200U << 20U;  ///< total over all threads
  /// Cross-validation computes the kernel matrix of its frames once per gamma and shares it across
  /// folds, C values and classes (rbf_kernel_table.hpp; bit-identical results) when it takes at most
  /// this many bytes (cv frames^2 doubles: 3000 frames = 72 MB); larger, or 0: every SMO run computes
  /// its kernel rows itself. One table exists at a time.
  std::size_t cv_kernel_table_bytes = 256U << 20U;
  bool shrinking = true;
  std::int64_t max_iterations = 0;  ///< per binary problem; 0: libsvm default
  unsigned threads = 0;             ///< 0: hardware concurrency
  bool probability = false;         ///< fit Platt sigmoids (needs cross-validation)
  /// Called after every finished CV task, from worker threads but serialised by a mutex.
  std::function<void(const CvProgress&)> progress;
};

struct SvmGridPoint {
  double c = 0;
  double gamma = 0;
  double accuracy = 0;  ///< held-out frame accuracy over all folds
  std::int64_t iterations = 0;
  int hit_iteration_limit = 0;  ///< binary problems (over all folds) stopped by the iteration limit
};

struct SvmTrainReport {
  std::vector<SvmGridPoint> grid;  ///< empty when a single (C, gamma) was given and no probability
  double chosen_c = 0;
  double chosen_gamma = 0;
  double cv_accuracy = std::numeric_limits<double>::quiet_NaN();
  int folds = 0;
  bool grouped_folds = false;
  Eigen::Index cv_frames = 0;
  std::vector<Eigen::Index> frames_per_class;
  std::vector<Eigen::Index> support_vectors_per_class;
  Eigen::Index support_vectors_union = 0;
  std::vector<std::int64_t> iterations_per_class;
  int hit_iteration_limit = 0;      ///< final machines stopped by the iteration limit
  std::vector<PlattSigmoid> platt;  ///< per class when probability was requested
  double cv_seconds = 0;
  double train_seconds = 0;
  double total_seconds = 0;
  std::vector<std::string> warnings;
};

struct SvmTrainResult {
  SvmModel model;
  SvmTrainReport report;
};

/// Fold index per frame (see the header comment). `groups` empty: stratified contiguous blocks per
/// class. Returns the number of folds actually used (fewer groups than folds reduce it).
inline int assign_folds(const Eigen::Ref<const Eigen::VectorXi>& label, int n_classes,
                        const std::vector<std::string>& groups, int folds, Eigen::VectorXi& fold_of) {
  const Eigen::Index l = label.size();
  fold_of.resize(l);
  if (!groups.empty()) {
    std::map<std::string, std::size_t> index;
    std::vector<std::pair<Eigen::Index, std::size_t>> sizes;  // (frames, group id in first-appearance order)
    std::vector<std::size_t> gid(static_cast<std::size_t>(l));
    for (Eigen::Index i = 0; i < l; ++i) {
      auto it = index.emplace(groups[static_cast<std::size_t>(i)], index.size()).first;
      if (it->second == sizes.size()) sizes.emplace_back(0, it->second);
      ++sizes[it->second].first;
      gid[static_cast<std::size_t>(i)] = it->second;
    }
    const int k = std::min<int>(folds, static_cast<int>(sizes.size()));
    if (k >= 2) {
      std::stable_sort(sizes.begin(), sizes.end(),
                       [](const auto& a, const auto& b) { return a.first > b.first; });
      std::vector<Eigen::Index> load(static_cast<std::size_t>(k), 0);
      std::vector<int> fold_of_group(sizes.size(), 0);
      for (const auto& [frames, g] : sizes) {
        const auto f = static_cast<std::size_t>(std::min_element(load.begin(), load.end()) - load.begin());
        fold_of_group[g] = static_cast<int>(f);
        load[f] += frames;
      }
      for (Eigen::Index i = 0; i < l; ++i) fold_of(i) = fold_of_group[gid[static_cast<std::size_t>(i)]];
      return k;
    }
  }
  std::vector<Eigen::Index> count(static_cast<std::size_t>(n_classes), 0);
  std::vector<Eigen::Index> seen(static_cast<std::size_t>(n_classes), 0);
  for (Eigen::Index i = 0; i < l; ++i) ++count[static_cast<std::size_t>(label(i))];
  for (Eigen::Index i = 0; i < l; ++i) {
    const auto c = static_cast<std::size_t>(label(i));
    fold_of(i) = static_cast<int>(seen[c]++ * folds / count[c]);
  }
  return folds;
}

namespace detail {

/// Held-out decision values of every grid point: dec[g] is cv_frames x N.
struct CvOutcome {
  std::vector<Eigen::MatrixXd> decision;
  std::vector<SvmGridPoint> grid;
};

/// True when a kernel table of `rows` samples fits SvmTrainOptions::cv_kernel_table_bytes.
inline bool kernel_table_fits(Eigen::Index rows, const SvmTrainOptions& opt) {
  return opt.cv_kernel_table_bytes > 0 &&
         RbfKernelTable::bytes_for(static_cast<std::size_t>(rows)) <= opt.cv_kernel_table_bytes;
}

/// `table_memory`: where each gamma's kernel table is written (see RbfKernelTable), if large enough.
inline CvOutcome run_cross_validation(const Eigen::MatrixXd& z, const Eigen::VectorXi& label,
                                      const std::vector<std::string>& class_names,
                                      const Eigen::VectorXi& fold_of, int folds,
                                      const std::vector<std::pair<double, double>>& pairs,
                                      const SvmTrainOptions& opt, HugePageBuffer* table_memory = nullptr) {
  const Eigen::Index l = z.rows();
  const Eigen::Index n = static_cast<Eigen::Index>(class_names.size());
  const std::size_t tasks = pairs.size() * static_cast<std::size_t>(folds);
  const unsigned threads = std::min<unsigned>(resolve_threads(opt.threads), static_cast<unsigned>(tasks));
  CvOutcome out;
  out.decision.assign(pairs.size(), Eigen::MatrixXd::Zero(l, n));
  std::vector<std::int64_t> iterations(tasks, 0);
  std::vector<int> limits(tasks, 0);
  std::vector<int> folds_done(pairs.size(), 0);
  std::mutex mutex;
  CvProgress progress;
  progress.total = tasks;
  auto accuracy_of = [&](std::size_t g) {
    Eigen::Index correct = 0;
    for (Eigen::Index i = 0; i < l; ++i)
      if (SvmModel::argmax(out.decision[g].row(i).transpose()) == label(i)) ++correct;
    return static_cast<double>(correct) / static_cast<double>(l);
  };
  auto run_task = [&](std::size_t task, const RbfKernelTable* table) {
    const std::size_t g = task / static_cast<std::size_t>(folds);
    const int f = static_cast<int>(task % static_cast<std::size_t>(folds));
    std::vector<Eigen::Index> train_rows;
    std::vector<Eigen::Index> test_rows;
    for (Eigen::Index i = 0; i < l; ++i) (fold_of(i) == f ? test_rows : train_rows).push_back(i);
    if (!test_rows.empty() && !train_rows.empty()) {
      Eigen::MatrixXd zt(static_cast<Eigen::Index>(train_rows.size()), z.cols());
      Eigen::VectorXi lt(static_cast<Eigen::Index>(train_rows.size()));
      for (std::size_t r = 0; r < train_rows.size(); ++r) {
        zt.row(static_cast<Eigen::Index>(r)) = z.row(train_rows[r]);
        lt(static_cast<Eigen::Index>(r)) = label(train_rows[r]);
      }
      OneVsAllOptions o;
      o.c = pairs[g].first;
      o.gamma = pairs[g].second;
      o.epsilon = opt.epsilon;
      o.cache_bytes = opt.cache_bytes / threads;
      o.shrinking = opt.shrinking;
      o.max_iterations = opt.max_iterations;
      o.threads = 1;
      o.kernel_table = table;
      o.kernel_rows = table != nullptr ? &train_rows : nullptr;
      OneVsAllReport rep;
      const SvmModel m = train_one_vs_all(zt, lt, class_names, o, &rep);
      SvmWorkspace ws = m.workspace();
      for (const Eigen::Index i : test_rows) {
        m.decision_values(z.row(i).transpose(), ws, ws.decision);
        out.decision[g].row(i) = ws.decision.transpose();  // rows of one fold: disjoint slots per task
      }
      for (const auto& r : rep.machines) iterations[task] += r.iterations;
      limits[task] = rep.hit_iteration_limit;
    }
    std::lock_guard<std::mutex> lock(mutex);
    ++progress.done;
    if (++folds_done[g] == folds) progress.best_accuracy = std::max(progress.best_accuracy, accuracy_of(g));
    if (opt.progress) opt.progress(progress);
  };
  auto run_batch = [&](const std::vector<std::size_t>& batch, const RbfKernelTable* table) {
    parallel_for(batch.size(), threads, [&](std::size_t t) { run_task(batch[t], table); });
  };
  // One gamma at a time: its kernel table (when it fits the budget) serves every C, fold and class of
  // that gamma. Within a gamma the largest C goes first: those problems take the most SMO iterations,
  // and starting them first balances the threads at the end of the batch.
  std::vector<double> gammas;
  for (const auto& p : pairs)
    if (std::find(gammas.begin(), gammas.end(), p.second) == gammas.end()) gammas.push_back(p.second);
  const bool use_table = kernel_table_fits(l, opt);
  for (const double gamma : gammas) {
    std::vector<std::size_t> batch;
    for (std::size_t g = 0; g < pairs.size(); ++g)
      if (pairs[g].second == gamma)
        for (int f = 0; f < folds; ++f)
          batch.push_back(g * static_cast<std::size_t>(folds) + static_cast<std::size_t>(f));
    std::stable_sort(batch.begin(), batch.end(), [&](std::size_t a, std::size_t b) {
      return pairs[a / static_cast<std::size_t>(folds)].first >
             pairs[b / static_cast<std::size_t>(folds)].first;
    });
    std::unique_ptr<const RbfKernelTable> table;
    if (use_table) table = std::make_unique<const RbfKernelTable>(z, gamma, threads, table_memory);
    run_batch(batch, table.get());
  }
  for (std::size_t g = 0; g < pairs.size(); ++g) {
    SvmGridPoint p;
    p.c = pairs[g].first;
    p.gamma = pairs[g].second;
    p.accuracy = accuracy_of(g);
    for (int f = 0; f < folds; ++f) {
      p.iterations += iterations[g * static_cast<std::size_t>(folds) + static_cast<std::size_t>(f)];
      p.hit_iteration_limit += limits[g * static_cast<std::size_t>(folds) + static_cast<std::size_t>(f)];
    }
    out.grid.push_back(p);
  }
  return out;
}

}  // namespace detail

/// Trains the activity classifier. `x`: one raw feature row per frame; `label`: class index in
/// [0, class_names.size()) per frame; `groups`: optional group (sequence) id per frame for grouped folds.
/// Throws InvalidArgument for: fewer than 2 classes, a class without frames, NaN/Inf features,
/// mismatched lengths, out-of-range labels, bad grids or folds.
inline SvmTrainResult train_svm(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                const Eigen::Ref<const Eigen::VectorXi>& label,
                                const std::vector<std::string>& class_names, const SvmTrainOptions& opt = {},
                                const std::vector<std::string>& groups = {}) {
  using SteadyClock = std::chrono::steady_clock;
  const auto t0 = SteadyClock::now();
  const Eigen::Index l = x.rows();
  const Eigen::Index n = static_cast<Eigen::Index>(class_names.size());
  if (n < 2)
    throw InvalidArgument("train_svm: " + std::to_string(n) + " class" +
                          (n == 1 ? " ('" + class_names[0] + "')" : "s") +
                          "; the activity classifier needs at least 2");
  if (label.size() != l)
    throw InvalidArgument("train_svm: features have " + std::to_string(l) + " rows but labels " +
                          std::to_string(label.size()) + " entries");
  if (!groups.empty() && static_cast<Eigen::Index>(groups.size()) != l)
    throw InvalidArgument("train_svm: features have " + std::to_string(l) + " rows but groups " +
                          std::to_string(groups.size()) + " entries");
  if (x.cols() < 1) throw InvalidArgument("train_svm: no feature columns");
  for (Eigen::Index i = 0; i < l; ++i)
    for (Eigen::Index k = 0; k < x.cols(); ++k)
      if (!std::isfinite(x(i, k)))
        throw InvalidArgument("train_svm: feature " + std::to_string(k) + " of row " + std::to_string(i) +
                              " is not finite");
  SvmTrainReport rep;
  rep.frames_per_class.assign(static_cast<std::size_t>(n), 0);
  for (Eigen::Index i = 0; i < l; ++i) {
    if (label(i) < 0 || label(i) >= n)
      throw InvalidArgument("train_svm: label " + std::to_string(label(i)) + " of row " + std::to_string(i) +
                            " outside [0, " + std::to_string(n) + ")");
    ++rep.frames_per_class[static_cast<std::size_t>(label(i))];
  }
  for (Eigen::Index k = 0; k < n; ++k)
    if (rep.frames_per_class[static_cast<std::size_t>(k)] == 0)
      throw InvalidArgument("train_svm: class '" + class_names[static_cast<std::size_t>(k)] + "' (index " +
                            std::to_string(k) + ") has no frames");
  {
    std::set<std::string> seen;
    for (const auto& name : class_names)
      if (name.empty() || !seen.insert(name).second)
        throw InvalidArgument("train_svm: class names must be non-empty and unique ('" + name + "')");
  }
  if (opt.c_grid.empty() || opt.gamma_grid.empty()) throw InvalidArgument("train_svm: empty C or gamma grid");
  for (double v : opt.c_grid)
    if (!(std::isfinite(v) && v > 0))
      throw InvalidArgument("train_svm: C grid values must be finite and > 0");
  for (double v : opt.gamma_grid)
    if (!(std::isfinite(v) && v > 0))
      throw InvalidArgument("train_svm: gamma grid values must be finite and > 0");

  const Standardizer stdz = Standardizer::fit(x, opt.standardize);
  const Eigen::MatrixXd z = stdz.apply(x);
  std::vector<std::pair<double, double>> pairs;
  for (double c : opt.c_grid)
    for (double g : opt.gamma_grid) pairs.emplace_back(c, g);
  const bool need_cv = pairs.size() > 1 || opt.probability;
  rep.chosen_c = pairs[0].first;
  rep.chosen_gamma = pairs[0].second;
  Eigen::MatrixXd best_decision;
  Eigen::VectorXi cv_label;
  // The cross-validation's kernel tables, one per gamma and one after another, share one block on
  // huge pages: its pages are faulted in and zeroed once, not once per table, and the SMO runs' row
  // reads (2 s of CPU for a person's classifier) miss the TLB less.
  detail::HugePageBuffer table_memory;
  if (need_cv) {
    if (opt.folds < 2)
      throw InvalidArgument("train_svm: cross-validation needs folds >= 2, got " + std::to_string(opt.folds));
    // Even stride subsample for CV (keeps each class's and sequence's share and its time order).
    std::vector<Eigen::Index> rows;
    const std::size_t cap = opt.cv_max_frames == 0 ? static_cast<std::size_t>(l) : opt.cv_max_frames;
    if (static_cast<std::size_t>(l) <= cap) {
      rows.resize(static_cast<std::size_t>(l));
      std::iota(rows.begin(), rows.end(), Eigen::Index{0});
    } else {
      for (std::size_t i = 0; i < cap; ++i)
        rows.push_back(static_cast<Eigen::Index>(i * static_cast<std::size_t>(l) / cap));
    }
    const Eigen::Index m = static_cast<Eigen::Index>(rows.size());
    if (detail::kernel_table_fits(m, opt))
      table_memory = detail::HugePageBuffer(detail::RbfKernelTable::entries(m));
    Eigen::MatrixXd zc(m, z.cols());
    cv_label.resize(m);
    std::vector<std::string> cv_groups;
    for (Eigen::Index r = 0; r < m; ++r) {
      zc.row(r) = z.row(rows[static_cast<std::size_t>(r)]);
      cv_label(r) = label(rows[static_cast<std::size_t>(r)]);
      if (!groups.empty())
        cv_groups.push_back(groups[static_cast<std::size_t>(rows[static_cast<std::size_t>(r)])]);
    }
    Eigen::VectorXi fold_of;
    rep.folds = assign_folds(cv_label, static_cast<int>(n), cv_groups, opt.folds, fold_of);
    rep.grouped_folds = !groups.empty() && rep.folds >= 2 &&
                        std::set<std::string>(cv_groups.begin(), cv_groups.end()).size() >= 2;
    if (!groups.empty() && !rep.grouped_folds)
      rep.warnings.push_back("fewer than 2 groups: stratified folds used instead of grouped folds");
    if (!groups.empty() && rep.folds < opt.folds)
      rep.warnings.push_back("only " + std::to_string(rep.folds) + " groups: " + std::to_string(rep.folds) +
                             " folds used");
    rep.cv_frames = m;
    const auto cv_start = SteadyClock::now();
    detail::CvOutcome cv = detail::run_cross_validation(zc, cv_label, class_names, fold_of, rep.folds, pairs,
                                                        opt, &table_memory);
    rep.cv_seconds = std::chrono::duration<double>(SteadyClock::now() - cv_start).count();
    std::size_t best = 0;
    for (std::size_t g = 1; g < cv.grid.size(); ++g) {
      const auto& a = cv.grid[g];
      const auto& b = cv.grid[best];
      if (a.accuracy > b.accuracy ||
          (a.accuracy == b.accuracy && (a.c < b.c || (a.c == b.c && a.gamma < b.gamma))))
        best = g;
    }
    rep.grid = cv.grid;
    rep.chosen_c = cv.grid[best].c;
    rep.chosen_gamma = cv.grid[best].gamma;
    rep.cv_accuracy = cv.grid[best].accuracy;
    best_decision = std::move(cv.decision[best]);
    int limited = 0;
    for (const auto& p : cv.grid) limited += p.hit_iteration_limit;
    if (limited > 0)
      rep.warnings.push_back(std::to_string(limited) + " cross-validation problems hit the iteration limit");
  }

  const auto train_start = SteadyClock::now();
  OneVsAllOptions o;
  o.c = rep.chosen_c;
  o.gamma = rep.chosen_gamma;
  o.epsilon = opt.epsilon;
  o.cache_bytes = opt.cache_bytes;
  o.shrinking = opt.shrinking;
  o.max_iterations = opt.max_iterations;
  o.threads = opt.threads;
  // The final machines share one kernel table too when it fits the budget (bit-identical, see
  // rbf_kernel_table.hpp): every class problem reads the same K.
  std::unique_ptr<const detail::RbfKernelTable> table;
  std::vector<Eigen::Index> table_rows;
  if (detail::kernel_table_fits(l, opt)) {
    // Into the cross-validation's block when it is large enough (no frames beyond the CV's). A larger
    // table is written once and read for a fraction of a second: on this project's 2-core VM, fresh
    // huge pages cost more to fault in (the kernel's zeroing of them was 7 % of posetrain's CPU time)
    // than their TLB savings return (4800 frames: 0.45-0.58 s on huge pages, 0.32-0.40 s on 4 KB
    // ones, docs/training.md).
    if (!detail::RbfKernelTable::holds(&table_memory, l)) {
      table_memory = detail::HugePageBuffer();  // the CV block goes first: one block at a time
      table_memory = detail::HugePageBuffer(detail::RbfKernelTable::entries(l),
                                            detail::HugePageBuffer::Pages::kOrdinary);
    }
    table = std::make_unique<const detail::RbfKernelTable>(z, o.gamma, detail::resolve_threads(opt.threads),
                                                           &table_memory);
    table_rows.resize(static_cast<std::size_t>(l));
    std::iota(table_rows.begin(), table_rows.end(), Eigen::Index{0});
    o.kernel_table = table.get();
    o.kernel_rows = &table_rows;
  }
  OneVsAllReport ova;
  SvmTrainResult result;
  result.model = train_one_vs_all(z, label, class_names, o, &ova);
  result.model.standardizer = stdz;
  rep.train_seconds = std::chrono::duration<double>(SteadyClock::now() - train_start).count();
  rep.support_vectors_union = ova.union_support_vectors;
  for (const auto& r : ova.machines) {
    rep.support_vectors_per_class.push_back(r.support_vectors);
    rep.iterations_per_class.push_back(r.iterations);
  }
  rep.hit_iteration_limit = ova.hit_iteration_limit;
  if (rep.hit_iteration_limit > 0)
    rep.warnings.push_back(
        std::to_string(rep.hit_iteration_limit) +
        " final one-vs-all problems hit the iteration limit (solution not epsilon-optimal)");
  if (opt.probability) {
    result.model.platt_a.resize(n);
    result.model.platt_b.resize(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      Eigen::VectorXi y(cv_label.size());
      for (Eigen::Index i = 0; i < y.size(); ++i) y(i) = cv_label(i) == k ? 1 : -1;
      const PlattSigmoid s = fit_platt(best_decision.col(k), y);
      result.model.platt_a(k) = s.a;
      result.model.platt_b(k) = s.b;
      rep.platt.push_back(s);
      if (!s.converged)
        rep.warnings.push_back("Platt fit for class '" + class_names[static_cast<std::size_t>(k)] +
                               "' did not converge");
    }
  }
  result.model.validate();
  rep.total_seconds = std::chrono::duration<double>(SteadyClock::now() - t0).count();
  result.report = std::move(rep);
  return result;
}

/// Convenience overload: one activity name per frame; class names in order of first appearance.
inline SvmTrainResult train_svm(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                const std::vector<std::string>& activity, const SvmTrainOptions& opt = {},
                                const std::vector<std::string>& groups = {}) {
  if (static_cast<Eigen::Index>(activity.size()) != x.rows())
    throw InvalidArgument("train_svm: features have " + std::to_string(x.rows()) + " rows but activities " +
                          std::to_string(activity.size()) + " entries");
  std::vector<std::string> names;
  std::map<std::string, int> index;
  Eigen::VectorXi label(x.rows());
  for (std::size_t i = 0; i < activity.size(); ++i) {
    auto it = index.emplace(activity[i], static_cast<int>(names.size())).first;
    if (it->second == static_cast<int>(names.size())) names.push_back(activity[i]);
    label(static_cast<Eigen::Index>(i)) = it->second;
  }
  return train_svm(x, label, names, opt, groups);
}

}  // namespace imupose
