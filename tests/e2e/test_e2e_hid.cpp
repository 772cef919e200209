// End to end, across processes: a fake-hidapi body hub (scripted: 4 sites, paced at 250 reports/s)
// → the poseserver executable (poseserver_hid_fake: the real CLI and daemon, fake hidapi) → UDP
// multicast LCM → this process as subscriber. Runs inside a private network namespace (ctest wraps
// it in `unshare -rn`); skips in the host namespace.
// Checks: every scripted report becomes one frame whose angles and sample times are the report's;
// every pose equals the offline estimator's output for its frame, with the fake estimator and with a
// real model file (GP per activity + SVM, imupose::Estimator offline); SIGTERM ends the daemon (exit 0).
//
// HID Sensor devices of every accepted kind (quaternion Array and Variable, rotation matrix, tilt-only
// Device Orientation, Inclinometer 3D; descriptors after the HID Sensors Usages samples) run through
// the production poseserver binary, which links libhidapi-hidraw dynamically, with the fake hidapi
// preloaded in its place (LD_PRELOAD): `--list-devices` names the representation each one is read
// from, and every pose equals posepredict's output, bit for bit, on the features of the published
// (decoded) sensor frames.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "imupose/core/angles.hpp"
#include "imupose/learn/estimator.hpp"
#include "imupose/sensors/hub_report.hpp"
#include "io/csv_table.hpp"
#include "support/emulator.hpp"
#include "support/hid_daemon_support.hpp"
#include "support/hid_sensor_examples.hpp"
#include "support/test_model.hpp"
#include "support/time_scale.hpp"

#ifndef POSESERVER_HID_FAKE
#error "POSESERVER_HID_FAKE (path of the poseserver_hid_fake executable) must be defined"
#endif
#if !defined(POSESERVER) || !defined(POSEPREDICT) || !defined(FAKE_HIDAPI_PRELOAD)
#error \
    "POSESERVER, POSEPREDICT and FAKE_HIDAPI_PRELOAD (the production binaries, the fake hidapi .so) must be defined"
#endif

namespace {

using namespace imupose;
using test::test_motion;

bool in_private_netns() {
  // The private namespace of the ctest wrapper has only "lo".
  std::ifstream dev("/proc/net/dev");
  std::string line;
  int interfaces = 0;
  bool only_lo = true;
  while (std::getline(dev, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    ++interfaces;
    const auto start = line.find_first_not_of(' ');
    if (line.substr(start, colon - start) != "lo") only_lo = false;
  }
  return interfaces >= 1 && only_lo;
}

// Channel k of the hub is worn on site kChannelSite[k] of the model's list [lforearm, rforearm, head,
// pelvis].
constexpr int kChannelSite[4] = {3, 0, 1, 2};
constexpr int kReports = 300;

class HidEndToEnd : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!in_private_netns())
      GTEST_SKIP() << "not in a private network namespace (run through ctest: unshare -rn)";
    dir_ = testing::TempDir() + "imupose_hid_e2e_" + std::to_string(getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name() + "/";
    ASSERT_EQ(system(("mkdir -p " + dir_).c_str()), 0);
  }
  void TearDown() override {
    if (!dir_.empty()) (void)system(("rm -rf " + dir_).c_str());
  }

