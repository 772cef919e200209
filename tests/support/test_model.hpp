// Builds a real imupose model file through the library API at test time (no shipped model needed):
// per activity a GP on features computed exactly as the daemon computes them, with fixed kernel
// parameters (no optimisation: fast and deterministic), plus a one-vs-all SVM when there are several
// activities. Targets are a smooth made-up function of the features (35 "joints" by default): the
// tests compare the daemon's output with the offline estimator's, not with a ground truth.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "imupose/learn/gp_training.hpp"
#include "imupose/learn/joint_uncertainty_fit.hpp"
#include "imupose/learn/svm_cross_validation.hpp"
#include "imupose/model/model.hpp"
#include "imupose/model/model_file.hpp"
#include "imupose/motion/sensor_features.hpp"

namespace imupose::e2e {

/// Smooth made-up yaw/pitch/roll tracks (frames × 3, radians), one per sensor: what tests and
/// benchmarks feed the daemon and the test models when no motion capture is needed.
inline std::vector<Eigen::MatrixX3d> synthetic_tracks(int frames, int sensors = 4) {
  std::vector<Eigen::MatrixX3d> tracks;
  for (int s = 0; s < sensors; ++s) {
    Eigen::MatrixX3d y(frames, 3);
    for (int k = 0; k < frames; ++k)
      y.row(k) << 0.3 * std::sin(0.01 * k + s), 0.6 * std::sin(0.05 * k + 0.7 * s),
          0.4 * std::cos(0.03 * k - s);
    tracks.push_back(y);
  }
  return tracks;
}

struct TestModelSpec {
  std::vector<std::string> sites;
  FeatureRepresentation rep = FeatureRepresentation::kGravity;
  int activities = 2;
  int frames_per_activity = 200;  ///< M per GP
  int joints = 35;
  std::uint64_t seed = 7;
};

/// `tracks[s]`: frames x 3 yaw/pitch/roll of site s; activity a trains on frames of the a-th slice,
/// offset in pitch by a*0.3 rad so that the classes differ.
inline Model make_test_model(const std::vector<Eigen::MatrixX3d>& tracks, const TestModelSpec& spec) {
  const SensorFeatures features(spec.rep, static_cast<int>(spec.sites.size()));
  const Eigen::Index total = tracks.front().rows();
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> noise(0.0, 0.01);
  Model model;
  model.metadata.feature_names = feature_names(spec.sites, spec.rep);
  model.metadata.feature_representation = std::string(representation_name(spec.rep));
  model.metadata.sensor_sites = spec.sites;
  for (int j = 0; j < spec.joints; ++j)
    model.metadata.joint_names.push_back("joint" + std::to_string(j) + ".rx");
  model.metadata.tool = "imupose-tests";
  Eigen::MatrixXd all_x(static_cast<Eigen::Index>(spec.activities) * spec.frames_per_activity,
                        features.dimension());
  std::vector<std::string> labels;
  Eigen::MatrixXd w(spec.joints, features.dimension());
  for (int r = 0; r < spec.joints; ++r)
    for (int c = 0; c < features.dimension(); ++c) w(r, c) = std::sin(1.0 + r * 0.7 + c * 1.3);
  for (int a = 0; a < spec.activities; ++a) {
    const std::string name = "activity" + std::to_string(a);
    Eigen::MatrixXd x(spec.frames_per_activity, features.dimension());
    Eigen::Matrix3Xd ypr(3, static_cast<Eigen::Index>(spec.sites.size()));
    Eigen::VectorXd row(features.dimension());
    for (int k = 0; k < spec.frames_per_activity; ++k) {
      const Eigen::Index f = (static_cast<Eigen::Index>(a) * total / spec.activities + k) % total;
      for (std::size_t s = 0; s < spec.sites.size(); ++s) {
        Eigen::Vector3d v = tracks[s].row(f).transpose();
        v.y() = std::clamp(v.y() + 0.3 * a, -1.5, 1.5);
        ypr.col(static_cast<Eigen::Index>(s)) = v;
      }
      features.compute(ypr, row);
      x.row(k) = row.transpose();
    }
    Eigen::MatrixXd y = (x * w.transpose()).array().sin().matrix();
    for (Eigen::Index i = 0; i < y.size(); ++i) y.data()[i] += noise(rng);
    const Standardizer st = Standardizer::fit(x);
    model.activities.push_back(make_gp_model(name, x, y, SeKernelParams::isotropic(1.0, 1.0, 0.05), st));
    all_x.middleRows(static_cast<Eigen::Index>(a) * spec.frames_per_activity, spec.frames_per_activity) = x;
    for (int k = 0; k < spec.frames_per_activity; ++k) labels.push_back(name);
  }
  if (spec.activities > 1) {
    SvmTrainOptions opt;
    opt.c_grid = {10.0};
    opt.gamma_grid = {0.5};
    opt.folds = 2;
    opt.threads = 1;
    model.classifier = train_svm(all_x, labels, opt).model;
  }
  model.validate();
  return model;
}

/// Fits the per-joint uncertainty factors of `model`'s GPs (what posetrain stores), with each GP's rows
/// cut into 5 contiguous blocks as the held-out "takes" (the test models have no takes).
inline void add_joint_uncertainty(Model& model) {
  std::vector<std::vector<int>> groups;
  for (const GpModel& g : model.activities) groups.emplace_back(static_cast<std::size_t>(g.num_train()), 0);
  model.uncertainty = fit_joint_uncertainty(model.activities, groups);
  model.validate();
}

/// The benchmarks' model file at `path`: `activities` × M = `frames_per_activity` built by
/// make_test_model for the four sites of `tracks`, or, with activities == 0, a copy of the shipped demo
/// model `demo_model` (walk/run/dribble, M = 300 each, 765 SVs; the same four sites, gravity features).
inline void write_bench_model(const std::string& path, int activities, int frames_per_activity,
                              const std::vector<Eigen::MatrixX3d>& tracks, const std::string& demo_model) {
  if (activities == 0) {
    std::filesystem::copy_file(demo_model, path, std::filesystem::copy_options::overwrite_existing);
    return;
  }
  TestModelSpec spec;
  spec.sites = {"left_wrist", "right_wrist", "left_shin", "right_shin"};
  spec.activities = activities;
  spec.frames_per_activity = frames_per_activity;
  save_model(make_test_model(tracks, spec), path);
}

}  // namespace imupose::e2e
