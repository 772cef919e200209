// Mounting calibration: a sensor is never strapped on exactly as the model's virtual sensor was. While
// the wearer holds a reference pose for N seconds, each site's measured orientation R_m is averaged;
// the mounting offset is the sensor-frame rotation R_off = R_m^T * R_ref that turns it into the
// reference orientation R_ref the model expects in that pose, and every later reading is corrected as
// R = R_meas * R_off (a right factor: it is fixed to the sensor, like the strap).
//
// Heading is arbitrary (it depends on where the wearer faces and on the sensor's magnetic reference):
// R_ref = Rz(psi) Ry(pitch_ref) Rx(roll_ref) with psi unknown. One held pose cannot tell a strap
// rotation about the world vertical (in that pose) from heading, so psi is chosen to give the smallest
// offset (closed form, see calibration.cpp). Hence: in the reference pose the corrected pitch/roll equal
// the reference exactly; a strap tilt about any horizontal axis of the pose is recovered exactly; a
// strap twist about the pose's vertical axis is not observable from one pose and is left uncorrected. The
// average of the samples is the normalised sum of sign-aligned quaternions (the chordal L2 mean, Hartley et
// al. 2013), adequate for the small spread of a held pose.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace imupose::server {

class MountingCalibration {
 public:
  /// `reference_ypr`: 3 x sites, the orientation each site should report in the reference pose.
  explicit MountingCalibration(const Eigen::Ref<const Eigen::Matrix3Xd>& reference_ypr);

  /// Starts collecting for duration_us from `now` (restarts if already running).
  void start(std::int64_t now, std::int64_t duration_us) noexcept;
  /// Abandons a running calibration (offsets unchanged).
  void cancel() noexcept { active_ = false; }
  [[nodiscard]] bool active() const noexcept { return active_; }
  /// Adds the raw orientations of one frame (only sites whose bit is clear in `skip_mask`). Returns true
  /// when this sample completed the calibration: then the new offsets are in effect (if every site got
  /// at least one sample; otherwise `last_error()` says which did not and the old offsets stay).
  bool add(std::int64_t now, const Eigen::Ref<const Eigen::Matrix3Xd>& ypr, std::uint32_t skip_mask) noexcept;

  /// Applies the offsets: out.col(s) = ypr(R(in.col(s)) * R_off(s)). In-place allowed. noexcept, no alloc.
  void apply(const Eigen::Ref<const Eigen::Matrix3Xd>& in, Eigen::Ref<Eigen::Matrix3Xd> out) const noexcept;

  [[nodiscard]] bool calibrated() const noexcept { return calibrated_; }
  [[nodiscard]] int sites() const noexcept { return static_cast<int>(offsets_.size()); }
  [[nodiscard]] const Eigen::Quaterniond& offset(int site) const {
    return offsets_.at(static_cast<std::size_t>(site));
  }
  /// Sets the offsets directly (loaded from a file). Throws InvalidArgument on a size mismatch.
  void set_offsets(const std::vector<Eigen::Quaterniond>& offsets);
  /// Per-site sample counts of the last (or running) calibration.
  [[nodiscard]] const std::vector<int>& sample_counts() const noexcept { return counts_; }
  [[nodiscard]] const std::string& last_error() const noexcept { return error_; }

  /// Persists (atomically) / loads offsets (YAML through io::YamlReader: sites, quaternions w x y z). load()
  /// throws FormatError naming the file and key; the site list must match.
  void save(const std::string& path, const std::vector<std::string>& sites) const;
  void load(const std::string& path, const std::vector<std::string>& sites);

 private:
  Eigen::Matrix3Xd reference_;
  std::vector<Eigen::Quaterniond> offsets_;
  std::vector<Eigen::Vector4d> sum_;  // quaternion coefficient sums (x, y, z, w)
  std::vector<int> counts_;
  std::int64_t end_ = 0;
  bool active_ = false;
  bool calibrated_ = false;
  std::string error_;
};

}  // namespace imupose::server