  /// Scripts the hub, runs poseserver_hid_fake with `model`, collects what it publishes, stops it.
  void run_daemon(const std::string& model) {
    {
      std::ofstream script(dir_ + "hid.script");
      script << "device /dev/hidraw4 1209 0003 HUB1 ff00 0001 0 " << test::to_hex(hub_report_descriptor(4))
             << "\n";
      script << "rate /dev/hidraw4 250\n";
      for (int i = 0; i < kReports; ++i) {
        HubReport r;
        r.site_count = 4;
        r.sequence = static_cast<std::uint16_t>(i);
        for (std::size_t k = 0; k < 4; ++k) {
          const Eigen::Vector3d t = test_motion(kChannelSite[k], i);
          const Eigen::Quaterniond q = ypr_to_quaternion(t(0), t(1), t(2));
          r.sites[k].set_quaternion(q.w(), q.x(), q.y(), q.z());
          // Channel 0 is sampled last (newest), so a master-triggered frame holds the whole report.
          r.sites[k].timestamp_us =
              4000U * static_cast<std::uint32_t>(i) + 1000U - 100U * static_cast<std::uint32_t>(k);
          r.sites[k].status = hub::kSitePresent | hub::kSiteFresh;
        }
        script << "input /dev/hidraw4 " << test::to_hex(encode_hub_report(r)) << "\n";
      }
    }
    std::ofstream(dir_ + "server.yaml")
        << "model: " << model << "\nsites: [lforearm, rforearm, head, pelvis]\nsensors:\n"
        << "  - { type: hid, kind: hub, sites: [pelvis, lforearm, rforearm, head], vid: 0x1209, pid: 0x0003,"
           " report_interval_ms: 4 }\n"
        << "output: { trigger: master, master_site: pelvis }\n"
        << "lcm: { url: \"udpm://239.255.76.67:7667?ttl=0\" }\n";

    lcm::LCM lcm("udpm://239.255.76.67:7667?ttl=0");
    ASSERT_TRUE(lcm.good());
    got_.subscribe(lcm);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      setenv("IMUPOSE_FAKE_HID_SCRIPT", (dir_ + "hid.script").c_str(), 1);
      const std::string cfg = dir_ + "server.yaml";
      test::exec_built({POSESERVER_HID_FAKE, "--config", cfg});
    }
    collect_then_stop(lcm, child, static_cast<std::size_t>(kReports));
  }

  /// Collects what the daemon `child` publishes until `want` poses came (or none for a second after the
  /// first: a bounded wait for the scripted stream, not a timing assertion), then SIGTERMs it: exit 0.
  void collect_then_stop(lcm::LCM& lcm, pid_t child, std::size_t want) {
    auto last = std::chrono::steady_clock::now();
    const auto deadline = last + std::chrono::duration<double>(test::scaled_seconds(30.0));
    const auto silence = std::chrono::duration<double>(test::scaled_seconds(1.0));
    std::size_t seen = 0;
    while (got_.poses.size() < want && std::chrono::steady_clock::now() < deadline) {
      lcm.handleTimeout(100);
      if (got_.poses.size() != seen) {
        seen = got_.poses.size();
        last = std::chrono::steady_clock::now();
      } else if (seen > 0 && std::chrono::steady_clock::now() - last > silence) {
        break;
      }
      int status = 0;
      if (waitpid(child, &status, WNOHANG) == child) {
        ADD_FAILURE() << "poseserver exited early, status " << status;
        return;
      }
    }
    while (lcm.handleTimeout(200) > 0) {
    }
    kill(child, SIGTERM);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
  }

  /// One frame per report, angles within Q14 quantisation, sample times from the hub clock.
  void expect_frames_are_the_reports() {
    ASSERT_EQ(got_.frames.size(), static_cast<std::size_t>(kReports));
    for (std::size_t i = 0; i < got_.frames.size(); ++i) {
      const auto& f = got_.frames[i];
      const Eigen::Matrix3Xd ypr = test::frame_ypr(f);
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d t = test_motion(kChannelSite[k], static_cast<int>(i));
        for (int a = 0; a < 3; ++a)
          ASSERT_NEAR(ypr(a, kChannelSite[k]), t(a), 1e-3) << "frame " << i << " channel " << k;
        // Hub clock → host time: channel k is 100·k µs older than channel 0.
        ASSERT_EQ(f.sample_utime[kChannelSite[0]] - f.sample_utime[kChannelSite[k]], 100 * k);
      }
    }
  }

  /// Reported, not asserted (no timed tests): the daemon's receive → publish latency per pose.
  void print_latency(const char* what) const {
    std::vector<int> lat;
    for (const auto& p : got_.poses) lat.push_back(p.latency_us);
    std::sort(lat.begin(), lat.end());
    if (lat.empty()) return;
    std::cout << "[note] daemon latency (HID receive -> publish), " << what << ": p50 " << lat[lat.size() / 2]
              << " us, p99 " << lat[lat.size() * 99 / 100] << " us over " << lat.size() << " poses\n";
  }

  std::string dir_;
  test::PoseCollector got_;
};

