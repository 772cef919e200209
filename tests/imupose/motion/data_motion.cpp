// Data tests on the real recordings ($IMUPOSE_DATA_ROOT): every CMU file and a sample of Bandai
// files load, clean up, give constant FK bone lengths, plausible heights in metres in the Z-up
// world, feet near the ground, and continuous joint angles; the shipped body models are detected
// from the skeletons; the Bandai reference pose is the documented estimate.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "imupose/motion/body_model.hpp"
#include "imupose/motion/bvh.hpp"
#include "imupose/motion/kinematics.hpp"
#include "imupose/motion/motion_cleanup.hpp"
#include "io/body_model_yaml.hpp"

namespace imupose::io {
namespace {

namespace fs = std::filesystem;

fs::path data_root() {
  const char* r = std::getenv("IMUPOSE_DATA_ROOT");
  return r ? fs::path(r) : fs::path();
}

#define IMUPOSE_REQUIRE_DATA()                                                                     \
  do {                                                                                             \
    if (data_root().empty() || !fs::is_directory(data_root() / "cmu-mb")) {                        \
      GTEST_SKIP() << "motion-capture data not found (IMUPOSE_DATA_ROOT='" << data_root().string() \
                   << "'); set the CMake cache variable IMUPOSE_DATA_ROOT";                        \
    }                                                                                              \
  } while (false)

const fs::path kModels = fs::path(IMUPOSE_SOURCE_DIR) / "models" / "body";

std::vector<fs::path> bvh_files(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".bvh") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<fs::path> cmu_files() {
  return bvh_files(data_root() / "cmu-mb");
}

// One take per Bandai content x style (take 001), plus the 19-frame take.
std::vector<fs::path> bandai_sample() {
  std::vector<fs::path> out;
  for (const fs::path& p : bvh_files(data_root() / "bandai-namco-2")) {
    const std::string n = p.filename().string();
    if (n.size() > 8 && n.substr(n.size() - 8) == "_001.bvh") out.push_back(p);
  }
  out.push_back(data_root() / "bandai-namco-2/wave-left-hand/dataset-2_wave-left-hand_active_011.bvh");
  return out;
}

struct Loaded {
  Motion raw;
  Motion clean;
  BodyModel model;
  int dropped = 0;
};

// Detect the body model from the skeleton, load in metres, drop leading non-motion frames.
Loaded load(const fs::path& p) {
  Loaded l;
  const Motion probe = load_bvh(p);
  const auto match = detect_body_model(probe.skeleton, kModels);
  if (!match) throw Error(p.string() + ": no body model fits");
  l.model = match->model;
  BvhOptions o;
  o.length_scale = l.model.length_scale;
  l.raw = load_bvh(p, o);
  l.clean = drop_leading_non_motion_frames(l.raw, {}, &l.dropped);
  return l;
}

// Checks shared by both datasets, on the cleaned motion at its own rate.
void check_kinematics(const Loaded& l, double min_hip, double max_hip, const std::string& hips,
                      const std::string& lfoot, const std::string& rfoot) {
  const Motion& m = l.clean;
  const ForwardKinematics fk(m.skeleton);  // Y-up file -> Z-up world
  const auto poses = fk.compute_all(m);
  const int h = m.skeleton.joint_index(hips);
  const int lf = m.skeleton.joint_index(lfoot);
  const int rf = m.skeleton.joint_index(rfoot);
  // Bone lengths constant over time (position channels included: Bandai has them on every joint).
  double worst_bone = 0.0;
  for (int j = 1; j < m.skeleton.num_joints(); ++j) {
    const auto uj = static_cast<std::size_t>(j);
    const auto up = static_cast<std::size_t>(m.skeleton.joint(j).parent);
    if (m.skeleton.joint(j).parent == 0 && m.skeleton.joint(0).has_position_channels() && j == h) continue;
    const double len0 = (poses[0].global_position[uj] - poses[0].global_position[up]).norm();
    for (const Pose& p : poses) {
      worst_bone =
          std::max(worst_bone, std::abs((p.global_position[uj] - p.global_position[up]).norm() - len0));
    }
  }
  EXPECT_LT(worst_bone, 1e-4) << m.source << ": bone length varies by " << worst_bone << " m";
  // Hip height (world Z) and feet on the ground (lowest foot of each frame, median over frames).
  std::vector<double> hip_z;
  std::vector<double> foot_z;
  for (const Pose& p : poses) {
    hip_z.push_back(p.global_position[static_cast<std::size_t>(h)].z());
    foot_z.push_back(std::min(p.global_position[static_cast<std::size_t>(lf)].z(),
                              p.global_position[static_cast<std::size_t>(rf)].z()));
  }
  std::sort(hip_z.begin(), hip_z.end());
  std::sort(foot_z.begin(), foot_z.end());
  const double hip = hip_z[hip_z.size() / 2];
  const double foot = foot_z[foot_z.size() / 2];
  EXPECT_GT(hip - foot, min_hip) << m.source;
  EXPECT_LT(hip - foot, max_hip) << m.source;
  EXPECT_GT(foot, -0.05) << m.source << ": ankle below the floor";
  EXPECT_LT(foot, 0.20) << m.source << ": lowest ankle " << foot << " m above the floor";
}

// Joint angles at 30 fps: continuous (no step > 90 deg), finite, 35 columns.
double check_angles(const Loaded& l) {
  const Motion m30 = l.clean.frame_rate() > 31.0 ? resample(l.clean, 30.0) : l.clean;
  const Eigen::MatrixXd a = extract_joint_angles(l.model, m30);
  EXPECT_EQ(a.cols(), 35);
  EXPECT_EQ(a.rows(), m30.num_frames());
  EXPECT_TRUE(a.allFinite()) << l.clean.source;
  double worst = 0.0;
  for (Eigen::Index f = 1; f < a.rows(); ++f)
    worst = std::max(worst, (a.row(f) - a.row(f - 1)).cwiseAbs().maxCoeff());
  EXPECT_LT(rad_to_deg(worst), 90.0) << l.clean.source;
  return rad_to_deg(worst);
}

TEST(MotionData, EveryCmuFile) {
  IMUPOSE_REQUIRE_DATA();
  const auto files = cmu_files();
  ASSERT_GE(files.size(), 40u);
  double worst_step = 0.0;
  for (const fs::path& p : files) {
    SCOPED_TRACE(p.string());
    const Loaded l = load(p);
    EXPECT_EQ(l.model.name, "cmu_cgspeed");
    EXPECT_EQ(l.raw.skeleton.num_joints(), 31);
    EXPECT_EQ(l.raw.skeleton.num_channels(), 96);
    EXPECT_NEAR(l.raw.frame_rate(), 120.0, 0.01);
    // Frame 0 is the synthetic reference pose; some takes follow it with all-zero frames (09_10: 4).
    EXPECT_GE(l.dropped, 1);
    for (int f = 1; f < l.dropped; ++f) EXPECT_TRUE(l.raw.frames.row(f).isZero(0)) << "dropped frame " << f;
    // The first kept frame has far fewer exact zeros than the dropped reference pose (89 of 96; some
    // cgspeed channels print as 0.0000 in captured frames too, up to 32 at a take's start).
    const auto zeros = [](const Motion& m, int f) { return (m.frames.row(f).array() == 0.0).count(); };
    EXPECT_LT(zeros(l.clean, 0), zeros(l.raw, 0) / 2) << "first kept frame looks synthetic";
    // The reference pose: rotations mostly exactly zero, root at a captured position.
    EXPECT_GT(zero_fraction_of_active_channels(l.raw, 0), 0.8);
    check_kinematics(l, 0.70, 1.15, "Hips", "LeftFoot", "RightFoot");
    worst_step = std::max(worst_step, check_angles(l));
  }
  std::printf("CMU: %zu files, largest joint-angle step at 30 fps %.1f deg\n", files.size(), worst_step);
}

TEST(MotionData, CmuFrameCountsMatchTheIndex) {
  IMUPOSE_REQUIRE_DATA();
  const std::pair<const char*, int> known[] = {
      {"02_01", 344}, {"05_01", 599}, {"07_01", 317}, {"08_01", 278}};
  for (const auto& [id, frames] : known) {
    const Motion m = load_bvh(data_root() / "cmu-mb/walking" / (std::string(id) + ".bvh"));
    EXPECT_EQ(m.num_frames(), frames) << id;
  }
}

TEST(MotionData, BandaiSample) {
  IMUPOSE_REQUIRE_DATA();
  const auto files = bandai_sample();
  ASSERT_GE(files.size(), 24u);
  double worst_step = 0.0;
  for (const fs::path& p : files) {
    SCOPED_TRACE(p.string());
    const Loaded l = load(p);
    EXPECT_EQ(l.model.name, "bandai_namco");
    EXPECT_EQ(l.raw.skeleton.num_joints(), 22);
    EXPECT_EQ(l.raw.skeleton.num_channels(), 132);
    EXPECT_NEAR(l.raw.frame_rate(), 30.0, 0.01);
    EXPECT_EQ(l.dropped, 0) << "Bandai takes have no reference-pose frame";
    check_kinematics(l, 0.70, 1.10, "Hips", "Foot_L", "Foot_R");
    worst_step = std::max(worst_step, check_angles(l));
  }
  std::printf("Bandai: %zu files, largest joint-angle step %.1f deg\n", files.size(), worst_step);
}

TEST(MotionData, NineteenFrameTakeLoads) {
  IMUPOSE_REQUIRE_DATA();
  const Loaded l =
      load(data_root() / "bandai-namco-2/wave-left-hand/dataset-2_wave-left-hand_active_011.bvh");
  EXPECT_EQ(l.raw.num_frames(), 19);
  EXPECT_EQ(l.clean.num_frames(), 19);
  const Eigen::MatrixXd a = extract_joint_angles(l.model, l.clean);
  EXPECT_EQ(a.rows(), 19);
  // Resampling a short take keeps its span (18 intervals of 1/30 s -> 36 of 1/60 s), although the
  // header's frame time 0.0333333 is 1/30 rounded.
  const Motion r = resample(l.clean, 60.0);
  EXPECT_EQ(r.num_frames(), 37);
}

TEST(MotionData, BandaiAnglesAreSmallAtTheNeutralPoseAndLargeWhenRaisingAHand) {
  // With the reference pose, a standing frame has near-zero angles (no Maya constants), while the
  // raised right shoulder flexes by well over 90 deg.
  IMUPOSE_REQUIRE_DATA();
  const Loaded l =
      load(data_root() / "bandai-namco-2/raise-up-right-hand/dataset-2_raise-up-right-hand_normal_001.bvh");
  const Eigen::MatrixXd a = extract_joint_angles(l.model, l.clean);
  const std::vector<std::string> names = l.model.dof_names();
  const auto col = [&names](const std::string& n) {
    return static_cast<Eigen::Index>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  EXPECT_LT(rad_to_deg(a.row(0).cwiseAbs().maxCoeff()), 25.0);
  const Eigen::Index rs = col("right_shoulder_flexion");
  const Eigen::Index ls = col("left_shoulder_flexion");
  ASSERT_LT(rs, 35);
  const double right = rad_to_deg(a.col(rs).maxCoeff() - a.col(rs).minCoeff());
  const double left = rad_to_deg(a.col(ls).maxCoeff() - a.col(ls).minCoeff());
  EXPECT_GT(right, 60.0);
  EXPECT_LT(left, 10.0);
  std::printf("raise-up-right-hand: right shoulder flexion range %.1f deg, left %.1f deg\n", right, left);
}

TEST(MotionData, BandaiReferencePoseIsTheDocumentedEstimate) {
  IMUPOSE_REQUIRE_DATA();
  const BodyModel model = load_body_model(kModels / "bandai_namco.yaml");
  const Motion m = load_bvh(
      data_root() / "bandai-namco-2/raise-up-both-hands/dataset-2_raise-up-both-hands_normal_001.bvh");
  const std::vector<ReferenceRotation> est = estimate_reference_pose(m, 0, 5, "UpperLeg_L", "UpperLeg_R");
  ASSERT_EQ(est.size(), model.reference_pose.size());
  for (std::size_t i = 0; i < est.size(); ++i) {
    EXPECT_EQ(est[i].joint, model.reference_pose[i].joint);
    EXPECT_LT(est[i].rotation.angularDistance(model.reference_pose[i].rotation), 1e-6)
        << est[i].joint << ": regenerate with wxyz " << est[i].rotation.w() << " " << est[i].rotation.x()
        << " " << est[i].rotation.y() << " " << est[i].rotation.z();
  }
}

}  // namespace
}  // namespace imupose::io
