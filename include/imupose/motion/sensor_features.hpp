// The learning input x (paper Section 2.1: x = the sensors' pitch and roll, yaw discarded) computed from
// per-site yaw/pitch/roll readings, identically in training (posesynth, the dataset builder) and in the
// daemon (poseserver, per frame, noexcept and allocation-free).
//
// Two representations, a named model option ("pitch_roll" | "gravity") recorded in the model file:
//  - "pitch_roll": the paper's 2 values per site, [pitch, roll] in radians.
//  - "gravity": the direction of gravity in the sensor frame, a unit 3-vector [gx, gy, gz] per site
//    (orientation.hpp: gravity_in_sensor). It carries exactly the information of (pitch, roll) but is a
//    smooth function of the orientation everywhere. A limb hanging along the sensor's x axis is at pitch
//    +-90 deg, where roll is undefined and jumps by up to 180 deg for a tiny motion; the gravity vector
//    does not. (On the real recordings 2-5 % of Bandai and 15-18 % of CMU forearm frames are near that
//    singularity: too many to ignore.)
//
// Roll wrap-around (pitch_roll only). Roll lives on a circle; a plain (-pi, pi] wrap puts a 2*pi jump
// where the roll crosses +-180 deg. We do NOT unwrap over time: a time-unwrapped roll depends on where
// a stream started and accumulates multiples of 2*pi whenever the orientation passes near the pitch
// singularity, so the daemon could never reproduce the training values. Instead each site has a fixed
// roll centre c (default 0) and the feature is c + wrap(roll - c), in (c - pi, c + pi]: stateless, the
// same in training and at run time, with the cut placed opposite the centre, where the data are not.
// The virtual sensors' default mounting (virtual_sensor.hpp) puts a sensor's rest-pose roll near 0, and
// the daemon's mounting calibration maps real sensors to that mounting, so c = 0 suits them;
// estimate_roll_centres() gives the circular mean for other mountings (store it with the model).
// The gravity representation needs none of this and is the recommended one for the daemon.
#pragma once

#include "imupose/core/error.hpp"
#include "imupose/core/orientation.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <string>
#include <string_view>
#include <vector>

namespace imupose {

enum class FeatureRepresentation { kPitchRoll, kGravity };

/// "pitch_roll" or "gravity": the name stored in model metadata and accepted on command lines.
[[nodiscard]] inline std::string_view representation_name(FeatureRepresentation rep) noexcept {
  return rep == FeatureRepresentation::kGravity ? "gravity" : "pitch_roll";
}

/// Parses "pitch_roll" or "gravity"; throws InvalidArgument naming the accepted values otherwise.
[[nodiscard]] inline FeatureRepresentation parse_feature_representation(std::string_view name) {
  if (name == "pitch_roll") return FeatureRepresentation::kPitchRoll;
  if (name == "gravity") return FeatureRepresentation::kGravity;
  throw InvalidArgument("unknown sensor feature representation '" + std::string(name) +
                        "' (expected 'pitch_roll' or 'gravity')");
}

/// Number of features one site contributes: 2 (pitch, roll) or 3 (gravity vector).
[[nodiscard]] constexpr int features_per_site(FeatureRepresentation rep) noexcept {
  return rep == FeatureRepresentation::kGravity ? 3 : 2;
}

/// Feature names in x order: "<site>.pitch", "<site>.roll" or "<site>.gx", "<site>.gy", "<site>.gz".
[[nodiscard]] inline std::vector<std::string> feature_names(const std::vector<std::string>& sites,
                                                            FeatureRepresentation rep) {
  std::vector<std::string> names;
  names.reserve(sites.size() * static_cast<std::size_t>(features_per_site(rep)));
  for (const std::string& s : sites) {
    if (rep == FeatureRepresentation::kGravity) {
      names.push_back(s + ".gx");
      names.push_back(s + ".gy");
      names.push_back(s + ".gz");
    } else {
      names.push_back(s + ".pitch");
      names.push_back(s + ".roll");
    }
  }
  return names;
}

namespace detail {
/// a wrapped to (centre - pi, centre + pi].
[[nodiscard]] inline double wrap_around(double a, double centre) noexcept {
  double w = std::remainder(a - centre, 2.0 * kPi);  // [-pi, pi]
  if (w <= -kPi) w += 2.0 * kPi;
  return centre + w;
}
}  // namespace detail

/// Computes x from per-site orientations. Construct once (allocates); compute() is noexcept and
/// allocation-free, for the daemon's per-frame path.
class SensorFeatures {
 public:
  SensorFeatures(FeatureRepresentation rep, int n_sites)
      : rep_(rep), n_sites_(n_sites), roll_centres_(Eigen::VectorXd::Zero(n_sites < 0 ? 0 : n_sites)) {
    if (n_sites <= 0)
      throw InvalidArgument("SensorFeatures: need at least one site, got " + std::to_string(n_sites));
  }

