// Reproducible random numbers: the same seed gives the same numbers on every platform, which
// std::normal_distribution (implementation-defined) does not. Two streams draw from here:
//
//   sensor noise  (motion/sensor_noise.hpp)  Xoshiro256Normals: xoshiro256** bits (Blackman & Vigna
//                 2018), uniforms in [0, 1), both Box-Muller branches (the sine one is kept for the next
//                 call). It corrupts the virtual sensors of the shipped demo model and of the study.
//   GP restarts   (learn/gp_training.hpp)    SplitMix64Normals: splitmix64 bits (Steele, Lea & Flood
//                 2014), uniforms in (0, 1], the cosine branch only. It perturbs the CG restarts.
//
// Both turn uniforms into normals through the one box_muller() below. Their bit sources and the way
// they use the two branches differ and stay as they are: unifying them would change every number
// either stream has produced (the demo model would not regenerate byte-identical, trained
// hyperparameters with restarts would move). tests/imupose/core/test_random.cpp pins values of both.
#pragma once

#include <cmath>
#include <cstdint>

#include "imupose/core/angles.hpp"

namespace imupose::detail {

/// splitmix64: advances `x` by the golden-ratio increment and returns the mixed value. Seeds
/// xoshiro256**, derives per-site seeds (site_seed), and is the GP restarts stream's bit source.
[[nodiscard]] constexpr std::uint64_t splitmix64(std::uint64_t& x) noexcept {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

/// The top 53 bits of `bits` as a double in [0, 1).
[[nodiscard]] constexpr double uniform_below_one(std::uint64_t bits) noexcept {
  return static_cast<double>(bits >> 11U) * 0x1.0p-53;
}

/// The top 53 bits of `bits` as a double in (0, 1]: the midpoints of the 2^53 cells, never 0 (a finite
/// logarithm). Midpoints above 1/2 need a 54th bit and round to even, so the top cell gives exactly 1.
[[nodiscard]] constexpr double uniform_above_zero(std::uint64_t bits) noexcept {
  return (static_cast<double>(bits >> 11U) + 0.5) * 0x1.0p-53;
}

/// Two independent standard normals from two uniforms (Box & Muller 1958), u1 in (0, 1] so that the
/// logarithm is finite: r = sqrt(-2 ln u1), (r cos 2πu2, r sin 2πu2).
struct NormalPair {
  double cosine;
  double sine;
};
[[nodiscard]] inline NormalPair box_muller(double u1, double u2) noexcept {
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * kPi * u2;
  return {r * std::cos(angle), r * std::sin(angle)};
}

/// xoshiro256** seeded through splitmix64, with uniforms and normals: the sensor-noise stream.
class Xoshiro256Normals {
 public:
  explicit Xoshiro256Normals(std::uint64_t seed) noexcept { reseed(seed); }
  void reseed(std::uint64_t seed) noexcept {
    for (auto& w : s_) w = splitmix64(seed);
    has_spare_ = false;
  }
  /// Next 64 random bits.
  std::uint64_t next() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17U;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform in [0, 1).
  double uniform() noexcept { return uniform_below_one(next()); }
  /// Standard normal: a Box-Muller pair per two uniforms, the sine branch returned by the next call.
  double normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]: log() finite
    const double u2 = uniform();
    const NormalPair n = box_muller(u1, u2);
    spare_ = n.sine;
    has_spare_ = true;
    return n.cosine;
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4]{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// Standard normals from a splitmix64 counter started at seed·φ + 1 (φ = 0x9E3779B97F4A7C15): the GP
/// restarts stream. Each normal takes two draws and uses the cosine branch only.
class SplitMix64Normals {
 public:
  explicit SplitMix64Normals(std::uint64_t seed) noexcept : state_(seed * 0x9E3779B97F4A7C15ULL + 1) {}
  double next() noexcept {
    const double u1 = uniform_above_zero(splitmix64(state_));
    const double u2 = uniform_above_zero(splitmix64(state_));
    return box_muller(u1, u2).cosine;
  }

 private:
  std::uint64_t state_;
};

}  // namespace imupose::detail
