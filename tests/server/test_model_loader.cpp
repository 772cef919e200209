// poseserver's model loader: the real Estimator behind the FrameEstimator seam, compared with the
// offline imupose::Estimator on the same frames. output.variance (set_compute_variance) must reach the
// Estimator and switch its O(M^2) variance solve itself, not only hide the value.
#include "server/model_loader.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "imupose/learn/estimator.hpp"
#include "imupose/model/model_file.hpp"
#include "support/test_model.hpp"

namespace {

using namespace imupose;

class ModelLoader : public ::testing::Test {
 protected:
  void SetUp() override {
    tracks_ = e2e::synthetic_tracks(400);
    e2e::TestModelSpec spec;
    spec.sites = {"left_wrist", "right_wrist", "left_shin", "right_shin"};
    spec.activities = 2;
    spec.frames_per_activity = 60;
    path_ = testing::TempDir() + "imupose_test_model_loader_" + std::to_string(getpid()) + ".imp";
    save_model(e2e::make_test_model(tracks_, spec), path_);
  }
  void TearDown() override { std::remove(path_.c_str()); }

  /// The daemon's features of frame `k` of the synthetic tracks.
  Eigen::VectorXd features(Eigen::Index k) const {
    const SensorFeatures f(FeatureRepresentation::kGravity, 4);
    Eigen::Matrix3Xd ypr(3, 4);
    for (int s = 0; s < 4; ++s) ypr.col(s) = tracks_[static_cast<std::size_t>(s)].row(k).transpose();
    Eigen::VectorXd x(f.dimension());
    f.compute(ypr, x);
    return x;
  }

  std::vector<Eigen::MatrixX3d> tracks_;
  std::string path_;
};

TEST_F(ModelLoader, VarianceSwitchReachesTheEstimator) {
  const auto est = server::load_model_estimator(path_, true);
  ASSERT_TRUE(est->computes_variance());
  // The offline Estimator with and without the variance: the window (so the pose) does not depend on it.
  const Model model = load_model(path_);
  EstimatorOptions with_variance;
  with_variance.variance = true;
  Estimator offline_on(model, with_variance);
  Estimator offline_off(model, EstimatorOptions{});
  server::PoseOutput out = est->make_output();
  int frames_with_variance = 0;
  for (Eigen::Index k = 0; k < 90; ++k) {
    // Off for frames 30..59, back on after.
    if (k == 30) est->set_compute_variance(false);
    if (k == 60) est->set_compute_variance(true);
    const bool on = k < 30 || k >= 60;
    ASSERT_EQ(est->computes_variance(), on) << "frame " << k;
    const Eigen::VectorXd x = features(k * 4);
    ASSERT_TRUE(est->update(x, out));
    ASSERT_TRUE(offline_on.update(x));
    ASSERT_TRUE(offline_off.update(x));
    ASSERT_EQ(offline_on.mean(), offline_off.mean()) << "frame " << k;
    EXPECT_EQ(out.mean, offline_on.mean()) << "frame " << k;
    if (on) {
      EXPECT_GT(out.variance(0), 0.0) << "frame " << k;
      EXPECT_EQ(out.variance(0), offline_on.variance()) << "frame " << k;
      ++frames_with_variance;
    } else {
      EXPECT_EQ(out.variance(0), offline_off.variance()) << "frame " << k;
    }
  }
  EXPECT_EQ(frames_with_variance, 60);
}

// A model with per-joint factors: pose_t's variance per joint, bit for bit the offline Estimator's
// joint_variance(); output.joint_variance false: the one shared variance; the model's default
// low-confidence threshold is handed over in ModelInfo.
TEST_F(ModelLoader, PerJointVarianceEqualsTheOfflineEstimator) {
  Model model = load_model(path_);
  e2e::add_joint_uncertainty(model);
  save_model(model, path_);
  const auto est = server::load_model_estimator(path_, true);
  ASSERT_EQ(est->info().variance_dim, 35);
  EXPECT_EQ(est->info().low_confidence_sigma, model.uncertainty->low_confidence_sigma);
  EXPECT_GT(est->info().low_confidence_sigma, 0.0);
  EstimatorOptions on;
  on.variance = true;
  Estimator offline(load_model(path_), on);
  server::PoseOutput out = est->make_output();
  ASSERT_EQ(out.variance.size(), 35);
  for (Eigen::Index k = 0; k < 60; ++k) {
    const Eigen::VectorXd x = features(k * 5);
    ASSERT_TRUE(est->update(x, out));
    ASSERT_TRUE(offline.update(x));
    ASSERT_EQ(out.mean, offline.mean()) << "frame " << k;
    ASSERT_EQ(out.variance, offline.joint_variance()) << "frame " << k;
    ASSERT_EQ(out.uncertainty, offline.uncertainty()) << "frame " << k;
  }
  est->set_joint_variance(false);
  EXPECT_EQ(est->info().variance_dim, 1);
  out = est->make_output();
  const auto old = server::load_model_estimator(path_, true, false);
  EXPECT_EQ(old->info().variance_dim, 1);
  server::PoseOutput out_old = old->make_output();
  Estimator shared(load_model(path_), [] {
    EstimatorOptions o;
    o.variance = true;
    o.joint_variance = false;
    return o;
  }());
  for (Eigen::Index k = 0; k < 10; ++k) {
    const Eigen::VectorXd x = features(k * 5);
    ASSERT_TRUE(old->update(x, out_old));
    ASSERT_TRUE(shared.update(x));
    ASSERT_EQ(out_old.variance(0), shared.variance()) << "frame " << k;
    ASSERT_EQ(out_old.uncertainty, std::sqrt(shared.variance())) << "frame " << k;
  }
}

TEST_F(ModelLoader, VarianceOffFromTheStart) {
  const auto est = server::load_model_estimator(path_, false);
  EXPECT_FALSE(est->computes_variance());
  est->set_compute_variance(true);
  EXPECT_TRUE(est->computes_variance());
}

}  // namespace

namespace {

TEST(ModelLoaderBody, TheModelsOwnBodyOrTheShippedDefaultOfItsBodyModel) {
  const std::string demo = std::string(IMUPOSE_SOURCE_DIR) + "/models/demo/demo.imp";
  Model model = load_model(demo);
  ASSERT_TRUE(model.body.has_value());
  const auto own = server::load_model_estimator(demo);
  ASSERT_TRUE(own->info().body.has_value());
  EXPECT_EQ(own->info().body->num_segments(), 31);
  EXPECT_EQ(own->info().body->dof_names(), own->info().joint_names);
  const int leg = model.body->find_segment("LeftLeg");
  EXPECT_EQ(own->info().body->segments[static_cast<std::size_t>(leg)].offset,
            model.body->segments[static_cast<std::size_t>(leg)].offset);

  // Without a body section: the shipped cmu_cgspeed skeleton (CMU subject 07: thigh 0.3908 m).
  model.body.reset();
  const std::string path =
      ::testing::TempDir() + "imupose_test_model_loader_body_" + std::to_string(getpid()) + ".imp";
  save_model(model, path);
  const auto fallback = server::load_model_estimator(path);
  ASSERT_TRUE(fallback->info().body.has_value());
  EXPECT_NEAR(fallback->info().body->segments[static_cast<std::size_t>(leg)].offset.norm(), 0.390826, 1e-6);
  // A body model without a shipped skeleton: none.
  model.metadata.body_model = "bandai_namco";
  save_model(model, path);
  EXPECT_FALSE(server::load_model_estimator(path)->info().body.has_value());
  std::remove(path.c_str());
}

}  // namespace
