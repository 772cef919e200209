// Noise model of a consumer orientation sensor, applied to the virtual sensors' yaw/pitch/roll so that
// training and evaluation see readings like a real BNO08x's (paper Section 3: the virtual sensor data
// are corrupted with noise). Reproducible: a fixed seed gives the same noise on every platform
// (xoshiro256** and Box-Muller, core/detail/random.hpp; std::normal_distribution is
// implementation-defined).
//
// Per sample, in this order:
//  1. bias: pitch and roll carry a slowly drifting bias b, a random walk with a long time constant tau
//     (an Ornstein-Uhlenbeck process, discretised exactly: b <- a*b + sqrt(1-a^2)*bias_sd*n,
//     a = exp(-dt/tau)); tilt is gravity-referenced in a real fusion filter, so its error stays bounded
//     (stationary s.d. bias_sd), whereas yaw of a magnetometer-free "game" rotation vector drifts
//     without bound: yaw gets a pure random walk of yaw_walk rad/sqrt(s).
//  2. white noise: independent N(0, white_sd^2) added to each of yaw, pitch and roll (so `white:1` is
//     exactly "1 deg white noise on pitch and roll", the noise of the reference evaluation run,
//     docs/results/white1/).
//     A pitch pushed past +-90 deg is renormalised to the equivalent (yaw+pi, pi-pitch, roll+pi).
//  3. quantisation: every angle rounded to a multiple of `quantum` (the BNO08x reports 0.01 deg).
//  4. dropouts: a dropout starts with probability dropout_rate*dt per sample and lasts an exponential
//     time of mean dropout_mean_s; meanwhile the last delivered reading is repeated (held), as a daemon
//     holding its last sample would deliver it.
//
// Defaults (NoiseParams::defaults()), close to a BNO08x rotation vector, whose data sheet gives ~2 deg
// dynamic orientation error and ~0.5 deg/min heading drift for the game rotation vector:
//   white_sd 0.7 deg, bias_sd 1.0 deg, bias_tau 30 s  -> 1.22 deg r.m.s. per tilt angle
//     (a 3-axis error of about sqrt(3) * 1.22 = 2.1 deg),
//   yaw_walk 0.065 deg/sqrt(s) (0.5 deg after 60 s), quantum 0.01 deg,
//   dropout_rate 0.2 /s with mean 30 ms (about 0.6 % of samples held).
#pragma once

#include "imupose/core/detail/random.hpp"
#include "imupose/core/error.hpp"
#include "imupose/core/orientation.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

namespace imupose {

/// Noise parameters; angles in radians, times in seconds. All zero = no noise.
struct NoiseParams {
  double white_sd = 0.0;        ///< s.d. of white noise on each of yaw, pitch, roll [rad]
  double bias_sd = 0.0;         ///< stationary s.d. of the drifting pitch/roll bias [rad]
  double bias_tau = 30.0;       ///< correlation time of that bias [s] (> 0)
  double yaw_walk = 0.0;        ///< yaw random-walk intensity [rad/sqrt(s)]
  double quantum = 0.0;         ///< output resolution [rad]; 0 = none
  double dropout_rate = 0.0;    ///< dropouts started per second
  double dropout_mean_s = 0.0;  ///< mean dropout duration [s]

  [[nodiscard]] static NoiseParams none() noexcept { return {}; }
  /// The documented BNO08x-like defaults (file comment).
  [[nodiscard]] static NoiseParams defaults() noexcept {
    constexpr double kDeg = kPi / 180.0;
    NoiseParams p;
    p.white_sd = 0.7 * kDeg;
    p.bias_sd = 1.0 * kDeg;
    p.bias_tau = 30.0;
    p.yaw_walk = 0.065 * kDeg;
    p.quantum = 0.01 * kDeg;
    p.dropout_rate = 0.2;
    p.dropout_mean_s = 0.03;
    return p;
  }
  /// White noise only, s.d. `sd_rad` on each angle.
  [[nodiscard]] static NoiseParams white(double sd_rad) noexcept {
    NoiseParams p;
    p.white_sd = sd_rad;
    return p;
  }
  [[nodiscard]] bool is_none() const noexcept {
    return white_sd == 0.0 && bias_sd == 0.0 && yaw_walk == 0.0 && quantum == 0.0 && dropout_rate == 0.0;
  }

  /// Throws InvalidArgument naming the first bad field (negative, non-finite, tau <= 0).
  void validate() const {
    auto check = [](double v, const char* name) {
      if (!std::isfinite(v) || v < 0.0)
        throw InvalidArgument(std::string("noise parameter '") + name + "' must be finite and >= 0, got " +
                              std::to_string(v));
    };
    check(white_sd, "white_sd");
    check(bias_sd, "bias_sd");
    check(bias_tau, "bias_tau");
    check(yaw_walk, "yaw_walk");
    check(quantum, "quantum");
    check(dropout_rate, "dropout_rate");
    check(dropout_mean_s, "dropout_mean_s");
    if (bias_tau <= 0.0) throw InvalidArgument("noise parameter 'bias_tau' must be > 0");
    if (dropout_rate > 0.0 && dropout_mean_s <= 0.0)
      throw InvalidArgument("noise parameter 'dropout_mean_s' must be > 0 when dropout_rate > 0");
  }
};

/// Parses the presets "none", "default" and "white:DEG" (DEG in degrees, finite, >= 0). Returns nullopt
/// for anything else that does not start with "white:" (the caller may treat it as a YAML file path,
/// see the io library, io/noise_yaml.hpp); throws InvalidArgument for a malformed "white:" value.
[[nodiscard]] inline std::optional<NoiseParams> parse_noise_preset(std::string_view spec) {
  if (spec == "none") return NoiseParams::none();
  if (spec == "default") return NoiseParams::defaults();
  constexpr std::string_view kWhite = "white:";
  if (spec.substr(0, kWhite.size()) == kWhite) {
    const std::string value(spec.substr(kWhite.size()));
    char* end = nullptr;
    const double deg = value.empty() ? std::nan("") : std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(deg) || deg < 0.0)
      throw InvalidArgument("noise preset '" + std::string(spec) +
                            "': expected white:DEG with DEG a number of degrees >= 0");
    return NoiseParams::white(deg * kPi / 180.0);
  }
  return std::nullopt;
}

