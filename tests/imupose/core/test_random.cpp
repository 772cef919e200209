// The reproducible random streams (core/detail/random.hpp). The sensor-noise stream feeds the shipped
// demo model and the study, the GP restarts stream the trained hyperparameters: the values below were
// printed by the generators before they shared one Box-Muller transform, and pin them bit for bit so a
// later change to either source, the uniforms or the transform cannot alter a result silently.
#include "imupose/core/detail/random.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <vector>

#include "imupose/motion/sensor_noise.hpp"

namespace imupose::detail {
namespace {

TEST(SplitMix64, PinnedValue) {
  std::uint64_t x = 3;
  EXPECT_EQ(splitmix64(x), 0x1d0b14e4db018fedULL);
  EXPECT_EQ(x, 3 + 0x9E3779B97F4A7C15ULL);
  EXPECT_EQ(site_seed(5, 2), 0xe9b7b8175c25d135ULL);
}

TEST(Uniforms, RangesAndEnds) {
  EXPECT_EQ(uniform_below_one(0), 0.0);
  EXPECT_LT(uniform_below_one(~0ULL), 1.0);
  EXPECT_EQ(uniform_above_zero(0), 0x1.0p-54);
  EXPECT_EQ(uniform_above_zero(1ULL << 11U), 0x1.8p-53);
  EXPECT_EQ(uniform_above_zero(~0ULL), 1.0);  // the midpoint 1 - 2^-54 rounds to even
}

TEST(BoxMuller, IsTheTextbookTransform) {
  const NormalPair n = box_muller(0.25, 0.125);  // angle π/4: cos = sin
  const double r = std::sqrt(-2.0 * std::log(0.25));
  EXPECT_DOUBLE_EQ(n.cosine, r * std::sqrt(0.5));
  EXPECT_DOUBLE_EQ(n.sine, r * std::sqrt(0.5));
  EXPECT_EQ(box_muller(1.0, 0.3).cosine, 0.0);  // u1 = 1: radius 0
}

TEST(Xoshiro256Normals, SensorNoiseStreamIsPinned) {
  Xoshiro256Normals r(1);
  EXPECT_EQ(r.next(), 0xb3f2af6d0fc710c5ULL);
  EXPECT_EQ(r.next(), 0x853b559647364ceaULL);
  r.reseed(1);
  const std::vector<double> want1{-0x1.8b93b94e8cc62p+0, -0x1.989b7b0416aa5p-3, -0x1.037e69664d113p+0,
                                  0x1.a618a72b38c74p-1, 0x1.eaa5ec6ca9a27p-1};
  for (const double w : want1) EXPECT_EQ(r.normal(), w);
  EXPECT_EQ(r.uniform(), 0x1.23004ef8df51p-4);  // the spare is consumed: the 5th normal was a cosine

  Xoshiro256Normals s(7);
  EXPECT_EQ(s.next(), 0xb358faf74ef9765aULL);
  EXPECT_EQ(s.next(), 0x475c3d964f482cd2ULL);
  s.reseed(7);  // reseeding also drops a cached spare
  const std::vector<double> want7{-0x1.1db8771102afbp-2, 0x1.8718dde10cb6dp+0, 0x1.e6573bcb6ffe2p+0,
                                  -0x1.d045dbf997373p-3, 0x1.117279b9c2ee5p+1};
  for (const double w : want7) EXPECT_EQ(s.normal(), w);
  EXPECT_EQ(s.uniform(), 0x1.f1ae5852bd8bp-5);
}

TEST(Xoshiro256Normals, SensorNoiseReadingsArePinned) {
  SensorNoise noise(NoiseParams::defaults(), site_seed(2026, 3));
  const Eigen::Vector3d want[] = {
      {0x1.bd5fe0337b628p-4, 0x1.9c7d5e3c02184p-3, -0x1.2e0a29b740fabp-2},
      {0x1.f7fec7e1801e8p-4, 0x1.8b551a6cfa771p-3, -0x1.3b9f5f65d1afap-2},
      {0x1.08dd96cc05c82p-3, 0x1.79d155344d57ep-3, -0x1.1a615c04b2e75p-2},
      {0x1.308ab39ac76cep-4, 0x1.a62404607662ep-3, -0x1.3d0d650c67a7bp-2},
  };
  for (int i = 0; i < 4; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(noise.apply(Eigen::Vector3d(0.1, 0.2, -0.3), i / 60.0), want[i]);
  }
}

TEST(SplitMix64Normals, GpRestartsStreamIsPinned) {
  SplitMix64Normals a(1);
  for (const double w : {0x1.81a9f7ca74fe9p-1, -0x1.32453970760d7p+0, 0x1.0e41ed6cabfdep-1,
                         -0x1.01f150955aef9p-2, -0x1.1e9279e863fa3p-1})
    EXPECT_EQ(a.next(), w);
  SplitMix64Normals b(42);
  for (const double w : {-0x1.e332c51d9beefp-1, 0x1.20f1e7d53bbeap-2, 0x1.9efa4a6f3861bp-1,
                         0x1.9dbf5d7547685p-2, 0x1.0c593fdf461a5p+0})
    EXPECT_EQ(b.next(), w);
}

}  // namespace
}  // namespace imupose::detail
