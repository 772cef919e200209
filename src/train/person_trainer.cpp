#include "train/person_trainer.hpp"

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "imupose/learn/gp_training.hpp"
#include "imupose/motion/body_skeleton.hpp"
#include "imupose/motion/virtual_sensor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "dataset/dataset_builder.hpp"
#include "io/manifest.hpp"

namespace imupose::train {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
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
  std::vector<BodySite> layout;
  for (const auto& s : o.sites) layout.push_back(parse_site(s));
  if (!layout.empty()) validate_layout(layout);  // a duplicate site is refused before any loading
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
  dataset::SynthesisOptions so;
  so.representation = o.representation;
  so.noise = o.noise;
  so.seed = o.seed;
  so.rate_hz = o.rate_hz;
  if (!layout.empty()) so.layout = layout;
  const dataset::TrainingSet set = dataset::build_training_set(
      entries, so,
      [&](int done, int total, const io::ManifestEntry& e) { report("load", e.sequence, done, total); },
      o.threads);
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

  train::TrainingFrames frames;
  Eigen::Index total = 0;
  for (const auto& q : set.sequences)
    if (contains(acts, q.activity)) total += q.x.rows();
  frames.x.resize(total, static_cast<Eigen::Index>(set.feature_names.size()));
  frames.y.resize(total, static_cast<Eigen::Index>(set.target_names.size()));
  Eigen::Index row = 0;
  for (const auto& q : set.sequences) {
    if (!contains(acts, q.activity)) continue;
    frames.x.middleRows(row, q.x.rows()) = q.x;
    frames.y.middleRows(row, q.y.rows()) = q.y;
    frames.activity.insert(frames.activity.end(), static_cast<std::size_t>(q.x.rows()), q.activity);
    frames.sequence.insert(frames.sequence.end(), static_cast<std::size_t>(q.x.rows()),
                           q.actor + "/" + q.sequence);
    row += q.x.rows();
    ++result.takes;
  }
  // train_model orders activities by first appearance: put the requested order first.
  {
    std::vector<Eigen::Index> order;
    for (const auto& a : acts)
      for (Eigen::Index r = 0; r < total; ++r)
        if (frames.activity[static_cast<std::size_t>(r)] == a) order.push_back(r);
    train::TrainingFrames sorted;
    sorted.x.resize(total, frames.x.cols());
    sorted.y.resize(total, frames.y.cols());
    for (std::size_t i = 0; i < order.size(); ++i) {
      sorted.x.row(static_cast<Eigen::Index>(i)) = frames.x.row(order[i]);
      sorted.y.row(static_cast<Eigen::Index>(i)) = frames.y.row(order[i]);
      sorted.activity.push_back(frames.activity[static_cast<std::size_t>(order[i])]);
      sorted.sequence.push_back(frames.sequence[static_cast<std::size_t>(order[i])]);
    }
    frames = std::move(sorted);
  }
  train::TrainOptions to;
  to.gp.kernel = o.ard ? KernelKind::kArd : KernelKind::kIsotropic;
  to.gp.optimizer = o.optimizer;
  to.svm.c_grid = o.svm_c_grid;
  to.svm.gamma_grid = o.svm_gamma_grid;
  to.svm.folds = o.svm_folds;
  to.svm.threads = o.threads;
  to.svm.probability = o.probability || o.window.mode == WindowMode::kHmm;
  to.max_frames_per_activity = o.max_frames_per_activity;
  to.max_svm_frames_per_activity = o.svm_frames_per_activity;
  to.threads = o.threads;
  ModelMetadata md0;
  train::TrainResult tr = train::train_model(
      frames, md0, to, [&](const std::string& stage, const std::string& msg) { report(stage, msg, 0, 0); });
  result.model = std::move(tr.model);
  result.report = std::move(tr.report);
  if (acts.size() >= 2) result.model.window = o.window;
  {
    // The person's skeleton: bone lengths averaged over the takes trained on (one performer's takes
    // differ only by calibration noise of the mocap).
    std::vector<BodySkeleton> bodies;
    for (const auto& q : set.sequences)
      if (contains(acts, q.activity)) bodies.push_back(q.body);
    result.model.body = mean_body_skeleton(bodies);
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
              {"svm_frames_per_activity", std::to_string(o.svm_frames_per_activity)},
              {"noise_white_deg", fmt3(o.noise.white_sd * 180.0 / kPi)},
              {"seed", std::to_string(o.seed)}};
  result.model.validate();
  result.total_seconds = since(t0);
  return result;
}

std::string format_training_summary(const PersonTrainResult& r) {
  char line[128];
  std::snprintf(line, sizeof line, "%d takes; total %.2f s (loading %.2f s)\n", r.takes, r.total_seconds,
                r.load_seconds);
  return train::summary_table(r.report) + line;
}

nlohmann::json training_report_json(const PersonTrainResult& r) {
  nlohmann::json j = train::report_to_json(r.report);
  j["takes"] = r.takes;
  j["load_seconds"] = r.load_seconds;
  j["total_seconds"] = r.total_seconds;
  return j;
}

}  // namespace imupose::train