/// Seed for site `site` derived from a run's seed, so sites get independent noise streams.
[[nodiscard]] constexpr std::uint64_t site_seed(std::uint64_t seed, int site) noexcept {
  std::uint64_t x = seed ^ (0xD1B54A32D192ED03ULL * (static_cast<std::uint64_t>(site) + 1));
  return detail::splitmix64(x);
}

/// Noise for one sensor's stream of readings. apply() is noexcept and allocation-free.
class SensorNoise {
 public:
  /// Throws InvalidArgument for invalid parameters.
  SensorNoise(const NoiseParams& params, std::uint64_t seed) : params_(params), rng_(seed) {
    params_.validate();
    reset(seed);
  }

  /// Restarts the stream (new bias draw, no dropout in progress).
  void reset(std::uint64_t seed) noexcept {
    rng_.reseed(seed);
    bias_pitch_ = params_.bias_sd * rng_.normal();
    bias_roll_ = params_.bias_sd * rng_.normal();
    yaw_offset_ = 0.0;
    last_t_ = 0.0;
    started_ = false;
    dropout_left_ = 0.0;
    held_.setZero();
  }

  /// Noisy reading of the true yaw/pitch/roll `ypr` [rad] at time `t` [s] (non-decreasing within a
  /// stream). The first call starts the stream (dt = 0).
  [[nodiscard]] Eigen::Vector3d apply(const Eigen::Vector3d& ypr, double t) noexcept {
    const double dt = started_ ? std::max(0.0, t - last_t_) : 0.0;
    last_t_ = t;
    const bool first = !started_;
    started_ = true;

    if (dt > 0.0) {
      const double a = std::exp(-dt / params_.bias_tau);
      const double innovation = params_.bias_sd * std::sqrt(std::max(0.0, 1.0 - a * a));
      bias_pitch_ = a * bias_pitch_ + innovation * rng_.normal();
      bias_roll_ = a * bias_roll_ + innovation * rng_.normal();
      yaw_offset_ += params_.yaw_walk * std::sqrt(dt) * rng_.normal();
    }
    Eigen::Vector3d out(ypr.x() + yaw_offset_, ypr.y() + bias_pitch_, ypr.z() + bias_roll_);
    if (params_.white_sd > 0.0) {
      out.x() += params_.white_sd * rng_.normal();
      out.y() += params_.white_sd * rng_.normal();
      out.z() += params_.white_sd * rng_.normal();
    }
    out = normalise(out);
    if (params_.quantum > 0.0) {
      for (int i = 0; i < 3; ++i) out(i) = std::round(out(i) / params_.quantum) * params_.quantum;
      // Rounding keeps pitch within +-pi/2 only if pi/2 is a multiple of the quantum (true for 0.01
      // deg); renormalise so any quantum yields a valid reading.
      out = normalise(out);
    }

    if (params_.dropout_rate > 0.0 && !first) {
      if (dropout_left_ > 0.0) {
        dropout_left_ -= dt;
        if (dropout_left_ > 0.0) return held_;
      } else if (rng_.uniform() < params_.dropout_rate * dt) {
        // Exponential duration; this sample is the first one lost.
        dropout_left_ = -params_.dropout_mean_s * std::log(1.0 - rng_.uniform());
        if (dropout_left_ > 0.0) return held_;
      }
    }
    held_ = out;
    return out;
  }

  [[nodiscard]] const NoiseParams& params() const noexcept { return params_; }

 private:
  /// Yaw, roll to (-pi, pi], pitch to [-pi/2, pi/2] (same orientation).
  static Eigen::Vector3d normalise(Eigen::Vector3d a) noexcept {
    double pitch = std::remainder(a.y(), 2.0 * kPi);  // [-pi, pi]
    double yaw = a.x(), roll = a.z();
    if (pitch > 0.5 * kPi || pitch < -0.5 * kPi) {
      pitch = (pitch > 0 ? kPi : -kPi) - pitch;
      yaw += kPi;
      roll += kPi;
    }
    auto wrap = [](double v) {
      double w = std::remainder(v, 2.0 * kPi);
      return w <= -kPi ? w + 2.0 * kPi : w;
    };
    return {wrap(yaw), pitch, wrap(roll)};
  }

  NoiseParams params_;
  detail::Xoshiro256Normals rng_;
  double bias_pitch_ = 0.0;
  double bias_roll_ = 0.0;
  double yaw_offset_ = 0.0;
  double last_t_ = 0.0;
  bool started_ = false;
  double dropout_left_ = 0.0;
  Eigen::Vector3d held_ = Eigen::Vector3d::Zero();
};

}  // namespace imupose