  /// Roll centres per site [rad] (pitch_roll only; see the file comment). Throws on a size mismatch.
  void set_roll_centres(const Eigen::Ref<const Eigen::VectorXd>& centres) {
    if (centres.size() != n_sites_)
      throw InvalidArgument("SensorFeatures: " + std::to_string(centres.size()) + " roll centres for " +
                            std::to_string(n_sites_) + " sites");
    if (!centres.allFinite()) throw InvalidArgument("SensorFeatures: roll centres must be finite");
    roll_centres_ = centres;
  }
  [[nodiscard]] const Eigen::VectorXd& roll_centres() const noexcept { return roll_centres_; }
  [[nodiscard]] FeatureRepresentation representation() const noexcept { return rep_; }
  [[nodiscard]] int sites() const noexcept { return n_sites_; }
  [[nodiscard]] int dimension() const noexcept { return n_sites_ * features_per_site(rep_); }

  /// ypr: 3 x sites() (column s = yaw, pitch, roll of site s, radians); x: dimension() values.
  /// Sizes are the caller's contract (checked by assertions in debug builds only).
  void compute(const Eigen::Ref<const Eigen::Matrix3Xd>& ypr, Eigen::Ref<Eigen::VectorXd> x) const noexcept {
    eigen_assert(ypr.cols() == n_sites_ && x.size() == dimension());
    for (int s = 0; s < n_sites_; ++s) {
      const Eigen::Vector3d a = ypr.col(s);
      if (rep_ == FeatureRepresentation::kGravity) {
        x.segment<3>(3 * s) = gravity_in_sensor(a);
      } else {
        x(2 * s) = a.y();
        x(2 * s + 1) = detail::wrap_around(a.z(), roll_centres_(s));
      }
    }
  }

  /// Same from unit quaternions (sensor -> world), one per site, e.g. a HID rotation-vector report.
  void compute(const Eigen::Quaterniond* q, Eigen::Ref<Eigen::VectorXd> x) const noexcept {
    eigen_assert(x.size() == dimension());
    for (int s = 0; s < n_sites_; ++s) {
      if (rep_ == FeatureRepresentation::kGravity) {
        x.segment<3>(3 * s) = gravity_in_sensor(q[s]);
      } else {
        const Eigen::Vector3d a = quaternion_to_ypr(q[s]);
        x(2 * s) = a.y();
        x(2 * s + 1) = detail::wrap_around(a.z(), roll_centres_(s));
      }
    }
  }

  /// A whole sequence (training): ypr_per_site[s] is frames x 3 (yaw, pitch, roll); returns frames x
  /// dimension(), row k computed exactly as compute() would for frame k.
  [[nodiscard]] Eigen::MatrixXd sequence(const std::vector<Eigen::MatrixX3d>& ypr_per_site) const {
    if (static_cast<int>(ypr_per_site.size()) != n_sites_)
      throw InvalidArgument("SensorFeatures::sequence: " + std::to_string(ypr_per_site.size()) +
                            " site tracks for " + std::to_string(n_sites_) + " sites");
    const Eigen::Index frames = ypr_per_site.empty() ? 0 : ypr_per_site.front().rows();
    for (const auto& t : ypr_per_site)
      if (t.rows() != frames) throw InvalidArgument("SensorFeatures::sequence: site tracks differ in length");
    Eigen::MatrixXd out(frames, dimension());
    Eigen::Matrix3Xd frame(3, n_sites_);
    Eigen::VectorXd x(dimension());
    for (Eigen::Index k = 0; k < frames; ++k) {
      for (int s = 0; s < n_sites_; ++s)
        frame.col(s) = ypr_per_site[static_cast<std::size_t>(s)].row(k).transpose();
      compute(frame, x);
      out.row(k) = x.transpose();
    }
    return out;
  }

 private:
  FeatureRepresentation rep_;
  int n_sites_;
  Eigen::VectorXd roll_centres_;
};

/// Circular mean of the roll of each site over all frames (for SensorFeatures::set_roll_centres):
/// ypr_per_site[s] is frames x 3. A site with no frames, or with rolls spread evenly around the
/// circle, gets centre 0.
[[nodiscard]] inline Eigen::VectorXd estimate_roll_centres(
    const std::vector<Eigen::MatrixX3d>& ypr_per_site) {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(ypr_per_site.size()));
  for (std::size_t s = 0; s < ypr_per_site.size(); ++s) {
    const auto roll = ypr_per_site[s].col(2);
    const double sx = roll.array().cos().sum(), sy = roll.array().sin().sum();
    if (std::hypot(sx, sy) > 1e-9 * static_cast<double>(roll.size()))
      c(static_cast<Eigen::Index>(s)) = std::atan2(sy, sx);
  }
  return c;
}

}  // namespace imupose
