// Builds poseeval's in-memory datasets from a manifest (io/manifest.hpp) with the dataset builder
// (dataset/dataset_builder.hpp): virtual sensors from the mocap, the chosen noise model, features, and
// the body model's 35 joint angles per take.
#pragma once

#include "imupose/motion/sensor_features.hpp"
#include "imupose/motion/sensor_noise.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dataset/dataset.hpp"

namespace imupose::dataset {

struct LoadOptions {
  std::string data_root;  ///< overrides the manifest's data root when non-empty
  NoiseParams noise = NoiseParams::defaults();
  std::uint64_t seed = 1;
  double rate_hz = 30.0;  ///< target frame rate (0: keep the file's)
  FeatureRepresentation representation = FeatureRepresentation::kGravity;
  std::vector<std::string> actors;      ///< keep only these (empty: all)
  std::vector<std::string> activities;  ///< keep only these (empty: all)
  /// (done, total) after each take
  std::function<void(int, int)> progress;
};

/// Loads every take of the manifest (after filtering); chronological order = entry order per
/// (actor, activity). Throws the manifest/builder errors (naming entry and file).
Dataset load_dataset(const std::string& manifest_path, const LoadOptions& options,
                     const std::string& name = "");

/// Names of the kinematic chains used in reports (paper Fig. 2a), indexed like imupose::Chain.
const std::vector<std::string>& chain_names();

}  // namespace imupose::dataset
