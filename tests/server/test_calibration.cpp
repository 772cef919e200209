// Mounting calibration: a known mounting offset is recovered, a site without samples fails and keeps
// the previous offsets, offsets persist to a file.
#include "server/calibration.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <fstream>

#include <cstdio>
#include <string>

#include "imupose/core/error.hpp"
#include "imupose/core/orientation.hpp"

namespace {

using namespace imupose;
using namespace imupose::server;

TEST(MountingCalibration, RecoversAKnownMountingOffset) {
  // Reference pose: site 0 should read pitch 90 deg roll 0; site 1 pitch 0 roll 0.
  Eigen::Matrix3Xd ref(3, 2);
  ref.col(0) = Eigen::Vector3d(0, EIGEN_PI / 2 - 0.05, 0);  // stay off the exact singularity
  ref.col(1) = Eigen::Vector3d(0, 0, 0);
  MountingCalibration cal(ref);
  EXPECT_FALSE(cal.calibrated());
  // The straps add a fixed sensor-frame rotation M_s: the sensor reports R_true * M_s^T.
  const Eigen::Quaterniond m0(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized()));
  const Eigen::Quaterniond m1(Eigen::AngleAxisd(-0.2, Eigen::Vector3d(1, 0.4, 0).normalized()));
  auto measured = [&](const Eigen::Vector3d& true0, const Eigen::Vector3d& true1) {
    Eigen::Matrix3Xd y(3, 2);
    y.col(0) = quaternion_to_ypr(ypr_to_quaternion(true0) * m0.conjugate());
    y.col(1) = quaternion_to_ypr(ypr_to_quaternion(true1) * m1.conjugate());
    return y;
  };
  cal.start(0, 1'000'000);
  EXPECT_TRUE(cal.active());
  bool done = false;
  for (std::int64_t t = 0; t <= 1'000'000; t += 100'000) {
    // Held pose, facing some direction (yaw 0.7): heading must not matter.
    const Eigen::Vector3d a(0.7, ref(1, 0), ref(2, 0)), b(0.7, 0.0, 0.0);
    done = cal.add(t, measured(a, b), 0);
  }
  ASSERT_TRUE(done);
  EXPECT_FALSE(cal.active());
  ASSERT_TRUE(cal.calibrated()) << cal.last_error();
  EXPECT_EQ(cal.sample_counts()[0], 11);
  // In the reference pose itself the corrected pitch/roll are the reference, whatever the strap.
  Eigen::Matrix3Xd corrected(3, 2);
  cal.apply(measured(Eigen::Vector3d(-2.0, ref(1, 0), ref(2, 0)), Eigen::Vector3d(-2.0, 0, 0)), corrected);
  EXPECT_NEAR(corrected(1, 0), ref(1, 0), 1e-9);
  EXPECT_NEAR(corrected(2, 0), ref(2, 0), 1e-9);
  // Site 1's strap is a tilt about a horizontal axis of its (level) reference pose: recovered exactly,
  // so any later orientation is corrected back to the truth.
  const Eigen::Vector3d t0(-1.0, 0.4, 0.3), t1(2.0, -0.5, 1.2);
  cal.apply(measured(t0, t1), corrected);
  EXPECT_NEAR(corrected(1, 1), t1.y(), 1e-9);
  EXPECT_NEAR(corrected(2, 1), t1.z(), 1e-9);
  EXPECT_NEAR(cal.offset(1).angularDistance(m1), 0.0, 1e-9);
  // Uncorrected, the strap error would be visible.
  EXPECT_GT(std::abs(measured(t0, t1)(1, 1) - t1.y()) + std::abs(measured(t0, t1)(2, 1) - t1.z()), 0.05);

  // Persisted and loaded back identically.
  const std::string path = testing::TempDir() + "imupose_cal_" + std::to_string(getpid()) + ".yaml";
  cal.save(path, {"a", "b"});
  MountingCalibration cal2(ref);
  cal2.load(path, {"a", "b"});
  ASSERT_TRUE(cal2.calibrated());
  for (int k = 0; k < 2; ++k)  // 17 significant digits: the same bits
    EXPECT_EQ(cal2.offset(k).coeffs(), cal.offset(k).coeffs()) << "site " << k;
  EXPECT_THROW(cal2.load(path, {"a", "c"}), FormatError);
  std::remove(path.c_str());
}

// What load() refuses, each with the file and the key in the message; and a file in the layout that
// cv::FileStorage wrote (earlier versions of poseserver) still loads.
TEST(MountingCalibration, LoadNamesTheBadKeyAndReadsFileStorageLayout) {
  const Eigen::Matrix3Xd ref = Eigen::Matrix3Xd::Zero(3, 2);
  const std::string path = testing::TempDir() + "imupose_cal_bad_" + std::to_string(getpid()) + ".yaml";
  auto load_text = [&](const std::string& text) {
    std::ofstream(path) << text;
    MountingCalibration cal(ref);
    cal.load(path, {"a", "b"});
    return cal;
  };
  auto load_error = [&](const std::string& text) {
    try {
      load_text(text);
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string head = "%YAML:1.0\n---\nsites: [ \"a\", \"b\" ]\n";
  EXPECT_NE(
      load_error(head + "offsets:\n  - [ 1, 0, 0 ]\n  - [ 1, 0, 0, 0 ]\n").find(path + ": offsets[0]: "),
      std::string::npos);
  EXPECT_NE(
      load_error(head + "offsets:\n  - [ 2, 0, 0, 0 ]\n  - [ 1, 0, 0, 0 ]\n").find("not a unit quaternion"),
      std::string::npos);
  EXPECT_NE(load_error(head + "offsets:\n  - [ 1, 0, 0, 0 ]\n").find(path + ": offsets: "),
            std::string::npos);
  EXPECT_NE(load_error(head + "offsets: []\nextra: 1\n").find("extra: unknown key"), std::string::npos);
  const MountingCalibration old = load_text(
      "%YAML:1.0\n---\nsites:\n   - a\n   - b\noffsets:\n   - [ 7.0710678118654757e-01, "
      "7.0710678118654746e-01, 0., 0. ]\n"
      "   - [ 1., 0., 0., 0. ]\n");
  ASSERT_TRUE(old.calibrated());
  EXPECT_NEAR(old.offset(0).w(), std::sqrt(0.5), 1e-15);
  EXPECT_EQ(old.offset(1).w(), 1.0);
  std::remove(path.c_str());
}

TEST(MountingCalibration, SiteWithoutSamplesFailsAndKeepsOldOffsets) {
  Eigen::Matrix3Xd ref = Eigen::Matrix3Xd::Zero(3, 2);
  MountingCalibration cal(ref);
  cal.start(0, 10);
  Eigen::Matrix3Xd y = Eigen::Matrix3Xd::Zero(3, 2);
  EXPECT_TRUE(cal.add(20, y, 0b10));  // site 1 always skipped (degraded)
  EXPECT_FALSE(cal.calibrated());
  EXPECT_NE(cal.last_error().find("site 1"), std::string::npos);
  // Uncalibrated: apply passes values through unchanged.
  Eigen::Matrix3Xd in(3, 2), out(3, 2);
  in << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  cal.apply(in, out);
  EXPECT_EQ(out, in);
}

}  // namespace
