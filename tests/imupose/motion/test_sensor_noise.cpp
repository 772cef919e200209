// Noise model: presets, reproducibility, white-noise statistics, bias drift, quantisation, dropouts.
#include "imupose/motion/sensor_noise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace imupose {
namespace {

constexpr double kDeg = kPi / 180.0;

TEST(SensorNoise, Presets) {
  EXPECT_TRUE(parse_noise_preset("none")->is_none());
  EXPECT_DOUBLE_EQ(parse_noise_preset("default")->white_sd, NoiseParams::defaults().white_sd);
  EXPECT_DOUBLE_EQ(parse_noise_preset("white:1.5")->white_sd, 1.5 * kDeg);
  EXPECT_DOUBLE_EQ(parse_noise_preset("white:1.5")->bias_sd, 0.0);
  EXPECT_FALSE(parse_noise_preset("my_noise.yaml").has_value());
  EXPECT_THROW((void)parse_noise_preset("white:"), InvalidArgument);
  EXPECT_THROW((void)parse_noise_preset("white:-1"), InvalidArgument);
  EXPECT_THROW((void)parse_noise_preset("white:1deg"), InvalidArgument);
  NoiseParams bad;
  bad.bias_tau = 0.0;
  EXPECT_THROW(SensorNoise(bad, 1), InvalidArgument);
  bad = NoiseParams::white(std::nan(""));
  EXPECT_THROW(bad.validate(), InvalidArgument);
}

TEST(SensorNoise, NoneIsIdentity) {
  SensorNoise n(NoiseParams::none(), 3);
  const Eigen::Vector3d a(0.1, -0.2, 0.3);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(n.apply(a, 0.01 * k), a);
}

TEST(SensorNoise, SameSeedSameNoiseDifferentSeedDifferent) {
  SensorNoise a(NoiseParams::defaults(), 99), b(NoiseParams::defaults(), 99), c(NoiseParams::defaults(), 100);
  bool differs = false;
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d v(0.0, 0.1, 0.2);
    const Eigen::Vector3d ra = a.apply(v, 0.01 * k), rb = b.apply(v, 0.01 * k), rc = c.apply(v, 0.01 * k);
    EXPECT_EQ(ra, rb);
    differs = differs || ra != rc;
  }
  EXPECT_TRUE(differs);
  EXPECT_NE(site_seed(5, 0), site_seed(5, 1));
}

TEST(SensorNoise, WhiteNoiseMeanAndStd) {
  SensorNoise n(NoiseParams::white(2.0 * kDeg), 12345);
  const int count = 20000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  const Eigen::Vector3d truth(0.5, 0.2, -1.0);
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector3d e = n.apply(truth, 0.01 * k) - truth;
    sum += e;
    sq += e.cwiseProduct(e);
  }
  const Eigen::Vector3d mean = sum / count;
  const Eigen::Vector3d sd = (sq / count - mean.cwiseProduct(mean)).cwiseSqrt();
  for (int i = 0; i < 3; ++i) {
    // s.e. of the mean = 2 deg / sqrt(20000) = 0.014 deg; of the s.d. ~ 0.01 deg.
    EXPECT_NEAR(mean(i), 0.0, 0.06 * kDeg) << i;
    EXPECT_NEAR(sd(i), 2.0 * kDeg, 0.05 * kDeg) << i;
  }
}

TEST(SensorNoise, QuantisationStepExact) {
  NoiseParams p = NoiseParams::white(0.5 * kDeg);
  p.quantum = 0.01 * kDeg;
  SensorNoise n(p, 1);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d r = n.apply(Eigen::Vector3d(0.123456, 0.654321, -2.5), 0.01 * k);
    for (int i = 0; i < 3; ++i) {
      const double steps = r(i) / p.quantum;
      EXPECT_NEAR(steps, std::round(steps), 1e-6) << r(i);
    }
  }
  // Quantisation alone: rounding error at most half a step.
  NoiseParams q;
  q.quantum = 0.01 * kDeg;
  SensorNoise qn(q, 1);
  const Eigen::Vector3d truth(0.1234567, 0.7654321, -0.3333333);
  EXPECT_LE((qn.apply(truth, 0.0) - truth).cwiseAbs().maxCoeff(), 0.5 * q.quantum * (1 + 1e-9));
}

