#include "train/model_training.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "imupose/core/error.hpp"
#include "imupose/core/standardizer.hpp"
#include "imupose/learn/joint_uncertainty_fit.hpp"

namespace imupose::train {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Eigen::MatrixXd take_rows(const Eigen::MatrixXd& m, const std::vector<Eigen::Index>& rows) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), m.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = m.row(rows[i]);
  return out;
}

std::string fmt_double(double v, int precision = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", precision, v);
  return buf;
}

std::string feature_label(const ModelMetadata& metadata, Eigen::Index c) {
  const auto k = static_cast<std::size_t>(c);
  return k < metadata.feature_names.size() ? "feature '" + metadata.feature_names[k] + "'"
                                           : "feature column " + std::to_string(c);
}

/// Degenerate inputs train "successfully" to γ ≈ 0 and a classifier below chance, so they are refused
/// before any fit: a feature that never changes carries no information (a dead sensor or a broken
/// column), and an activity whose frames all have the same features gives its GP nothing to regress on.
void reject_degenerate_features(const Eigen::MatrixXd& x, const std::vector<std::string>& names,
                                const std::vector<std::vector<Eigen::Index>>& rows_of,
                                const ModelMetadata& metadata) {
  for (Eigen::Index c = 0; c < x.cols(); ++c)
    if (x.col(c).maxCoeff() == x.col(c).minCoeff())
      throw InvalidArgument("training data: " + feature_label(metadata, c) + " has the same value " +
                            fmt_double(x(0, c), 6) + " in all " + std::to_string(x.rows()) +
                            " frames; a constant input carries no information (dead sensor or wrong "
                            "column?)");
  for (std::size_t a = 0; a < names.size(); ++a) {
    const auto& rows = rows_of[a];
    bool all_equal = true;
    for (std::size_t i = 1; i < rows.size() && all_equal; ++i) all_equal = x.row(rows[i]) == x.row(rows[0]);
    if (all_equal)
      throw InvalidArgument("training data: activity '" + names[a] + "': all " + std::to_string(rows.size()) +
                            " frames have identical features; its GP would have nothing to learn");
  }
}

}  // namespace

std::vector<Eigen::Index> even_subsample(Eigen::Index n, Eigen::Index keep) {
  std::vector<Eigen::Index> rows;
  if (keep <= 0 || keep >= n) {
    rows.resize(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) rows[static_cast<std::size_t>(i)] = i;
    return rows;
  }
  rows.reserve(static_cast<std::size_t>(keep));
  // Centre each pick in its stride so the first and last frames are treated alike.
  const double stride = static_cast<double>(n) / static_cast<double>(keep);
  for (Eigen::Index i = 0; i < keep; ++i)
    rows.push_back(
        std::min<Eigen::Index>(n - 1, static_cast<Eigen::Index>((static_cast<double>(i) + 0.5) * stride)));
  return rows;
}

