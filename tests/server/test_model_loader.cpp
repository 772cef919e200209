// poseserver's model loader: the real Estimator behind the FrameEstimator seam. output.variance
// (set_compute_variance) must switch the O(M^2) variance solve itself, not only hide its value.
#include "server/model_loader.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>
#include <string>
#include <vector>

#include "imupose/model/model_file.hpp"
#include "support/test_model.hpp"

namespace {

using namespace imupose;

TEST(ModelLoader, VarianceSwitchReachesTheEstimator) {
  const std::vector<std::string> sites = {"left_wrist", "right_wrist", "left_shin", "right_shin"};
  const std::vector<Eigen::MatrixX3d> tracks = e2e::synthetic_tracks(400);
  e2e::TestModelSpec spec;
  spec.sites = sites;
  spec.activities = 2;
  spec.frames_per_activity = 60;
  const std::string path = "/tmp/imupose_test_model_loader_" + std::to_string(getpid()) + ".imp";
  save_model(e2e::make_test_model(tracks, spec), path);
  const auto est = server::load_model_estimator(path, true);
  std::remove(path.c_str());
  server::PoseOutput out = est->make_output();
  Eigen::VectorXd x(est->info().input_dim);
  const SensorFeatures features(FeatureRepresentation::kGravity, 4);
  Eigen::Matrix3Xd ypr(3, 4);
  for (int s = 0; s < 4; ++s) ypr.col(s) = tracks[static_cast<std::size_t>(s)].row(5).transpose();
  features.compute(ypr, x);

  ASSERT_TRUE(est->update(x, out));
  const double with = out.variance(0);
  const Eigen::VectorXd pose = out.mean;
  EXPECT_GT(with, 0.0);
  est->set_compute_variance(false);
  ASSERT_TRUE(est->update(x, out));
  EXPECT_EQ(out.variance(0), 0.0);
  EXPECT_EQ(out.mean, pose);  // the same frame again: the window is unchanged, so is the pose
  est->set_compute_variance(true);
  ASSERT_TRUE(est->update(x, out));
  EXPECT_DOUBLE_EQ(out.variance(0), with);
}

}  // namespace
