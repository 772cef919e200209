#include "server/calibration.hpp"

#include <cmath>
#include <sstream>

#include "imupose/core/error.hpp"
#include "imupose/core/orientation.hpp"
#include "io/atomic_file.hpp"
#include "io/yaml_reader.hpp"

namespace imupose::server {

MountingCalibration::MountingCalibration(const Eigen::Ref<const Eigen::Matrix3Xd>& reference_ypr)
    : reference_(reference_ypr) {
  const auto n = static_cast<std::size_t>(reference_ypr.cols());
  if (n == 0) throw InvalidArgument("MountingCalibration: no sites");
  if (!reference_ypr.allFinite())
    throw InvalidArgument("MountingCalibration: reference angles must be finite");
  offsets_.assign(n, Eigen::Quaterniond::Identity());
  sum_.assign(n, Eigen::Vector4d::Zero());
  counts_.assign(n, 0);
  error_.reserve(256);
}

void MountingCalibration::start(std::int64_t now, std::int64_t duration_us) noexcept {
  for (auto& s : sum_) s.setZero();
  for (auto& c : counts_) c = 0;
  end_ = now + duration_us;
  active_ = true;
}

bool MountingCalibration::add(std::int64_t now, const Eigen::Ref<const Eigen::Matrix3Xd>& ypr,
                              std::uint32_t skip_mask) noexcept {
  if (!active_) return false;
  const int n = sites();
  if (ypr.cols() != n) return false;
  for (int s = 0; s < n; ++s) {
    if ((skip_mask >> s) & 1u) continue;
    const Eigen::Quaterniond q = ypr_to_quaternion(ypr.col(s));
    Eigen::Vector4d c = q.coeffs();
    auto& sum = sum_[static_cast<std::size_t>(s)];
    // q and -q are the same rotation: align the sign with the running sum before adding.
    if (sum.dot(c) < 0) c = -c;
    sum += c;
    ++counts_[static_cast<std::size_t>(s)];
  }
  if (now < end_) return false;
  active_ = false;
  for (int s = 0; s < n; ++s) {
    if (counts_[static_cast<std::size_t>(s)] == 0 || sum_[static_cast<std::size_t>(s)].norm() < 1e-9) {
      error_ = "site ";
      error_ += std::to_string(s);  // short strings: SSO, and this runs once per calibration
      error_ += " received no samples during the calibration";
      return true;
    }
  }
  error_.clear();
  for (int s = 0; s < n; ++s) {
    Eigen::Vector4d c = sum_[static_cast<std::size_t>(s)].normalized();
    const Eigen::Quaterniond qm(c(3), c(0), c(1), c(2));
    const Eigen::Matrix3d rm = qm.toRotationMatrix();
    const Eigen::Matrix3d r0 = ypr_to_matrix(Eigen::Vector3d(0.0, reference_(1, s), reference_(2, s)));
    // R_off(psi) = R_m^T Rz(psi) R0 for the unknown heading psi of the held pose. One pose cannot
    // separate the strap rotation about the world vertical from heading, so take the smallest offset:
    // maximise trace(Rz(psi) A), A = R0 R_m^T, i.e. psi = atan2(A01 - A10, A00 + A11).
    const Eigen::Matrix3d a = r0 * rm.transpose();
    const double psi = std::atan2(a(0, 1) - a(1, 0), a(0, 0) + a(1, 1));
    const Eigen::Matrix3d rref = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix() * r0;
    offsets_[static_cast<std::size_t>(s)] = Eigen::Quaterniond(rm.transpose() * rref).normalized();
  }
  calibrated_ = true;
  return true;
}

void MountingCalibration::apply(const Eigen::Ref<const Eigen::Matrix3Xd>& in,
                                Eigen::Ref<Eigen::Matrix3Xd> out) const noexcept {
  const int n = std::min<int>(sites(), static_cast<int>(in.cols()));
  for (int s = 0; s < n; ++s) {
    if (!calibrated_) {
      out.col(s) = in.col(s);
      continue;
    }
    const Eigen::Quaterniond q = ypr_to_quaternion(in.col(s)) * offsets_[static_cast<std::size_t>(s)];
    out.col(s) = quaternion_to_ypr(q);
  }
}

void MountingCalibration::set_offsets(const std::vector<Eigen::Quaterniond>& offsets) {
  if (offsets.size() != offsets_.size())
    throw InvalidArgument("MountingCalibration: " + std::to_string(offsets.size()) + " offsets for " +
                          std::to_string(offsets_.size()) + " sites");
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    if (!offsets[i].coeffs().allFinite() || std::abs(offsets[i].norm() - 1.0) > 1e-6)
      throw InvalidArgument("MountingCalibration: offset " + std::to_string(i) + " is not a unit quaternion");
    offsets_[i] = offsets[i];
  }
  calibrated_ = true;
}

// The file is YAML that the one YAML reader reads back: the sites it was measured for and one offset
// quaternion [w, x, y, z] per site, with 17 significant digits so that a reload gives the same bits.
void MountingCalibration::save(const std::string& path, const std::vector<std::string>& sites) const {
  std::ostringstream os;
  os.precision(17);
  os << "%YAML:1.0\n---\n# poseserver mounting calibration: per site the sensor-to-segment rotation\n";
  os << "sites: [";
  for (std::size_t i = 0; i < sites.size(); ++i) os << (i == 0 ? " \"" : ", \"") << sites[i] << '"';
  os << " ]\noffsets:\n";
  for (const auto& q : offsets_)
    os << "  - [ " << q.w() << ", " << q.x() << ", " << q.y() << ", " << q.z() << " ]\n";
  try {
    io::write_file_atomic(path, os.str());
  } catch (const Error& e) {
    throw DeviceError(path + ": cannot write the calibration file: " + e.what());
  }
}

void MountingCalibration::load(const std::string& path, const std::vector<std::string>& sites) {
  const io::YamlNode root = io::YamlDocument::open_file(path, path).root();
  io::YamlReader r(path);
  if (!root.is_map()) r.fail("(top level)", "expected a map with 'sites' and 'offsets'");
  r.check_keys(root, "", {"sites", "offsets"});
  const std::vector<std::string> file_sites =
      r.strings(root["sites"], "sites", io::YamlReader::Need::kRequired).value_or(std::vector<std::string>{});
  if (file_sites != sites) r.fail("sites", "the file's sites differ from the configured sites");
  const io::YamlNode o = root["offsets"];
  r.sequence(o, "offsets", io::YamlReader::Need::kRequired);
  if (o.size() != sites.size()) r.fail("offsets", "expected one [w, x, y, z] quaternion per site");
  std::vector<Eigen::Quaterniond> q;
  for (std::size_t i = 0; i < o.size(); ++i) {
    const std::string key = "offsets[" + std::to_string(i) + "]";
    const std::vector<double> c =
        r.numbers(o[i], key, 4, io::YamlReader::Need::kRequired).value_or(std::vector<double>{});
    q.emplace_back(c[0], c[1], c[2], c[3]);
    if (std::abs(q.back().norm() - 1.0) > 1e-6) r.fail(key, "not a unit quaternion");
  }
  set_offsets(q);
}

}  // namespace imupose::server