TEST(SensorNoise, BiasDriftsSlowlyAndStaysBounded) {
  NoiseParams p;
  p.bias_sd = 1.0 * kDeg;
  p.bias_tau = 30.0;
  // Many independent streams: the initial bias has s.d. bias_sd; over 0.1 s it barely changes
  // (increment s.d. = bias_sd * sqrt(1 - exp(-2*0.1/30)) = 0.08 deg); after 300 s (10 tau) it is
  // still distributed with s.d. bias_sd (stationary), not growing like a free random walk.
  const int streams = 2000;
  double sq0 = 0, sq_step = 0, sq_end = 0;
  const Eigen::Vector3d truth(0, 0, 0);
  for (int s = 0; s < streams; ++s) {
    SensorNoise n(p, site_seed(77, s));
    const double b0 = n.apply(truth, 0.0).y();
    const double b1 = n.apply(truth, 0.1).y();
    const double b_end = n.apply(truth, 300.0).y();
    sq0 += b0 * b0;
    sq_step += (b1 - b0) * (b1 - b0);
    sq_end += b_end * b_end;
  }
  EXPECT_NEAR(std::sqrt(sq0 / streams), 1.0 * kDeg, 0.05 * kDeg);
  EXPECT_NEAR(std::sqrt(sq_step / streams), 1.0 * kDeg * std::sqrt(1 - std::exp(-0.2 / 30.0)), 0.01 * kDeg);
  EXPECT_NEAR(std::sqrt(sq_end / streams), 1.0 * kDeg, 0.05 * kDeg);
}

TEST(SensorNoise, YawWalkLeavesTiltAlone) {
  NoiseParams p;
  p.yaw_walk = 1.0 * kDeg;
  SensorNoise n(p, 5);
  const Eigen::Vector3d truth(0.0, 0.3, 0.4);
  double last_yaw = 0;
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector3d r = n.apply(truth, 0.01 * k);
    EXPECT_EQ(r.y(), truth.y());
    EXPECT_EQ(r.z(), truth.z());
    last_yaw = r.x();
  }
  EXPECT_NE(last_yaw, 0.0);
}

TEST(SensorNoise, DropoutsHoldTheLastReading) {
  NoiseParams p;
  p.dropout_rate = 2.0;  // per second
  p.dropout_mean_s = 0.05;
  SensorNoise n(p, 2024);
  const int count = 100000;  // 1000 s at 100 Hz
  int held = 0, runs = 0;
  Eigen::Vector3d prev(0, 0, 0);
  bool prev_held = false;
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector3d truth(0.0, 0.0, 1e-5 * k);  // unique per sample
    const Eigen::Vector3d r = n.apply(truth, 0.01 * k);
    const bool is_held = r != truth;
    if (is_held) {
      EXPECT_EQ(r, prev);  // repeated, not invented
      ++held;
      if (!prev_held) ++runs;
    }
    prev = r;
    prev_held = is_held;
  }
  // Expected: 2 dropouts/s * 1000 s = 2000 runs (minus those starting during a run), each ~5 samples.
  EXPECT_NEAR(runs, 1800, 200);
  EXPECT_NEAR(static_cast<double>(held) / count, 2.0 * 0.05 / (1 + 2.0 * 0.05), 0.03);
}

TEST(SensorNoise, PitchStaysInRangeNearSingularity) {
  SensorNoise n(NoiseParams::white(3.0 * kDeg), 8);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d truth(0.2, 0.5 * kPi - 0.01, 0.1);
    const Eigen::Vector3d r = n.apply(truth, 0.01 * k);
    EXPECT_LE(std::abs(r.y()), 0.5 * kPi);
    EXPECT_GT(r.x(), -kPi);
    EXPECT_LE(r.x(), kPi);
    // The renormalised reading is the same orientation as the unnormalised noisy angles: check that it
    // is within a few noise s.d. of the truth as a rotation.
    EXPECT_LT(angle_between(ypr_to_quaternion(r), ypr_to_quaternion(truth)), 20.0 * kDeg);
  }
}

}  // namespace
}  // namespace imupose