TEST_F(HidEndToEnd, HubThroughPoseserverToLcmSubscriber) {
  test::write_fake_model(dir_ + "model.fake", 4);
  run_daemon("model.fake");
  expect_frames_are_the_reports();
  test::expect_poses_equal_offline(got_, 4);
  print_latency("fake estimator");
}

TEST_F(HidEndToEnd, RealModelPosesEqualOfflineEstimator) {
  // A real model file through the library API (tests/e2e/test_model.hpp: GP per activity + SVM, gravity
  // features, 35 joints) trained on the same motion, then imupose::Estimator offline over the frames.
  std::vector<Eigen::MatrixX3d> tracks(4, Eigen::MatrixX3d(kReports, 3));
  for (int s = 0; s < 4; ++s)
    for (int i = 0; i < kReports; ++i)
      tracks[static_cast<std::size_t>(s)].row(i) = test_motion(s, i).transpose();
  e2e::TestModelSpec spec;
  spec.sites = {"lforearm", "rforearm", "head", "pelvis"};
  spec.frames_per_activity = 120;
  save_model(e2e::make_test_model(tracks, spec), dir_ + "model.imp");
  run_daemon("model.imp");
  expect_frames_are_the_reports();
  ASSERT_EQ(got_.poses.size(), got_.frames.size());
  const Model loaded = load_model(dir_ + "model.imp");
  EstimatorOptions opt;
  opt.variance = true;
  Estimator offline(loaded.activities, loaded.classifier, loaded.window.value_or(WindowSettings{}), opt);
  SensorFeatures features(spec.rep, 4);
  Eigen::VectorXd x(features.dimension());
  for (std::size_t k = 0; k < got_.poses.size(); ++k) {
    const auto& p = got_.poses[k];
    ASSERT_EQ(p.seq, static_cast<std::int64_t>(k)) << "a pose was lost: the window state would differ";
    features.compute(test::frame_ypr(got_.frames[k]), x);
    ASSERT_TRUE(offline.update(x));
    ASSERT_EQ(p.num_joints, 35);
    for (int j = 0; j < 35; ++j)
      ASSERT_EQ(p.joint_angles[static_cast<std::size_t>(j)], offline.mean()(j))
          << "frame " << k << " joint " << j;
    ASSERT_EQ(p.variance[0], offline.variance()) << "frame " << k;
    ASSERT_EQ(p.frame_class, offline.frame_class());
    ASSERT_EQ(p.window_class, offline.window_class());
  }
  print_latency("real model (2 GPs, M=120, + SVM)");
}

// ---- HID Sensor devices of every accepted kind, production poseserver with the fake preloaded ----

namespace ex = test::hid_examples;

/// One scripted HID Sensor device: its descriptor and how a test orientation becomes its report values.
struct SensorKind {
  std::string name;  ///< also the site name and the serial number
  std::vector<std::uint8_t> descriptor;
  std::uint8_t report_id;
  std::string listed;  ///< what --list-devices must say about it
  double tolerance;    ///< decoded angle vs the scripted orientation (rad): the wire format's resolution
  std::vector<std::int16_t> (*values)(const Eigen::Vector3d& ypr);
};

