// Recovers the sensor layout (sites and feature representation) from feature column names, so a model
// trained from a CSV records what the daemon must compute: "<site>.pitch"/"<site>.roll" pairs are the
// paper's pitch_roll features, "<site>.gx/.gy/.gz" triples the gravity features. Anything else is a
// custom feature set: trainable and predictable offline, but not computable by poseserver.
#pragma once

#include <string>
#include <vector>

namespace imupose::train {

struct FeatureLayout {
  std::string representation;      ///< "pitch_roll", "gravity" or "" (custom)
  std::vector<std::string> sites;  ///< in feature order; empty when custom
};

FeatureLayout infer_feature_layout(const std::vector<std::string>& feature_names);

}  // namespace imupose::train
