#include "eval/person_trainer.hpp"

#include <imupose/detail/parallel_for.hpp>
#include <imupose/error.hpp>
#include <imupose/gp_regression.hpp>
#include <imupose/virtual_sensor.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <sstream>

#include "eval/eval_data.hpp"
#include "io/manifest.hpp"
#include "io/training_data.hpp"

namespace imupose::eval {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

// Rows of the sequences of one activity, stacked, then at most `cap` evenly spaced rows kept.
void stack_rows(const io::TrainingSet& set, const std::vector<int>& seqs, int cap, Eigen::MatrixXd& x,
                Eigen::MatrixXd& y, std::vector<std::string>* groups) {
  Eigen::Index total = 0;
  for (int s : seqs) total += set.sequences[static_cast<std::size_t>(s)].x.rows();
  const auto keep = even_subsample(total, cap);
  const auto& first = set.sequences[static_cast<std::size_t>(seqs.front())];
  x.resize(static_cast<Eigen::Index>(keep.size()), first.x.cols());
  y.resize(static_cast<Eigen::Index>(keep.size()), first.y.cols());
  std::size_t si = 0;
  Eigen::Index base = 0;
  for (std::size_t k = 0; k < keep.size(); ++k) {
    while (keep[k] >= base + set.sequences[static_cast<std::size_t>(seqs[si])].x.rows()) {
      base += set.sequences[static_cast<std::size_t>(seqs[si])].x.rows();
      ++si;
    }
    const auto& s = set.sequences[static_cast<std::size_t>(seqs[si])];
    x.row(static_cast<Eigen::Index>(k)) = s.x.row(keep[k] - base);
    y.row(static_cast<Eigen::Index>(k)) = s.y.row(keep[k] - base);
    if (groups != nullptr) groups->push_back(s.actor + "/" + s.sequence);
  }
}

std::string fmt3(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}
}  // namespace