std::int16_t fixed(double v, int exponent) {
  return static_cast<std::int16_t>(std::lround(v * std::pow(10.0, -exponent)));
}
std::vector<std::int16_t> quaternion_values(const Eigen::Vector3d& t, int exponent) {
  const Eigen::Quaterniond q = ypr_to_quaternion(t(0), t(1), t(2));
  return {fixed(q.x(), exponent), fixed(q.y(), exponent), fixed(q.z(), exponent), fixed(q.w(), exponent)};
}
std::vector<std::int16_t> matrix_values(const Eigen::Vector3d& t, int exponent) {
  const Eigen::Matrix3d r = ypr_to_quaternion(t(0), t(1), t(2)).toRotationMatrix();
  std::vector<std::int16_t> v;
  for (int k = 0; k < 9; ++k) v.push_back(fixed(r(k / 3, k % 3), exponent));  // row-major
  return v;
}
std::vector<std::int16_t> tilt_values(const Eigen::Vector3d& t) {  // X = roll, Y = pitch, Z = yaw, 10^-2°
  return {fixed(rad_to_deg(t(2)), -2), fixed(rad_to_deg(t(1)), -2), fixed(rad_to_deg(t(0)), -2)};
}

std::vector<SensorKind> every_sensor_kind() {
  return {
      {"quat_var", ex::device_orientation_quaternion_variable(5), 5,
       "sensor_index 0: Device Orientation (0x20:0x008A), reads the quaternion (input report 5, 12 bytes)",
       1e-3, [](const Eigen::Vector3d& t) { return quaternion_values(t, -4); }},
      {"matrix", ex::device_orientation_matrix_only(2, ex::kArray), 2,
       "sensor_index 0: Device Orientation (0x20:0x008A), reads the rotation matrix (input report 2, 22 "
       "bytes)",
       0.03, [](const Eigen::Vector3d& t) { return matrix_values(t, -2); }},
      {"tilt_do", ex::tilt_sensor(ex::kDeviceOrientation, 3, ex::kVariable), 3,
       "sensor_index 0: Device Orientation (0x20:0x008A), reads the tilt (input report 3, 10 bytes)", 1e-3,
       tilt_values},
      {"incl", ex::inclinometer_sample(), 0,
       "sensor_index 0: Inclinometer 3D (0x20:0x0086), reads the tilt (input report 0, 9 bytes)", 1e-3,
       tilt_values},
      // The published sample, quaternion Data,Array,Abs at 10^-2 (and its matrix at 10^-1, not read).
      {"quat_array", ex::device_orientation_sample(), 0,
       "sensor_index 0: Device Orientation (0x20:0x008A), reads the quaternion (input report 0, 29 bytes)",
       0.03,
       [](const Eigen::Vector3d& t) {
         auto v = quaternion_values(t, -2);
         const auto m = matrix_values(t, -1);
         v.insert(v.end(), m.begin(), m.end());
         return v;
       }},
  };
}

class HidSensorKindsEndToEnd : public HidEndToEnd {
 protected:
  static constexpr int kSensorReports = 300;

  void write_script(const std::vector<SensorKind>& kinds) {
    std::ofstream script(dir_ + "hid.script");
    for (std::size_t k = 0; k < kinds.size(); ++k) {
      const std::string path = "/dev/hidraw-e2e-" + kinds[k].name;
      script << "device " << path << " 1209 010" << k << " " << kinds[k].name << " 0020 "
             << (kinds[k].descriptor[3] == ex::kInclinometer3D ? "0086" : "008a")  // sensor_begin()'s type
             << " 0 " << test::to_hex(kinds[k].descriptor) << "\n";
      script << "rate " << path << " 200\n";
      for (int i = 0; i < kSensorReports; ++i)
        script << "input " << path << " "
               << test::to_hex(ex::sample_input_report(kinds[k].report_id,
                                                       kinds[k].values(test_motion(static_cast<int>(k), i))))
               << "\n";
    }
  }

