// A deterministic stand-in for imupose::Estimator in server tests: pose = W x + b, variance = |x|^2,
// class = argmax of the first two features. A model "file" for it is a text file:
//   fake-model <sites> <representation>
// anything else (or a missing file) is rejected with FormatError, like a corrupt model.
#pragma once

#include <fstream>
#include <memory>
#include <string>

#include "imupose/core/error.hpp"
#include "server/frame_estimator.hpp"
#include "server/server.hpp"

namespace imupose::test {

class FakeEstimator final : public server::FrameEstimator {
 public:
  FakeEstimator(int sites, FeatureRepresentation rep, std::string id) {
    info_.id = std::move(id);
    info_.representation = rep;
    info_.input_dim = sites * features_per_site(rep);
    for (int j = 0; j < 5; ++j) info_.joint_names.push_back("joint" + std::to_string(j));
    info_.activity_names = {"walk", "run"};
    w_ = Eigen::MatrixXd(5, info_.input_dim);
    for (int r = 0; r < 5; ++r)
      for (int c = 0; c < info_.input_dim; ++c) w_(r, c) = 0.1 * (r + 1) - 0.03 * c;
  }
  const server::ModelInfo& info() const noexcept override { return info_; }
  void reset() noexcept override { ++resets; }
  bool update(const Eigen::Ref<const Eigen::VectorXd>& x, server::PoseOutput& out) noexcept override {
    compute(x, out);
    ++updates;
    return true;
  }
  /// The offline reference: the same arithmetic.
  void compute(const Eigen::Ref<const Eigen::VectorXd>& x, server::PoseOutput& out) const noexcept {
    out.mean.noalias() = w_ * x;
    out.mean.array() += 0.5;
    out.variance(0) = x.squaredNorm();
    out.frame_class = x(0) > x(1) ? 0 : 1;
    out.window_class = out.frame_class;
    out.activity_weights(0) = out.frame_class == 0 ? 1.0 : 0.0;
    out.activity_weights(1) = 1.0 - out.activity_weights(0);
  }
  int resets = 0;
  int updates = 0;

 private:
  server::ModelInfo info_;
  Eigen::MatrixXd w_;
};

inline std::unique_ptr<server::FrameEstimator> load_fake_model(const std::string& path) {
  std::ifstream in(path);
  std::string magic, rep;
  int sites = 0;
  if (!(in >> magic >> sites >> rep) || magic != "fake-model" || sites <= 0)
    throw FormatError(path + ": not a fake model file");
  return std::make_unique<FakeEstimator>(sites, parse_feature_representation(rep), path);
}

inline void write_fake_model(const std::string& path, int sites, const std::string& rep = "pitch_roll") {
  std::ofstream(path) << "fake-model " << sites << " " << rep << "\n";
}

/// Options of an in-process test server: the fake estimator, an injected clock, logger and LCM
/// instance, no signal handling (the test drives the loop).
inline server::ServerOptions fake_server_options(const sensors::Clock& clock,
                                                 std::shared_ptr<spdlog::logger> logger,
                                                 std::shared_ptr<lcm::LCM> lcm) {
  server::ServerOptions o;
  o.clock = &clock;
  o.loader = load_fake_model;
  o.logger = std::move(logger);
  o.handle_signals = false;
  o.lcm = std::move(lcm);
  return o;
}

}  // namespace imupose::test
