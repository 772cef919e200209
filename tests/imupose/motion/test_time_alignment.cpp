// Resampling and time-offset estimation by cross-correlation.
#include "imupose/motion/time_alignment.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imupose {
namespace {

// A gait-like signal: two harmonics of ~1 Hz with a slow amplitude change (so it is not periodic).
double signal(double t) {
  return 0.5 * std::sin(2 * kPi * 0.93 * t) * (1.0 + 0.3 * std::sin(0.4 * t)) +
         0.2 * std::sin(2 * kPi * 1.86 * t + 1);
}

TEST(TimeAlignment, ResampleLinear) {
  Eigen::VectorXd t(3);
  t << 0.0, 1.0, 3.0;
  Eigen::MatrixXd v(3, 2);
  v << 0, 10, 1, 20, 5, 0;
  Eigen::VectorXd q(5);
  q << -0.5, 0.0, 0.5, 2.0, 3.5;
  const Eigen::MatrixXd r = resample_linear(t, v, q);
  EXPECT_TRUE(std::isnan(r(0, 0)));
  EXPECT_DOUBLE_EQ(r(1, 0), 0.0);
  EXPECT_DOUBLE_EQ(r(2, 1), 15.0);
  EXPECT_DOUBLE_EQ(r(3, 0), 3.0);
  EXPECT_TRUE(std::isnan(r(4, 1)));
  Eigen::VectorXd bad(3);
  bad << 0.0, 1.0, 1.0;
  EXPECT_THROW((void)resample_linear(bad, v, q), InvalidArgument);
  EXPECT_THROW((void)resample_linear(t, v.topRows(2), q), InvalidArgument);
}

TEST(TimeAlignment, ResampleYprCrossesWrapSmoothly) {
  Eigen::VectorXd t(2);
  t << 0.0, 1.0;
  Eigen::MatrixX3d a(2, 3);
  a << 0.0, 0.2, kPi - 0.1, 0.0, 0.2, -kPi + 0.1;  // roll 174 deg -> -174 deg, 11.5 deg apart
  Eigen::VectorXd q(1);
  q << 0.5;
  const Eigen::MatrixX3d r = resample_ypr(t, a, q);
  EXPECT_NEAR(std::abs(r(0, 2)), kPi, 1e-9);  // halfway is 180 deg, not 0
  EXPECT_NEAR(r(0, 1), 0.2, 1e-9);
}

TEST(TimeAlignment, RecoversKnownOffsetWithinOneFrame) {
  const double fps = 30.0;
  const int frames = 300;  // 10 s of mocap
  Eigen::MatrixXd ref(frames, 1);
  for (int k = 0; k < frames; ++k) ref(k, 0) = signal(k / fps);
  for (double true_offset : {-1.37, 0.0, 0.52, 2.9}) {
    // The sensor log: 100 Hz with jitter, its own clock: log time = mocap time - offset + 1000 s,
    // starting 1 s into the take and ending 1 s before it ends.
    const int n = 800;
    Eigen::VectorXd lt(n);
    Eigen::MatrixXd lv(n, 1);
    for (int i = 0; i < n; ++i) {
      const double mocap_t = 1.0 + i * 0.01 + 0.002 * std::sin(1.7 * i);
      lt(i) = mocap_t - true_offset + 1000.0;
      lv(i, 0) = signal(mocap_t) + 0.01 * std::sin(37.0 * i);  // small "noise"
    }
    const TimeOffsetEstimate e = estimate_time_offset(ref, fps, 0.0, lt, lv, {5.0, 0.5});
    // mocap_time = log_time + offset  =>  offset = true_offset - 1000.
    EXPECT_NEAR(e.offset_s, true_offset - 1000.0, 1.0 / fps) << true_offset;
    EXPECT_NEAR(e.offset_s, true_offset - 1000.0, 0.3 / fps) << "sub-frame refinement " << true_offset;
    EXPECT_GT(e.correlation, 0.98);
    EXPECT_GT(e.overlap_frames, 200);
  }
}

TEST(TimeAlignment, ErrorsOnDegenerateInput) {
  Eigen::MatrixXd ref = Eigen::MatrixXd::Zero(50, 1);  // no variance anywhere
  Eigen::VectorXd lt = Eigen::VectorXd::LinSpaced(50, 0.0, 1.0);
  Eigen::MatrixXd lv = Eigen::MatrixXd::Ones(50, 1);
  EXPECT_THROW((void)estimate_time_offset(ref, 50.0, 0.0, lt, lv), InvalidArgument);
  EXPECT_THROW((void)estimate_time_offset(ref, 0.0, 0.0, lt, lv), InvalidArgument);
  EXPECT_THROW((void)estimate_time_offset(ref, 50.0, 0.0, lt, Eigen::MatrixXd::Ones(50, 2)), InvalidArgument);
}

}  // namespace
}  // namespace imupose