  /// Starts the production poseserver with the fake hidapi preloaded (stdout to `stdout_file` if given);
  /// returns its pid.
  pid_t spawn_poseserver(const std::vector<std::string>& args, const std::string& stdout_file = "") {
    const pid_t child = fork();
    if (child != 0) return child;
    setenv("IMUPOSE_FAKE_HID_SCRIPT", (dir_ + "hid.script").c_str(), 1);
    test::set_preload(FAKE_HIDAPI_PRELOAD);
    if (!stdout_file.empty()) {
      if (freopen(stdout_file.c_str(), "w", stdout) == nullptr) _exit(126);
    }
    std::vector<std::string> argv{POSESERVER};
    argv.insert(argv.end(), args.begin(), args.end());
    test::exec_built(argv);
  }

  static std::string slurp(const std::string& file) {
    std::ifstream in(file);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }
};

TEST_F(HidSensorKindsEndToEnd, ProductionPoseserverListsAndRunsEveryKindLikePosepredict) {
  const auto kinds = every_sensor_kind();
  const int sites = static_cast<int>(kinds.size());
  write_script(kinds);

  // --list-devices: each node with the representation poseserver reads from it.
  {
    const pid_t child = spawn_poseserver({"--list-devices"}, dir_ + "list.txt");
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
    const std::string listing = slurp(dir_ + "list.txt");
    EXPECT_NE(listing.find(std::to_string(kinds.size()) + " HID interfaces:"), std::string::npos) << listing;
    for (const auto& k : kinds) {
      const auto at = listing.find("/dev/hidraw-e2e-" + k.name + " ");
      ASSERT_NE(at, std::string::npos) << listing;
      const auto next = listing.find("\n  /dev/", at + 1);
      EXPECT_NE(listing.substr(at, next - at).find("descriptor: " + k.listed + "\n"), std::string::npos)
          << k.name << ":\n"
          << listing;
    }
  }

  // A real model for the five sites (gravity features, 2 activities + SVM), trained on the same motion.
  std::vector<Eigen::MatrixX3d> tracks(static_cast<std::size_t>(sites), Eigen::MatrixX3d(kSensorReports, 3));
  e2e::TestModelSpec spec;
  for (int s = 0; s < sites; ++s) {
    spec.sites.push_back(kinds[static_cast<std::size_t>(s)].name);
    for (int i = 0; i < kSensorReports; ++i)
      tracks[static_cast<std::size_t>(s)].row(i) = test_motion(s, i).transpose();
  }
  spec.frames_per_activity = 120;
  save_model(e2e::make_test_model(tracks, spec), dir_ + "model.imp");

  // The master site's device is configured (so opened and paced) last: the others have samples first.
  std::ofstream cfg(dir_ + "server.yaml");
  cfg << "model: model.imp\nsites: [";
  for (int s = 0; s < sites; ++s) cfg << (s == 0 ? "" : ", ") << spec.sites[static_cast<std::size_t>(s)];
  cfg << "]\nsensors:\n";
  for (const auto& k : kinds)
    cfg << "  - { type: hid, site: " << k.name << ", vid: 0x1209, serial: \"" << k.name
        << "\", report_interval_ms: 5 }\n";
  cfg << "output: { trigger: master, master_site: " << kinds.back().name << " }\n"
      << "lcm: { url: \"udpm://239.255.76.67:7667?ttl=0\" }\n";
  cfg.close();

  lcm::LCM lcm("udpm://239.255.76.67:7667?ttl=0");
  ASSERT_TRUE(lcm.good());
  got_.subscribe(lcm);
  const pid_t child = spawn_poseserver({"--config", dir_ + "server.yaml"});
  ASSERT_GT(child, 0);
  collect_then_stop(lcm, child, static_cast<std::size_t>(kSensorReports));
  // Before all five devices have a sample no frame is usable; after that, one pose per master report.
  ASSERT_GE(got_.poses.size(), static_cast<std::size_t>(kSensorReports - 20));
  ASSERT_EQ(got_.poses.size(), got_.frames.size());

  // Decoded angles: the master site's frame k is its report (kSensorReports - poses + k); the others
  // are within a few reports of it (independent pacing), each to its wire format's resolution.
  const std::size_t offset = static_cast<std::size_t>(kSensorReports) - got_.poses.size();
  // Each device's pacing starts when the daemon opens it, so the others lead or lag the master by the
  // reports paced while the daemon opened the rest: 8 at native speed, more under emulation.
  const int drift = static_cast<int>(8.0 * test::time_scale());
  for (std::size_t k = 0; k < got_.frames.size(); ++k) {
    ASSERT_EQ(got_.poses[k].seq, static_cast<std::int64_t>(k))
        << "a pose was lost: the window state would differ";
    ASSERT_EQ(got_.frames[k].seq, got_.poses[k].seq);
    const Eigen::Matrix3Xd ypr = test::frame_ypr(got_.frames[k]);
    for (int s = 0; s < sites; ++s) {
      double best = 1e9;
      const int centre = static_cast<int>(k + offset);
      for (int i = std::max(0, centre - drift); i <= std::min(kSensorReports - 1, centre + drift); ++i)
        best = std::min(best, (ypr.col(s) - test_motion(s, i)).cwiseAbs().maxCoeff());
      ASSERT_LT(best, kinds[static_cast<std::size_t>(s)].tolerance)
          << kinds[static_cast<std::size_t>(s)].name << " frame " << k;
    }
    const Eigen::Vector3d master = ypr.col(sites - 1) - test_motion(sites - 1, static_cast<int>(k + offset));
    ASSERT_LT(master.cwiseAbs().maxCoeff(), kinds.back().tolerance) << "master frame " << k;
  }

  // posepredict on the features of the published frames (written so that they parse back exactly).
  const SensorFeatures features(spec.rep, sites);
  Eigen::VectorXd x(features.dimension());
  std::vector<std::string> header;
  for (const auto& n : feature_names(spec.sites, spec.rep)) header.push_back("x:" + n);
  std::vector<std::vector<std::string>> rows;
  for (const auto& f : got_.frames) {
    features.compute(test::frame_ypr(f), x);
    std::vector<std::string> row;
    for (Eigen::Index j = 0; j < x.size(); ++j) row.push_back(io::format_double(x(j)));
    rows.push_back(std::move(row));
  }
  io::write_csv_atomic(dir_ + "frames.csv", header, rows);
  const std::string cmd = test::through_emulator(POSEPREDICT) + " --model " + dir_ + "model.imp --csv " +
                          dir_ + "frames.csv --out " + dir_ + "predicted.csv --variance";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const io::CsvTable predicted = io::read_csv(dir_ + "predicted.csv");
  ASSERT_EQ(predicted.rows.size(), got_.poses.size());
  const int var_col = predicted.column("var");
  const int class_col = predicted.column("class");
  ASSERT_GE(var_col, 0);
  ASSERT_GE(class_col, 0);
  for (std::size_t k = 0; k < got_.poses.size(); ++k) {
    const auto& p = got_.poses[k];
    ASSERT_EQ(p.num_joints, 35);
    for (int j = 0; j < 35; ++j) {
      const int col = predicted.column("y:joint" + std::to_string(j) + ".rx");
      ASSERT_GE(col, 0);
      ASSERT_EQ(p.joint_angles[static_cast<std::size_t>(j)],
                std::strtod(predicted.rows[k][static_cast<std::size_t>(col)].c_str(), nullptr))
          << "frame " << k << " joint " << j;
    }
    ASSERT_EQ(p.variance[0],
              std::strtod(predicted.rows[k][static_cast<std::size_t>(var_col)].c_str(), nullptr))
        << "frame " << k;
    ASSERT_EQ("activity" + std::to_string(p.frame_class),
              predicted.rows[k][static_cast<std::size_t>(class_col)])
        << "frame " << k;
  }
  std::cout << "[note] " << got_.poses.size() << " poses from " << sites
            << " HID Sensor devices equal posepredict bit for bit\n";
}

}  // namespace
