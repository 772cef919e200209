#include "dataset/dataset_loader.hpp"

#include "imupose/core/error.hpp"
#include "imupose/motion/body_model.hpp"

#include <algorithm>
#include <map>

#include "dataset/dataset_builder.hpp"
#include "io/body_model_yaml.hpp"
#include "io/manifest.hpp"

namespace imupose::dataset {

const std::vector<std::string>& chain_names() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> v;
    for (int c = 0; c < 5; ++c) v.emplace_back(chain_name(static_cast<Chain>(c)));
    return v;
  }();
  return kNames;
}

Dataset load_dataset(const std::string& manifest_path, const LoadOptions& options, const std::string& name) {
  io::ManifestOptions mo;
  mo.data_root = options.data_root;
  mo.min_frames = 10;  // the 19-frame Bandai take is kept (LOO tests on it are short but valid)
  const io::Manifest manifest = io::load_manifest(manifest_path, mo);
  std::vector<io::ManifestEntry> entries;
  for (const auto& e : manifest.entries) {
    if (!options.actors.empty() &&
        std::find(options.actors.begin(), options.actors.end(), e.actor) == options.actors.end())
      continue;
    if (!options.activities.empty() && std::find(options.activities.begin(), options.activities.end(),
                                                 e.activity) == options.activities.end())
      continue;
    entries.push_back(e);
  }
  if (entries.empty())
    throw InvalidArgument("manifest '" + manifest_path + "': no entry left after filtering");
  dataset::SynthesisOptions so;
  so.representation = options.representation;
  so.noise = options.noise;
  so.seed = options.seed;
  so.rate_hz = options.rate_hz;
  dataset::BuildProgress progress;
  if (options.progress)
    progress = [&](int done, int total, const io::ManifestEntry&) { options.progress(done, total); };
  const dataset::TrainingSet set = dataset::build_training_set(entries, so, progress);

  Dataset d;
  d.name = name.empty() ? manifest.name : name;
  d.feature_names = set.feature_names;
  d.dof_names = set.target_names;
  d.chain_names = chain_names();
  // Chains from the (first) body model: every entry of one dataset maps the same 35 dofs.
  const BodyModel model = io::load_body_model(entries.front().body_model_path);
  for (Chain c : model.dof_chains()) d.dof_chain.push_back(static_cast<int>(c));
  if (d.dof_chain.size() != d.dof_names.size())
    throw InvalidArgument("body model '" + entries.front().body_model_path + "' has " +
                          std::to_string(d.dof_chain.size()) + " dofs, the training set " +
                          std::to_string(d.dof_names.size()));
  std::map<std::pair<std::string, std::string>, int> order;
  for (const auto& s : set.sequences) {
    Take t;
    t.actor = s.actor;
    t.activity = s.activity;
    t.name = s.sequence;
    t.order = order[{s.actor, s.activity}]++;
    t.frame_rate = s.frame_rate;
    t.x = s.x;
    t.y = s.y;
    t.body = s.body;
    d.takes.push_back(std::move(t));
  }
  return d;
}

}  // namespace imupose::dataset