PersonTrainResult train_person_model(const std::string& manifest_path, const PersonTrainOptions& o,
                                     const TrainProgressFn& progress) {
  const auto t0 = Clock::now();
  auto report = [&](const std::string& stage, const std::string& item, int done, int total) {
    if (progress) progress(TrainProgress{stage, item, done, total});
  };
  io::ManifestOptions mo;
  mo.data_root = o.data_root;
  const io::Manifest manifest = io::load_manifest(manifest_path, mo);
  std::vector<io::ManifestEntry> entries;
  for (const auto& e : manifest.entries) {
    if (!o.actor.empty() && e.actor != o.actor) continue;
    if (!o.activities.empty() && !contains(o.activities, e.activity)) continue;
    if (contains(o.exclude_sequences, e.sequence)) continue;
    entries.push_back(e);
  }
  if (entries.empty()) {
    std::string acts;
    for (const auto& a : o.activities) acts += (acts.empty() ? "" : ", ") + a;
    throw InvalidArgument("manifest '" + manifest_path + "': no entry for actor '" + o.actor + "'" +
                          (acts.empty() ? "" : " and activities [" + acts + "]") +
                          " (actors in the manifest: " +
                          [&] {
                            std::string s;
                            for (const auto& a : manifest.actors()) s += (s.empty() ? "" : ", ") + a;
                            return s;
                          }() +
                          ")");
  }
  io::SynthesisOptions so;
  so.representation = o.representation;
  so.noise = o.noise;
  so.seed = o.seed;
  so.rate_hz = o.rate_hz;
  if (!o.sites.empty()) {
    so.layout.clear();
    for (const auto& s : o.sites) so.layout.push_back(parse_site(s));
  }
  const io::TrainingSet set = io::build_training_set(
      entries, so,
      [&](int done, int total, const io::ManifestEntry& e) { report("load", e.sequence, done, total); });
  PersonTrainResult result;
  result.load_seconds = since(t0);

  // Activities in the order of the request (or of first appearance).
  std::vector<std::string> acts = o.activities;
  if (acts.empty()) {
    for (const auto& s : set.sequences)
      if (!contains(acts, s.activity)) acts.push_back(s.activity);
  }
  std::vector<std::vector<int>> seqs(acts.size());
  for (std::size_t i = 0; i < set.sequences.size(); ++i) {
    const auto it = std::find(acts.begin(), acts.end(), set.sequences[i].activity);
    if (it != acts.end()) seqs[static_cast<std::size_t>(it - acts.begin())].push_back(static_cast<int>(i));
  }
  for (std::size_t a = 0; a < acts.size(); ++a)
    if (seqs[a].empty())
      throw InvalidArgument("no take of activity '" + acts[a] + "' for actor '" + o.actor + "'");

  // GP per activity, in parallel over activities (each fit is single-threaded).
  result.activities.resize(acts.size());
  result.model.activities.resize(acts.size());
  GpFitOptions gopt;
  gopt.kernel = o.ard ? KernelKind::kArd : KernelKind::kIsotropic;
  std::mutex m;
  int done = 0;
  report("gp", "", 0, static_cast<int>(acts.size()));
  detail::parallel_for(acts.size(), o.threads, [&](std::size_t a) {
    Eigen::MatrixXd x, y;
    stack_rows(set, seqs[a], o.max_frames_per_activity, x, y, nullptr);
    if (x.rows() < 2) throw InvalidArgument("activity '" + acts[a] + "' has fewer than 2 frames");
    GpFitResult fit = fit_gp(acts[a], x, y, gopt);
    ActivityTrainSummary& s = result.activities[a];
    s.activity = acts[a];
    s.takes = static_cast<int>(seqs[a].size());
    for (int q : seqs[a]) s.frames_available += set.sequences[static_cast<std::size_t>(q)].x.rows();
    s.frames_used = x.rows();
    s.fit = fit.report;
    result.model.activities[a] = std::move(fit.model);
    std::lock_guard<std::mutex> lock(m);
    report("gp", acts[a], ++done, static_cast<int>(acts.size()));
  });

  // SVM on all of the person's frames (capped per activity), grouped CV folds by take.
  if (acts.size() >= 2) {
    std::vector<Eigen::MatrixXd> xs(acts.size()), ys(acts.size());
    std::vector<std::string> groups;
    Eigen::Index total = 0;
    for (std::size_t a = 0; a < acts.size(); ++a) {
      stack_rows(set, seqs[a], o.svm_frames_per_activity, xs[a], ys[a], &groups);
      total += xs[a].rows();
    }
    Eigen::MatrixXd sx(total, xs[0].cols());
    Eigen::VectorXi sl(total);
    Eigen::Index row = 0;
    for (std::size_t a = 0; a < acts.size(); ++a) {
      sx.middleRows(row, xs[a].rows()) = xs[a];
      sl.segment(row, xs[a].rows()).setConstant(static_cast<int>(a));
      row += xs[a].rows();
    }
    SvmTrainOptions svo;
    svo.c_grid = o.svm_c_grid;
    svo.gamma_grid = o.svm_gamma_grid;
    svo.folds = o.svm_folds;
    svo.threads = o.threads;
    svo.probability = o.probability || o.window.mode == WindowMode::kHmm;
    svo.progress = [&](const CvProgress& p) {
      report("svm", "best CV accuracy " + fmt3(p.best_accuracy), static_cast<int>(p.done),
             static_cast<int>(p.total));
    };
    SvmTrainResult svm = train_svm(sx, sl, acts, svo, groups);
    result.model.classifier = std::move(svm.model);
    result.svm = std::move(svm.report);
    result.model.window = o.window;
  }

  ModelMetadata& md = result.model.metadata;
  md.feature_names = set.feature_names;
  md.feature_representation = std::string(representation_name(o.representation));
  md.sensor_sites = set.sites;
  md.joint_names = set.target_names;
  md.body_model = entries.front().skeleton;
  md.units = "rad";
  md.sample_rate_hz = set.sequences.empty() ? o.rate_hz : set.sequences.front().frame_rate;
  md.tool = "posetrain";
  md.tool_version = "0.1.0";
  md.extra = {{"actor", o.actor.empty() ? "(all)" : o.actor},
              {"manifest", manifest.name},
              {"kernel", o.ard ? "ard" : "isotropic"},
              {"max_frames_per_activity", std::to_string(o.max_frames_per_activity)},
              {"noise_white_deg", fmt3(o.noise.white_sd * 180.0 / 3.14159265358979323846)},
              {"seed", std::to_string(o.seed)}};
  result.model.validate();
  result.total_seconds = since(t0);
  return result;
}

