// Per-frame cost of the sensor path the daemon runs (features from yaw/pitch/roll or quaternions, 4
// sites), of the noise model used when synthesising training data, and of the time-offset search.
#include <benchmark/benchmark.h>

#include "imupose/core/orientation.hpp"
#include "imupose/motion/sensor_features.hpp"
#include "imupose/motion/sensor_noise.hpp"
#include "imupose/motion/time_alignment.hpp"

namespace {

Eigen::Matrix3Xd frame_ypr() {
  Eigen::Matrix3Xd ypr(3, 4);
  ypr << 0.1, -2.0, 1.2, 0.4,  //
      0.3, 1.4, 1.5, -0.2,     //
      -2.9, 0.7, 3.0, 1.6;
  return ypr;
}

void BM_FeaturesPitchRoll(benchmark::State& state) {
  const imupose::SensorFeatures f(imupose::FeatureRepresentation::kPitchRoll, 4);
  const Eigen::Matrix3Xd ypr = frame_ypr();
  Eigen::VectorXd x(f.dimension());
  for (auto _ : state) {
    f.compute(ypr, x);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_FeaturesPitchRoll);

void BM_FeaturesGravity(benchmark::State& state) {
  const imupose::SensorFeatures f(imupose::FeatureRepresentation::kGravity, 4);
  const Eigen::Matrix3Xd ypr = frame_ypr();
  Eigen::VectorXd x(f.dimension());
  for (auto _ : state) {
    f.compute(ypr, x);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_FeaturesGravity);

void BM_FeaturesGravityFromQuaternions(benchmark::State& state) {
  const imupose::SensorFeatures f(imupose::FeatureRepresentation::kGravity, 4);
  const Eigen::Matrix3Xd ypr = frame_ypr();
  Eigen::Quaterniond q[4];
  for (int s = 0; s < 4; ++s) q[s] = imupose::ypr_to_quaternion(Eigen::Vector3d(ypr.col(s)));
  Eigen::VectorXd x(f.dimension());
  for (auto _ : state) {
    f.compute(q, x);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_FeaturesGravityFromQuaternions);

void BM_QuaternionToYpr(benchmark::State& state) {
  const Eigen::Quaterniond q = imupose::ypr_to_quaternion(Eigen::Vector3d(0.3, 0.8, -1.1));
  for (auto _ : state) benchmark::DoNotOptimize(imupose::quaternion_to_ypr(q));
}
BENCHMARK(BM_QuaternionToYpr);

void BM_NoiseDefault(benchmark::State& state) {
  imupose::SensorNoise n(imupose::NoiseParams::defaults(), 1);
  const Eigen::Vector3d ypr(0.1, 0.2, 0.3);
  double t = 0;
  for (auto _ : state) {
    t += 0.01;
    benchmark::DoNotOptimize(n.apply(ypr, t));
  }
}
BENCHMARK(BM_NoiseDefault);

// A 10 s take at 30 fps against a 100 Hz log, +-5 s searched.
void BM_TimeOffset(benchmark::State& state) {
  Eigen::MatrixXd ref(300, 3);
  for (int k = 0; k < 300; ++k)
    for (int c = 0; c < 3; ++c) ref(k, c) = std::sin(0.2 * k + c) + 0.3 * std::sin(0.05 * k * (c + 1));
  Eigen::VectorXd lt(900);
  Eigen::MatrixXd lv(900, 3);
  for (int i = 0; i < 900; ++i) {
    lt(i) = 0.5 + 0.01 * i;
    for (int c = 0; c < 3; ++c) {
      const double k = (lt(i) + 0.2) * 30.0;
      lv(i, c) = std::sin(0.2 * k + c) + 0.3 * std::sin(0.05 * k * (c + 1));
    }
  }
  for (auto _ : state)
    benchmark::DoNotOptimize(imupose::estimate_time_offset(ref, 30.0, 0.0, lt, lv, {5.0, 0.5}));
}
BENCHMARK(BM_TimeOffset)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
