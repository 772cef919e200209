// Data tests on the real recordings ($IMUPOSE_DATA_ROOT): shipped manifests validate, virtual sensors
// behave like sensors on a walking person, a shifted real-looking log is re-aligned, posesynth writes
// a well-formed CSV. Skipped with a reason when the data folder is absent.
#include "dataset/dataset_builder.hpp"
#include "io/body_model_yaml.hpp"
#include "io/csv_table.hpp"
#include "io/manifest.hpp"
#include "io/sensor_log.hpp"

#include "imupose/core/error.hpp"
#include "imupose/core/orientation.hpp"
#include "support/error_message.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numeric>
#include <string>
#include <vector>

namespace imupose::dataset {
namespace {

namespace fs = std::filesystem;

std::string data_root() {
  const char* env = std::getenv("IMUPOSE_DATA_ROOT");
  return env != nullptr ? env : "";
}

#define REQUIRE_DATA()                                                                             \
  do {                                                                                             \
    if (data_root().empty() || !fs::is_directory(data_root()))                                     \
      GTEST_SKIP() << "motion-capture data not found (IMUPOSE_DATA_ROOT='" << data_root() << "')"; \
  } while (0)

std::string manifest_path(const std::string& name) {
  return std::string(IMUPOSE_SOURCE_DIR) + "/models/manifests/" + name;
}

io::ManifestEntry entry(const std::string& manifest, const std::string& sequence,
                        const std::string& actor = "") {
  io::ManifestOptions o;
  o.data_root = data_root();
  o.check_files = false;
  const io::Manifest m = io::load_manifest(manifest_path(manifest), o);
  for (const auto& e : m.entries)
    if (e.sequence == sequence && (actor.empty() || e.actor == actor)) return e;
  throw InvalidArgument("no entry " + sequence);
}

// Frequency [Hz] of the largest DFT magnitude of a (mean-removed) signal within [lo, hi].
double dominant_frequency(const Eigen::VectorXd& v, double rate, double lo, double hi) {
  const Eigen::VectorXd x = v.array() - v.mean();
  double best_f = 0, best = -1;
  for (double f = lo; f <= hi; f += 0.01) {
    std::complex<double> s = 0;
    for (Eigen::Index k = 0; k < x.size(); ++k)
      s += x(k) * std::exp(std::complex<double>(0, -2 * kPi * f * static_cast<double>(k) / rate));
    if (std::abs(s) > best) {
      best = std::abs(s);
      best_f = f;
    }
  }
  return best_f;
}

TEST(SensorsData, ShippedManifestsValidate) {
  REQUIRE_DATA();
  io::ManifestOptions o;
  o.data_root = data_root();
  const io::Manifest b = io::load_manifest(manifest_path("bandai_namco.yaml"), o);
  EXPECT_EQ(b.entries.size(), 360u);
  EXPECT_EQ(b.actors(), (std::vector<std::string>{"normal", "active", "elderly"}));
  EXPECT_EQ(b.entry_activities().size(), 8u);
  int shortest = 1 << 30;
  for (const auto& e : b.entries) shortest = std::min(shortest, e.declared_frames);
  EXPECT_EQ(shortest, 19);  // wave-left-hand_active_011, kept by the manifest's min_frames 15
  const io::Manifest c = io::load_manifest(manifest_path("cmu.yaml"), o);
  EXPECT_EQ(c.entries.size(), 40u);
  EXPECT_EQ(c.select("07", {"walk"}).size(), 9u);
  EXPECT_EQ(c.select("09", {"run"}).size(), 11u);
  EXPECT_EQ(c.select("06", {"dribble"}).size(), 8u);
  // A stricter minimum rejects the short take, and names it.
  o.min_frames = 20;
  try {
    (void)io::load_manifest(manifest_path("bandai_namco.yaml"), o);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("dataset-2_wave-left-hand_active_011.bvh): take has 19 frames"),
              std::string::npos)
        << e.what();
  }
}

TEST(SensorsData, WalkingShinPitchOscillatesAtTheGaitFrequency) {
  REQUIRE_DATA();
  SynthesisOptions o;
  o.noise = NoiseParams::none();
  o.rate_hz = 60.0;
  const io::ManifestEntry e = entry("cmu.yaml", "07_03");
  const SequenceData s = build_entry(e, o);
  ASSERT_GT(s.frames(), 150);
  EXPECT_NEAR(s.frame_rate, 60.0, 1e-9);
  // Sagittal shin swing: gravity x component (= sin pitch) of each shin.
  Eigen::VectorXd left(s.frames()), right(s.frames());
  for (int k = 0; k < s.frames(); ++k) {
    left(k) = gravity_in_sensor(Eigen::Vector3d(s.truth[2].row(k).transpose())).x();
    right(k) = gravity_in_sensor(Eigen::Vector3d(s.truth[3].row(k).transpose())).x();
  }
  const double f_left = dominant_frequency(left, s.frame_rate, 0.4, 3.0);
  const double f_right = dominant_frequency(right, s.frame_rate, 0.4, 3.0);
  // A stride (one gait cycle) of a walking adult takes about 1 s: 0.7-1.3 Hz.
  EXPECT_GT(f_left, 0.7);
  EXPECT_LT(f_left, 1.3);
  EXPECT_NEAR(f_right, f_left, 0.1);
  // The legs swing in antiphase.
  const Eigen::VectorXd a = left.array() - left.mean(), b = right.array() - right.mean();
  EXPECT_LT(a.dot(b) / (a.norm() * b.norm()), -0.3);
  // Shin pitch swings over tens of degrees around the vertical (pitch 90 deg).
  const Eigen::VectorXd pitch = s.truth[2].col(1);
  EXPECT_GT(pitch.maxCoeff() - pitch.minCoeff(), 20.0 * kPi / 180.0);
  EXPECT_GT(pitch.maxCoeff(), 75.0 * kPi / 180.0);
  // Targets: 35 finite joint angles.
  EXPECT_EQ(s.y.cols(), 35);
  EXPECT_TRUE(s.y.allFinite());
}

TEST(SensorsData, RecoversTheOffsetOfAShiftedLog) {
  REQUIRE_DATA();
  SynthesisOptions o;
  o.rate_hz = 30.0;
  o.seed = 7;
  // Gravity features: a sub-frame resampling error near the pitch singularity would move roll a lot.
  o.representation = FeatureRepresentation::kGravity;
  const io::ManifestEntry e = entry("cmu.yaml", "08_04");
  const SequenceData virt = build_entry(e, o);  // default noise: what a real sensor would log
  // A log on another clock: utime = (mocap time + 12.3456 s) * 1e6, trimmed at both ends.
  const double shift = 12.3456;
  io::SensorLog log = sequence_sensor_log(virt, site_names(o.layout), static_cast<std::int64_t>(shift * 1e6));
  const std::size_t drop = 4 * 10;  // 10 frames x 4 sites at each end
  log.samples = std::vector<SiteSample>(log.samples.begin() + static_cast<long>(drop),
                                        log.samples.end() - static_cast<long>(drop));
  BvhOptions bvh;
  const Motion motion = load_bvh(e.path, bvh);
  const BodyModel model = io::load_body_model(e.body_model_path);
  const SequenceData real =
      synthesize_sequence(motion, model, o, e.actor, e.activity, e.sequence, 0, -1, &log);
  ASSERT_TRUE(real.alignment.has_value());
  EXPECT_NEAR(real.alignment->offset_s, -shift, 1.0 / 30.0);
  EXPECT_GT(real.alignment->correlation, 0.95);
  EXPECT_NEAR(real.alignment->frames_dropped, 20, 2);
  // The aligned readings are the logged ones: features match the virtual take's on the kept frames.
  const int first = 10;
  double worst = 0;
  for (int k = 5; k < real.frames() - 5; ++k)
    worst = std::max(worst, (real.x.row(k) - virt.x.row(k + first)).cwiseAbs().maxCoeff());
  EXPECT_LT(worst, 0.03);  // unit-vector components
}

TEST(SensorsData, ShortTakeAndDeterministicNoise) {
  REQUIRE_DATA();
  SynthesisOptions o;
  o.representation = FeatureRepresentation::kGravity;
  const io::ManifestEntry e = entry("bandai_namco.yaml", "wave-left-hand_011", "active");
  const SequenceData a = build_entry(e, o);
  EXPECT_EQ(a.frames(), 19);
  EXPECT_EQ(a.x.cols(), 12);
  for (int k = 0; k < a.frames(); ++k)
    for (int s = 0; s < 4; ++s) EXPECT_NEAR((a.x.block<1, 3>(k, 3 * s).norm()), 1.0, 1e-9);
  EXPECT_EQ(build_entry(e, o).x, a.x);  // same seed, same noise
  o.seed = 2;
  EXPECT_NE(build_entry(e, o).x, a.x);
}

// Entries of one actor across the manifest (every 10th: all activities, short and long takes).
std::vector<io::ManifestEntry> some_entries(const std::string& actor) {
  io::ManifestOptions mo;
  mo.data_root = data_root();
  std::vector<io::ManifestEntry> out;
  const io::Manifest m = io::load_manifest(manifest_path("bandai_namco.yaml"), mo);
  for (const auto& e : m.entries)
    if (e.actor == actor && e.index % 10 == 0) out.push_back(e);
  return out;
}

void expect_same_take(const SequenceData& a, const SequenceData& b, const std::string& what) {
  EXPECT_EQ(a.sequence, b.sequence) << what;
  EXPECT_EQ(a.activity, b.activity) << what;
  EXPECT_EQ(a.source, b.source) << what;
  EXPECT_EQ(a.frame_rate, b.frame_rate) << what;
  EXPECT_EQ(a.time, b.time) << what;
  EXPECT_EQ(a.x, b.x) << what;
  EXPECT_EQ(a.y, b.y) << what;
  ASSERT_EQ(a.readings.size(), b.readings.size()) << what;
  for (std::size_t s = 0; s < a.readings.size(); ++s) {
    EXPECT_EQ(a.readings[s], b.readings[s]) << what << " site " << s;
    EXPECT_EQ(a.truth[s], b.truth[s]) << what << " site " << s;
  }
}

// The takes are built on worker threads: for any thread count the set is the one of building every
// entry alone, in manifest order, and the progress callbacks come one at a time, counting up.
TEST(SensorsData, TrainingSetIsTheSameForAnyNumberOfThreads) {
  REQUIRE_DATA();
  const std::vector<io::ManifestEntry> entries = some_entries("normal");
  ASSERT_GE(entries.size(), 10U);
  SynthesisOptions o;
  o.representation = FeatureRepresentation::kGravity;
  o.rate_hz = 30.0;
  std::vector<SequenceData> alone;
  for (const auto& e : entries) alone.push_back(build_entry(e, o));
  for (unsigned threads : {1U, 2U, 3U, 0U}) {
    std::vector<int> done;
    std::vector<std::string> reported;
    std::atomic<int> inside{0};
    bool overlapped = false;
    const TrainingSet set = build_training_set(
        entries, o,
        [&](int d, int total, const io::ManifestEntry& e) {
          overlapped = overlapped || inside.fetch_add(1) != 0;
          EXPECT_EQ(total, static_cast<int>(entries.size()));
          done.push_back(d);
          reported.push_back(e.sequence);
          inside.fetch_sub(1);
        },
        threads);
    const std::string what = std::to_string(threads) + " threads";
    EXPECT_FALSE(overlapped) << what;
    ASSERT_EQ(set.sequences.size(), entries.size()) << what;
    EXPECT_EQ(set.target_names.size(), 35U);
    for (std::size_t i = 0; i < entries.size(); ++i)
      expect_same_take(set.sequences[i], alone[i], what + ", entry " + std::to_string(i));
    std::vector<int> one_to_n(entries.size());
    std::iota(one_to_n.begin(), one_to_n.end(), 1);
    EXPECT_EQ(done, one_to_n) << what;
    std::vector<std::string> expected;
    for (const auto& e : entries) expected.push_back(e.sequence);
    std::sort(reported.begin(), reported.end());
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(reported, expected) << what;  // every entry once
  }
}

// A failing entry still fails the set with its own message, the first failing entry in manifest order
// winning, whether the failure is in the take (BVH) or in its body model, and for any thread count.
TEST(SensorsData, TrainingSetReportsTheFirstFailingEntry) {
  REQUIRE_DATA();
  const fs::path dir = fs::temp_directory_path() / ("imupose_build_set_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::vector<io::ManifestEntry> good = some_entries("active");
  ASSERT_GE(good.size(), 10U);
  const std::string truncated = (dir / "truncated.bvh").string();
  {
    std::ifstream in(good[3].path, std::ios::binary);
    std::string head(1500, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    std::ofstream(truncated, std::ios::binary) << head.substr(0, static_cast<std::size_t>(in.gcount()));
  }
  SynthesisOptions o;
  o.rate_hz = 30.0;
  std::vector<io::ManifestEntry> bad = good;
  bad[3].path = truncated;
  bad[7].path = (dir / "missing.bvh").string();
  const std::string bvh_error = test::error_message([&] { (void)build_entry(bad[3], o); });
  ASSERT_NE(bvh_error, "(no error)");
  std::vector<io::ManifestEntry> no_model = good;
  no_model[5].body_model_path.clear();
  const std::string model_error = test::error_message([&] { (void)build_entry(no_model[5], o); });
  EXPECT_NE(model_error.find("no body model resolved"), std::string::npos) << model_error;
  std::vector<io::ManifestEntry> both = bad;  // the take at 3 fails before the body model at 5
  both[5].body_model_path.clear();
  for (unsigned threads : {1U, 2U, 4U}) {
    const std::string what = std::to_string(threads) + " threads";
    int calls = 0;
    EXPECT_EQ(test::error_message([&] { (void)build_training_set(bad, o, {}, threads); }), bvh_error) << what;
    EXPECT_EQ(test::error_message([&] {
                (void)build_training_set(
                    no_model, o, [&](int, int, const io::ManifestEntry&) { ++calls; }, threads);
              }),
              model_error)
        << what;
    EXPECT_EQ(calls, 5) << what;  // the entries before the failing body model were built
    EXPECT_EQ(test::error_message([&] { (void)build_training_set(both, o, {}, threads); }), bvh_error)
        << what;
  }
  fs::remove_all(dir);
}

TEST(SensorsData, PosesynthWritesAWellFormedCsvAndLog) {
  REQUIRE_DATA();
#ifdef IMUPOSE_POSESYNTH
  const std::string exe = IMUPOSE_POSESYNTH;
#else
  const std::string exe;
  GTEST_SKIP() << "posesynth is not built in this configuration (IMUPOSE_BUILD_APPS off)";
#endif
  const fs::path dir = fs::temp_directory_path() / ("imupose_posesynth_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string bvh = data_root() + "/bandai-namco-2/walk/dataset-2_walk_elderly_003.bvh";
  const std::string out = (dir / "walk.csv").string(), log = (dir / "walk_log.csv").string();
  const std::string cmd = exe + " --bvh " + bvh +
                          " --sensors 2 --features gravity --noise white:1 --activity walk" + " --out " +
                          out + " --sensor-log " + log + " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const io::TabularData t = io::to_tabular(io::read_csv(out), true);
  EXPECT_EQ(t.feature_names, (std::vector<std::string>{"left_wrist.gx", "left_wrist.gy", "left_wrist.gz",
                                                       "right_shin.gx", "right_shin.gy", "right_shin.gz"}));
  EXPECT_EQ(t.target_names.size(), 35u);
  EXPECT_GT(t.x.rows(), 300);
  EXPECT_TRUE(t.has_activity && t.activity.front() == "walk");
  EXPECT_EQ(t.sequence.front(), "dataset-2_walk_elderly_003");
  const io::SensorLog l = io::read_sensor_log(log);
  EXPECT_EQ(l.sites, (std::vector<std::string>{"left_wrist", "right_shin"}));
  EXPECT_EQ(l.samples.size(), static_cast<std::size_t>(2 * t.x.rows()));
  EXPECT_EQ(l.samples[2].utime - l.samples[0].utime, 33333);  // 30 fps
  // The CSV's features are the log's readings turned into gravity vectors.
  EXPECT_TRUE(t.x.row(5).head<3>().transpose().isApprox(gravity_in_sensor(l.samples[10].ypr), 1e-12));

  // Bad input: exit code 2, nothing written.
  const std::string bad_out = (dir / "bad.csv").string();
  const int rc = std::system(
      (exe + " --bvh " + dir.string() + "/missing.bvh --out " + bad_out + " 2>/dev/null").c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  EXPECT_FALSE(fs::exists(bad_out));
  const int rc2 =
      std::system((exe + " --bvh " + bvh + " --sensors 5 --out " + bad_out + " 2>/dev/null").c_str());
  EXPECT_EQ(WEXITSTATUS(rc2), 2);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace imupose::dataset