std::string format_training_summary(const PersonTrainResult& r) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "%-22s %6s %8s %6s %9s %9s %9s %11s %5s %7s\n", "activity", "takes",
                "frames", "used", "alpha", "beta", "gamma", "NLL", "iter", "time[s]");
  out << line;
  for (const auto& a : r.activities) {
    const auto& p = a.fit.params;
    const double beta = p.log_beta.size() == 1 ? std::exp(p.log_beta(0)) : std::exp(p.log_beta.mean());
    std::snprintf(line, sizeof line, "%-22s %6d %8lld %6lld %9.4f %9.4f%s %9.5f %11.2f %5d %7.2f%s\n",
                  a.activity.c_str(), a.takes, static_cast<long long>(a.frames_available),
                  static_cast<long long>(a.frames_used), std::exp(p.log_alpha), beta,
                  p.log_beta.size() == 1 ? " " : "*", std::exp(p.log_gamma), a.fit.nll, a.fit.iterations,
                  a.fit.seconds, a.fit.converged ? "" : "  (not converged)");
    out << line;
  }
  if (!r.activities.empty() && r.activities.front().fit.params.log_beta.size() > 1)
    out << "  * ARD: geometric mean of the length-scales\n";
  if (r.svm) {
    const auto& s = *r.svm;
    Eigen::Index frames = 0;
    for (auto f : s.frames_per_class) frames += f;
    std::snprintf(line, sizeof line,
                  "SVM: %lld frames, C = %.4g, gamma = %.4g, CV accuracy %.1f%% (%d folds%s), %lld support "
                  "vectors, %.2f s\n",
                  static_cast<long long>(frames), s.chosen_c, s.chosen_gamma, 100 * s.cv_accuracy, s.folds,
                  s.grouped_folds ? ", by take" : "", static_cast<long long>(s.support_vectors_union),
                  s.total_seconds);
    out << line;
  }
  std::snprintf(line, sizeof line, "total %.2f s (loading %.2f s)\n", r.total_seconds, r.load_seconds);
  out << line;
  return out.str();
}

nlohmann::json training_report_json(const PersonTrainResult& r) {
  nlohmann::json j;
  for (const auto& a : r.activities) {
    nlohmann::json beta = nlohmann::json::array();
    for (Eigen::Index i = 0; i < a.fit.params.log_beta.size(); ++i)
      beta.push_back(std::exp(a.fit.params.log_beta(i)));
    j["activities"].push_back({{"activity", a.activity},
                               {"takes", a.takes},
                               {"frames_available", a.frames_available},
                               {"frames_used", a.frames_used},
                               {"alpha", std::exp(a.fit.params.log_alpha)},
                               {"beta", beta},
                               {"gamma", std::exp(a.fit.params.log_gamma)},
                               {"nll", a.fit.nll},
                               {"iterations", a.fit.iterations},
                               {"evaluations", a.fit.evaluations},
                               {"converged", a.fit.converged},
                               {"stop_reason", a.fit.stop_reason},
                               {"jitter", a.fit.jitter},
                               {"seconds", a.fit.seconds}});
  }
  if (r.svm) {
    const auto& s = *r.svm;
    nlohmann::json grid = nlohmann::json::array();
    for (const auto& g : s.grid) grid.push_back({{"c", g.c}, {"gamma", g.gamma}, {"accuracy", g.accuracy}});
    j["svm"] = {{"c", s.chosen_c},
                {"gamma", s.chosen_gamma},
                {"cv_accuracy",
                 std::isfinite(s.cv_accuracy) ? nlohmann::json(s.cv_accuracy) : nlohmann::json(nullptr)},
                {"folds", s.folds},
                {"grouped_folds", s.grouped_folds},
                {"support_vectors", s.support_vectors_union},
                {"support_vectors_per_class", s.support_vectors_per_class},
                {"grid", grid},
                {"seconds", s.total_seconds}};
  }
  j["load_seconds"] = r.load_seconds;
  j["total_seconds"] = r.total_seconds;
  return j;
}

}  // namespace imupose::eval
