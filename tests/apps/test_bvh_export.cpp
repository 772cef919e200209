// BVH export as a user runs it: posepredict --bvh on the demo model and its held-out sensor log. The
// project's BVH reader reads the file back to the predicted angles (<= 1e-9 rad, through the body
// model the skeleton carries) and to the joint positions of the library's body kinematics (<= 1e-9 m);
// the frame time is the input's (the model's 30 Hz). With IMUPOSE_BVH_PEER_DIR=<folder> the BVH and
// the library's joint positions are also written there for the independent-reader check
// (tests/peer/bvh_peer_positions.py, ctest peer_bvh_positions).
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "imupose/model/model_file.hpp"
#include "imupose/motion/body_skeleton.hpp"
#include "imupose/motion/sensor_features.hpp"
#include "io/body_skeleton_file.hpp"
#include "io/csv_table.hpp"
#include "io/sensor_log.hpp"
#include "support/run_tool.hpp"

namespace {

namespace fs = std::filesystem;
using namespace imupose;
using ::testing::HasSubstr;

const fs::path kDemo = fs::path(IMUPOSE_SOURCE_DIR) / "models/demo";

using test_support::run_tool;

// The demo log as the model's feature CSV: one row per utime at which every site has a sample.
void write_feature_csv(const Model& model, const std::string& path) {
  const io::SensorLog log = io::read_sensor_log((kDemo / "demo_sensors.csv").string());
  const std::vector<std::string>& sites = model.metadata.sensor_sites;
  std::map<std::int64_t, Eigen::Matrix3Xd> frames;
  std::map<std::int64_t, int> seen;
  for (const SiteSample& sample : log.samples) {
    const std::string& name = log.sites[static_cast<std::size_t>(sample.site)];
    const auto it = std::find(sites.begin(), sites.end(), name);
    ASSERT_NE(it, sites.end()) << name;
    auto& f = frames[sample.utime];
    if (f.cols() == 0) f.setZero(3, static_cast<Eigen::Index>(sites.size()));
    f.col(it - sites.begin()) = sample.ypr;
    ++seen[sample.utime];
  }
  const SensorFeatures features(parse_feature_representation(model.metadata.feature_representation),
                                static_cast<int>(sites.size()));
  std::ofstream out(path);
  out.precision(17);
  for (std::size_t i = 0; i < model.metadata.feature_names.size(); ++i)
    out << (i ? "," : "") << "x:" << model.metadata.feature_names[i];
  out << "\n";
  Eigen::VectorXd x(features.dimension());
  for (const auto& [utime, f] : frames) {
    if (seen[utime] != static_cast<int>(sites.size())) continue;
    features.compute(f, x);
    for (Eigen::Index i = 0; i < x.size(); ++i) out << (i ? "," : "") << x[i];
    out << "\n";
  }
}

class BvhExport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("imupose_bvh_export_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(BvhExport, PosepredictBvhReadsBackToTheAnglesAndTheJointPositions) {
  const Model model = load_model((kDemo / "demo.imp").string());
  ASSERT_TRUE(model.body.has_value());
  write_feature_csv(model, path("x.csv"));
  std::string out;
  ASSERT_EQ(run_tool(std::string(POSEPREDICT_EXE) + " --model " + (kDemo / "demo.imp").string() + " --csv " +
                         path("x.csv") + " --out " + path("y.csv") + " --bvh " + path("out.bvh"),
                     &out),
            0)
      << out;
  EXPECT_THAT(out, HasSubstr("BVH frames"));
  const io::CsvTable table = io::read_csv(path("y.csv"));
  Eigen::MatrixXd angles(static_cast<Eigen::Index>(table.rows.size()), 35);
  for (std::size_t r = 0; r < table.rows.size(); ++r)
    for (int j = 0; j < 35; ++j)
      angles(static_cast<Eigen::Index>(r), j) = std::stod(table.rows[r][static_cast<std::size_t>(
          table.column("y:" + model.metadata.joint_names[static_cast<std::size_t>(j)]))]);
  ASSERT_EQ(angles.rows(), 193);  // 772 samples of 4 sites

  const Motion m = load_bvh(path("out.bvh"));
  EXPECT_EQ(m.num_frames(), angles.rows());
  EXPECT_NEAR(m.frame_time, 1.0 / 30.0, 1e-12);
  EXPECT_EQ(m.skeleton.num_joints(), model.body->num_segments());
  const Eigen::MatrixXd back = extract_joint_angles(body_model_of(*model.body), m);
  EXPECT_LT((back - angles).cwiseAbs().maxCoeff(), 1e-9);

  const ForwardKinematics fk(m.skeleton);
  const BodyKinematics kin(*model.body);
  double worst = 0.0;
  std::ofstream positions;
  const char* peer_dir = std::getenv("IMUPOSE_BVH_PEER_DIR");
  if (peer_dir != nullptr) {
    fs::copy_file(path("out.bvh"), fs::path(peer_dir) / "export.bvh", fs::copy_options::overwrite_existing);
    positions.open(fs::path(peer_dir) / "positions.csv");
    positions.precision(17);
    positions << "frame,joint,x,y,z\n";
  }
  for (int f = 0; f < m.num_frames(); ++f) {
    const Pose p = fk.compute(m, f);
    const BodyPose b = kin.compute(angles.row(f).transpose());
    for (int j = 0; j < m.skeleton.num_joints(); ++j) {
      const auto uj = static_cast<std::size_t>(j);
      worst = std::max(worst, (p.global_position[uj] - b.position[uj]).norm());
      if (positions.is_open())
        positions << f << "," << m.skeleton.joint(j).name << "," << b.position[uj].x() << ","
                  << b.position[uj].y() << "," << b.position[uj].z() << "\n";
    }
  }
  EXPECT_LT(worst, 1e-9);
}

TEST_F(BvhExport, WithoutASkeletonOrARateTheToolSaysWhatIsMissing) {
  Model model = load_model((kDemo / "demo.imp").string());
  write_feature_csv(model, path("x.csv"));
  model.body.reset();
  model.metadata.body_model = "bandai_namco";  // no shipped skeleton
  save_model(model, path("nobody.imp"));
  std::string out;
  EXPECT_EQ(run_tool(std::string(POSEPREDICT_EXE) + " --model " + path("nobody.imp") + " --csv " +
                         path("x.csv") + " --out " + path("y.csv") + " --bvh " + path("out.bvh"),
                     &out),
            2);
  EXPECT_THAT(out, HasSubstr("--bvh needs a body skeleton"));
  EXPECT_FALSE(fs::exists(path("out.bvh")));
  model = load_model((kDemo / "demo.imp").string());
  model.metadata.sample_rate_hz = 0.0;
  save_model(model, path("norate.imp"));
  EXPECT_EQ(run_tool(std::string(POSEPREDICT_EXE) + " --model " + path("norate.imp") + " --csv " +
                         path("x.csv") + " --out " + path("y.csv") + " --bvh " + path("out.bvh"),
                     &out),
            2);
  EXPECT_THAT(out, HasSubstr("give --frame-time"));
  EXPECT_EQ(
      run_tool(std::string(POSEPREDICT_EXE) + " --model " + path("norate.imp") + " --csv " + path("x.csv") +
                   " --out " + path("y.csv") + " --bvh " + path("out.bvh") + " --frame-time 0.01",
               &out),
      0)
      << out;
  EXPECT_NEAR(load_bvh(path("out.bvh")).frame_time, 0.01, 1e-15);
}

}  // namespace
