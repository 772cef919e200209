// Sensor features: names, dimensions, both representations, roll wrap handling, continuity.
#include "imupose/motion/sensor_features.hpp"

#include <gtest/gtest.h>

namespace imupose {
namespace {

TEST(SensorFeatures, NamesAndParsing) {
  const std::vector<std::string> sites{"left_wrist", "right_shin"};
  EXPECT_EQ(feature_names(sites, FeatureRepresentation::kPitchRoll),
            (std::vector<std::string>{"left_wrist.pitch", "left_wrist.roll", "right_shin.pitch",
                                      "right_shin.roll"}));
  EXPECT_EQ(feature_names(sites, FeatureRepresentation::kGravity).size(), 6u);
  EXPECT_EQ(feature_names(sites, FeatureRepresentation::kGravity)[4], "right_shin.gy");
  EXPECT_EQ(parse_feature_representation("gravity"), FeatureRepresentation::kGravity);
  EXPECT_EQ(parse_feature_representation(representation_name(FeatureRepresentation::kPitchRoll)),
            FeatureRepresentation::kPitchRoll);
  EXPECT_THROW((void)parse_feature_representation("euler"), InvalidArgument);
  EXPECT_THROW(SensorFeatures(FeatureRepresentation::kGravity, 0), InvalidArgument);
}

TEST(SensorFeatures, ComputeBothRepresentations) {
  Eigen::Matrix3Xd ypr(3, 2);
  ypr.col(0) << 1.0, 0.3, -0.2;
  ypr.col(1) << -2.0, -0.5, 3.0;
  SensorFeatures pr(FeatureRepresentation::kPitchRoll, 2);
  Eigen::VectorXd x(pr.dimension());
  pr.compute(ypr, x);
  EXPECT_EQ(x, (Eigen::Vector4d(0.3, -0.2, -0.5, 3.0)));  // yaw discarded

  SensorFeatures gr(FeatureRepresentation::kGravity, 2);
  Eigen::VectorXd g(gr.dimension());
  gr.compute(ypr, g);
  EXPECT_TRUE(g.segment<3>(3).isApprox(gravity_in_sensor(Eigen::Vector3d(ypr.col(1)))));
  // Quaternion input gives the same features.
  const Eigen::Quaterniond q[2] = {ypr_to_quaternion(Eigen::Vector3d(ypr.col(0))),
                                   ypr_to_quaternion(Eigen::Vector3d(ypr.col(1)))};
  Eigen::VectorXd gq(6), xq(4);
  gr.compute(q, gq);
  pr.compute(q, xq);
  EXPECT_TRUE(gq.isApprox(g, 1e-12));
  EXPECT_TRUE(xq.isApprox(x, 1e-12));
}

TEST(SensorFeatures, RollCentreMovesTheCut) {
  SensorFeatures pr(FeatureRepresentation::kPitchRoll, 1);
  Eigen::VectorXd x(2);
  Eigen::Matrix3Xd a(3, 1);
  a << 0.0, 0.1, -kPi + 0.05;  // just past -180 deg
  pr.compute(a, x);
  EXPECT_NEAR(x(1), -kPi + 0.05, 1e-15);
  pr.set_roll_centres(Eigen::VectorXd::Constant(1, kPi));
  pr.compute(a, x);
  EXPECT_NEAR(x(1), kPi + 0.05, 1e-12);  // continuous with rolls just below +180 deg
  EXPECT_THROW(pr.set_roll_centres(Eigen::VectorXd::Zero(2)), InvalidArgument);
}

TEST(SensorFeatures, ContinuousAcrossRollWrapWithCentreAndGravityAlways) {
  // A sensor rolling smoothly from 170 to 190 deg (crossing the +-180 cut) at pitch 20 deg.
  std::vector<Eigen::MatrixX3d> track(1, Eigen::MatrixX3d(41, 3));
  for (int k = 0; k <= 40; ++k) track[0].row(k) << 0.2, 0.35, wrap_angle((170.0 + 0.5 * k) * kRadPerDeg);
  SensorFeatures gr(FeatureRepresentation::kGravity, 1);
  const Eigen::MatrixXd g = gr.sequence(track);
  SensorFeatures pr(FeatureRepresentation::kPitchRoll, 1);
  const Eigen::MatrixXd plain = pr.sequence(track);
  pr.set_roll_centres(estimate_roll_centres(track));
  EXPECT_NEAR(std::abs(pr.roll_centres()(0)), kPi, 1e-9);
  const Eigen::MatrixXd centred = pr.sequence(track);
  double max_plain = 0, max_centred = 0, max_g = 0;
  for (int k = 1; k <= 40; ++k) {
    max_plain = std::max(max_plain, std::abs(plain(k, 1) - plain(k - 1, 1)));
    max_centred = std::max(max_centred, std::abs(centred(k, 1) - centred(k - 1, 1)));
    max_g = std::max(max_g, (g.row(k) - g.row(k - 1)).norm());
  }
  EXPECT_GT(max_plain, 6.0);  // the plain wrap jumps by ~2*pi
  EXPECT_NEAR(max_centred, 0.5 * kRadPerDeg, 1e-9);
  EXPECT_LT(max_g, 0.5 * kRadPerDeg * 1.0001);  // |dg| <= rotation angle
}

TEST(SensorFeatures, GravityContinuousThroughPitchSingularity) {
  // Rotate the sensor about its world-y axis through x pointing straight down (pitch 90 deg): roll
  // jumps by 180 deg there, the gravity vector moves by exactly the rotation step.
  std::vector<Eigen::MatrixX3d> track(1, Eigen::MatrixX3d(61, 3));
  const Eigen::Quaterniond tilt = ypr_to_quaternion(Eigen::Vector3d(0.0, 0.0, 0.3));
  for (int k = 0; k <= 60; ++k) {
    const double a = (60.0 + k) * kRadPerDeg;  // 60 .. 120 deg about world y
    const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY())) * tilt;
    track[0].row(k) = quaternion_to_ypr(q).transpose();
  }
  const Eigen::MatrixXd g = SensorFeatures(FeatureRepresentation::kGravity, 1).sequence(track);
  const Eigen::MatrixXd pr = SensorFeatures(FeatureRepresentation::kPitchRoll, 1).sequence(track);
  double max_g = 0, max_roll = 0;
  for (int k = 1; k <= 60; ++k) {
    max_g = std::max(max_g, (g.row(k) - g.row(k - 1)).norm());
    max_roll = std::max(max_roll, std::abs(wrap_angle(pr(k, 1) - pr(k - 1, 1))));
  }
  EXPECT_LT(max_g, 1.0001 * kRadPerDeg);
  EXPECT_GT(max_roll, 2.5);  // the singularity flips roll by ~pi - 0.3 within a 1 deg step
}

TEST(SensorFeatures, SequenceChecksShapes) {
  SensorFeatures gr(FeatureRepresentation::kGravity, 2);
  EXPECT_THROW((void)gr.sequence({Eigen::MatrixX3d::Zero(3, 3)}), InvalidArgument);
  EXPECT_THROW((void)gr.sequence({Eigen::MatrixX3d::Zero(3, 3), Eigen::MatrixX3d::Zero(4, 3)}),
               InvalidArgument);
  EXPECT_EQ(gr.sequence({Eigen::MatrixX3d::Zero(5, 3), Eigen::MatrixX3d::Zero(5, 3)}).rows(), 5);
}

}  // namespace
}  // namespace imupose