TrainResult train_model(const TrainingFrames& frames, const ModelMetadata& metadata,
                        const TrainOptions& options, const ProgressFn& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::Index n = frames.x.rows();
  if (frames.y.rows() != n)
    throw InvalidArgument("training data: " + std::to_string(n) + " feature rows but " +
                          std::to_string(frames.y.rows()) + " target rows");
  if (n == 0) throw InvalidArgument("training data: no frames");
  if (frames.y.cols() < 1) throw InvalidArgument("training data: no target columns");
  Standardizer::check_inputs(frames.x, "training data", metadata.feature_names);
  if (!frames.y.allFinite()) throw InvalidArgument("training data: a joint angle is NaN or Inf");
  if (!frames.activity.empty() && static_cast<Eigen::Index>(frames.activity.size()) != n)
    throw InvalidArgument("training data: activity labels for " + std::to_string(frames.activity.size()) +
                          " frames, expected " + std::to_string(n));
  if (!frames.sequence.empty() && static_cast<Eigen::Index>(frames.sequence.size()) != n)
    throw InvalidArgument("training data: sequence labels for " + std::to_string(frames.sequence.size()) +
                          " frames, expected " + std::to_string(n));

  // Group rows by activity in first-appearance order (an empty label means one default activity).
  std::vector<std::string> names;
  std::map<std::string, std::size_t> index;
  std::vector<std::vector<Eigen::Index>> rows_of;
  std::vector<int> label(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    std::string a = frames.activity.empty() ? std::string() : frames.activity[static_cast<std::size_t>(i)];
    if (a.empty()) a = "default";
    auto it = index.find(a);
    if (it == index.end()) {
      it = index.emplace(a, names.size()).first;
      names.push_back(a);
      rows_of.emplace_back();
    }
    rows_of[it->second].push_back(i);
    label[static_cast<std::size_t>(i)] = static_cast<int>(it->second);
  }
  for (std::size_t a = 0; a < names.size(); ++a)
    if (rows_of[a].size() < 2)
      throw InvalidArgument("activity '" + names[a] + "' has " + std::to_string(rows_of[a].size()) +
                            " frame(s); a GP needs at least 2");
  reject_degenerate_features(frames.x, names, rows_of, metadata);

  TrainResult result;
  result.model.metadata = metadata;
  result.model.activities.resize(names.size());
  result.report.activities.resize(names.size());
  // Per activity, the sequence of every GP training row (as an index): the leave-one-take-out groups of
  // the per-joint uncertainty.
  std::vector<std::vector<int>> row_groups(names.size());
  std::map<std::string, int> sequence_index;
  for (const auto& sq : frames.sequence) sequence_index.emplace(sq, static_cast<int>(sequence_index.size()));

  // Activity GPs are independent: fit them in parallel, report in activity order. Threads beyond one
  // per activity go to each fit's dense kernels (the fitted θ does not depend on their number).
  unsigned threads =
      options.threads != 0 ? options.threads : std::max(1U, std::thread::hardware_concurrency());
  const unsigned fit_workers = std::min<unsigned>(threads, static_cast<unsigned>(names.size()));
  GpTrainOptions gp_options = options.gp;
  gp_options.threads = std::max(1U, threads / fit_workers);
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::exception_ptr failure;
  auto worker = [&]() {
    for (std::size_t a = next++; a < names.size(); a = next++) {
      try {
        const auto keep =
            even_subsample(static_cast<Eigen::Index>(rows_of[a].size()), options.max_frames_per_activity);
        std::vector<Eigen::Index> rows;
        rows.reserve(keep.size());
        for (auto k : keep) rows.push_back(rows_of[a][static_cast<std::size_t>(k)]);
        std::vector<int> groups;
        for (auto r : rows)
          groups.push_back(
              frames.sequence.empty() ? 0 : sequence_index.at(frames.sequence[static_cast<std::size_t>(r)]));
        const Eigen::MatrixXd xa = take_rows(frames.x, rows);
        const Eigen::MatrixXd ya = take_rows(frames.y, rows);
        GpTrainResult fit = train_gp(names[a], xa, ya, gp_options);
        ActivityReport rep;
        rep.activity = names[a];
        rep.frames_available = static_cast<Eigen::Index>(rows_of[a].size());
        rep.frames_used = static_cast<Eigen::Index>(rows.size());
        rep.input_mean = fit.model.input_standardizer.mean;
        rep.input_scale = fit.model.input_standardizer.scale;
        rep.fit = fit.report;
        std::lock_guard<std::mutex> lock(mutex);
        if (progress)
          progress("gp", names[a] + ": " + std::to_string(rep.frames_used) + " frames, " +
                             std::to_string(rep.fit.iterations) + " iterations, NLL " +
                             fmt_double(rep.fit.nll, 6) +
                             (rep.fit.converged ? "" : " (not converged: " + rep.fit.stop_reason + ")") +
                             ", " + fmt_double(rep.fit.seconds, 3) + " s");
        result.model.activities[a] = std::move(fit.model);
        result.report.activities[a] = std::move(rep);
        row_groups[a] = std::move(groups);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < fit_workers; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);

  if (options.joint_uncertainty) {
    const auto tu = std::chrono::steady_clock::now();
    if (progress)
      progress("uncertainty",
               "per-joint variance factors: signal scales and leave-one-sequence-out "
               "calibration of " +
                   std::to_string(names.size()) + " activity GPs");
    JointUncertaintyOptions uo;
    uo.threads = threads;  // one activity per worker, like the GP fits above
    result.model.uncertainty = fit_joint_uncertainty(result.model.activities, row_groups, uo);
    result.report.uncertainty_seconds = seconds_since(tu);
    result.report.low_confidence_sigma = result.model.uncertainty->low_confidence_sigma;
    if (progress)
      progress("uncertainty", "low-confidence threshold " +
                                  fmt_double(result.model.uncertainty->low_confidence_sigma) +
                                  " rad (RMS sigma, " +
                                  fmt_double(100.0 * result.model.uncertainty->low_confidence_quantile, 3) +
                                  "th percentile of the held-out training frames), " +
                                  fmt_double(result.report.uncertainty_seconds, 3) + " s");
  }

  if (options.train_classifier && names.size() >= 2) {
    // The classifier's frames: every activity capped at max_svm_frames_per_activity, in input order.
    std::vector<Eigen::Index> svm_rows;
    for (std::size_t a = 0; a < names.size(); ++a)
      for (auto k :
           even_subsample(static_cast<Eigen::Index>(rows_of[a].size()), options.max_svm_frames_per_activity))
        svm_rows.push_back(rows_of[a][static_cast<std::size_t>(k)]);
    std::sort(svm_rows.begin(), svm_rows.end());
    const auto ns = static_cast<Eigen::Index>(svm_rows.size());
    if (progress)
      progress("svm", "training the activity classifier on " + std::to_string(ns) + " of " +
                          std::to_string(n) + " frames");
    Eigen::VectorXi labels(ns);
    std::vector<std::string> svm_sequence(svm_rows.size());
    for (Eigen::Index i = 0; i < ns; ++i) {
      const auto row = static_cast<std::size_t>(svm_rows[static_cast<std::size_t>(i)]);
      labels(i) = label[row];
      svm_sequence[static_cast<std::size_t>(i)] = frames.sequence[row];
    }
    std::vector<std::string> groups;
    bool have_groups = false;
    for (const auto& s : svm_sequence) have_groups = have_groups || !s.empty();
    // Grouped folds (whole sequences held out) are the honest estimate for time-correlated frames, but
    // only possible when every activity has at least two sequences; otherwise a fold would lack a class.
    if (have_groups) {
      std::vector<std::set<std::string>> groups_of(names.size());
      for (Eigen::Index i = 0; i < ns; ++i)
        groups_of[static_cast<std::size_t>(labels(i))].insert(svm_sequence[static_cast<std::size_t>(i)]);
      std::size_t fewest = groups_of.front().size();
      for (const auto& g : groups_of) fewest = std::min(fewest, g.size());
      if (fewest >= 2) {
        groups = svm_sequence;
      } else if (progress) {
        progress("svm",
                 "an activity has a single sequence: cross-validation folds are stratified by frame, "
                 "not grouped by sequence (optimistic for time-correlated frames)");
      }
    }
    SvmTrainOptions svm = options.svm;
    if (progress && !svm.progress) {
      svm.progress = [&progress](const CvProgress& p) {
        progress("svm-cv", std::to_string(p.done) + "/" + std::to_string(p.total) + " best " +
                               fmt_double(100.0 * p.best_accuracy, 4) + "%");
      };
    }
    SvmTrainResult trained = train_svm(take_rows(frames.x, svm_rows), labels, names, svm, groups);
    result.model.classifier = std::move(trained.model);
    result.report.classifier = std::move(trained.report);
  }
  result.model.validate();
  result.report.seconds = seconds_since(t0);
  return result;
}

nlohmann::json report_to_json(const TrainReport& report) {
  using nlohmann::json;
  json j;
  j["seconds"] = report.seconds;
  j["uncertainty"] = {{"seconds", report.uncertainty_seconds},
                      {"low_confidence_sigma", report.low_confidence_sigma}};
  j["activities"] = json::array();
  for (const auto& a : report.activities) {
    const auto& p = a.fit.params;
    json betas = json::array();
    for (Eigen::Index k = 0; k < p.log_beta.size(); ++k) betas.push_back(std::exp(p.log_beta(k)));
    json ja{
        {"activity", a.activity},
        {"frames_available", a.frames_available},
        {"frames_used", a.frames_used},
        {"theta_standardised",
         {{"kernel", kernel_kind_name(p.kind)}, {"alpha", p.alpha()}, {"beta", betas}, {"gamma", p.gamma()}}},
        {"input_mean", std::vector<double>(a.input_mean.data(), a.input_mean.data() + a.input_mean.size())},
        {"input_scale",
         std::vector<double>(a.input_scale.data(), a.input_scale.data() + a.input_scale.size())},
        {"nll", a.fit.nll},
        {"initial_nll", a.fit.initial_nll},
        {"gradient_norm", a.fit.gradient_norm},
        {"iterations", a.fit.iterations},
        {"optimizer", a.fit.optimizer},
        {"evaluations", a.fit.evaluations},
        {"gradient_evaluations", a.fit.gradient_evaluations},
        {"restarts", a.fit.restarts},
        {"converged", a.fit.converged},
        {"stop_reason", a.fit.stop_reason},
        {"jitter", a.fit.jitter},
        {"gamma_lower_bound", a.fit.gamma_lower_bound},
        {"seconds", a.fit.seconds}};
    j["activities"].push_back(ja);
  }
  if (report.classifier) {
    const auto& c = *report.classifier;
    json grid = json::array();
    for (const auto& g : c.grid)
      grid.push_back({{"C", g.c},
                      {"gamma", g.gamma},
                      {"cv_accuracy", g.accuracy},
                      {"smo_iterations", g.iterations},
                      {"hit_iteration_limit", g.hit_iteration_limit}});
    j["classifier"] = {{"grid", grid},
                       {"chosen_C", c.chosen_c},
                       {"chosen_gamma", c.chosen_gamma},
                       {"cv_accuracy", std::isfinite(c.cv_accuracy) ? json(c.cv_accuracy) : json(nullptr)},
                       {"folds", c.folds},
                       {"grouped_folds", c.grouped_folds},
                       {"cv_frames", c.cv_frames},
                       {"frames_per_class", c.frames_per_class},
                       {"support_vectors_per_class", c.support_vectors_per_class},
                       {"support_vectors_union", c.support_vectors_union},
                       {"hit_iteration_limit", c.hit_iteration_limit},
                       {"cv_seconds", c.cv_seconds},
                       {"train_seconds", c.train_seconds},
                       {"total_seconds", c.total_seconds},
                       {"warnings", c.warnings}};
  } else {
    j["classifier"] = nullptr;
  }
  return j;
}

std::string summary_table(const TrainReport& report) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "%-24s %7s %9s %9s %9s %12s %6s %5s %8s\n", "activity", "frames", "alpha",
                "beta", "gamma", "NLL", "iters", "conv", "seconds");
  out << line;
  for (const auto& a : report.activities) {
    const auto& p = a.fit.params;
    const std::string beta = p.kind == KernelKind::kArd ? "ard" : fmt_double(p.beta(0), 4);
    std::snprintf(line, sizeof line, "%-24s %7lld %9.4g %9s %9.4g %12.6g %6d %5s %8.3f\n", a.activity.c_str(),
                  static_cast<long long>(a.frames_used), p.alpha(), beta.c_str(), p.gamma(), a.fit.nll,
                  a.fit.iterations, a.fit.converged ? "yes" : "NO", a.fit.seconds);
    out << line;
  }
  if (report.classifier) {
    const auto& c = *report.classifier;
    std::snprintf(
        line, sizeof line,
        "classifier: one-vs-all SVM, C=%.4g gamma=%.4g, CV accuracy %.2f%% (%d folds%s), %lld support "
        "vectors, %.2f s\n",
        c.chosen_c, c.chosen_gamma, 100.0 * (std::isfinite(c.cv_accuracy) ? c.cv_accuracy : 0.0), c.folds,
        c.grouped_folds ? ", grouped by sequence" : "", static_cast<long long>(c.support_vectors_union),
        c.total_seconds);
    out << line;
  } else {
    out << "classifier: none (one activity)\n";
  }
  if (report.low_confidence_sigma > 0) {
    std::snprintf(line, sizeof line,
                  "per-joint uncertainty: low-confidence threshold %.4g rad (RMS sigma), %.2f s\n",
                  report.low_confidence_sigma, report.uncertainty_seconds);
    out << line;
  }
  std::snprintf(line, sizeof line, "total %.2f s\n", report.seconds);
  out << line;
  return out.str();
}

}  // namespace imupose::train
