// The --quick study end to end on the real recordings (label "data"): the Bandai benchmark (one
// actor, three folds) and CMU subject 7 walking, 1° white noise; asserts loose bounds, normalised
// confusion rows and well-formed report files.
#include "dataset/dataset_loader.hpp"
#include "eval/study.hpp"
#include "eval/study_report.hpp"
#include "report/xml_check.hpp"

#include "imupose/motion/virtual_sensor.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ev = imupose::eval;

namespace {
std::vector<std::string> sites(int n) {
  std::vector<std::string> out;
  for (auto s : imupose::sensor_layout(n)) out.emplace_back(imupose::site_name(s));
  return out;
}
}  // namespace

TEST(StudyData, QuickStudyOnRealRecordings) {
  const char* root = std::getenv("IMUPOSE_DATA_ROOT");
  if (root == nullptr || !std::filesystem::is_directory(std::string(root) + "/bandai-namco-2"))
    GTEST_SKIP() << "IMUPOSE_DATA_ROOT (" << (root ? root : "unset") << ") has no bandai-namco-2 folder";
  imupose::dataset::LoadOptions lo;
  lo.data_root = root;
  lo.noise = imupose::NoiseParams::white(M_PI / 180.0);
  lo.actors = {"normal"};
  const imupose::dataset::Dataset bench = imupose::dataset::load_dataset(
      std::string(IMUPOSE_SOURCE_DIR) + "/models/manifests/bandai_namco.yaml", lo);
  ASSERT_EQ(bench.takes.size(), 120u);
  imupose::dataset::LoadOptions wl = lo;
  wl.actors = {"07"};
  wl.activities = {"walk"};
  wl.rate_hz = 60;
  const imupose::dataset::Dataset walk =
      imupose::dataset::load_dataset(std::string(IMUPOSE_SOURCE_DIR) + "/models/manifests/cmu.yaml", wl);
  ASSERT_EQ(walk.takes.size(), 9u);
  ev::StudyInputs in;
  in.benchmark = &bench;
  in.walking = &walk;
  in.layouts = {sites(4), sites(3), sites(2)};
  in.layout_names = {"4", "3", "2"};
  ev::StudyOptions o;
  o.quick = true;
  const ev::StudyResult r = ev::run_study(in, o);
  ASSERT_TRUE(r.known_activity && r.classification && r.combined && r.sensors && r.training_size &&
              r.chronological);

  // Loose bounds: the reference implementation reached ~1.7° (GP) and ~5.4° (mean pose) here.
  const ev::CellSummary& overall = r.known_activity->overall;
  ASSERT_TRUE(overall.gp && overall.mean_pose && overall.nn && overall.ridge);
  const double gp = overall.gp->mean;
  const double mp = overall.mean_pose->mean;
  EXPECT_TRUE(std::isfinite(gp));
  EXPECT_LT(gp, 3.0);
  EXPECT_LT(gp, 0.6 * mp);
  for (const auto* b : {&*overall.nn, &*overall.ridge}) {
    EXPECT_TRUE(std::isfinite(b->mean));
    EXPECT_LT(b->mean, mp);
  }
  EXPECT_GT(r.classification->frame_svm.accuracy, 0.8);
  for (const auto* c : {&r.classification->frame_svm, &r.classification->window, &r.classification->hmm}) {
    for (const auto& row : c->row_normalised) {
      double s = 0;
      for (double v : row) s += v;
      EXPECT_NEAR(s, 1.0, 1e-9);
    }
  }
  EXPECT_LT(r.combined->overall.error.window.mean, 4.0);
  EXPECT_LT(r.combined->overall.error.oracle.mean, 3.0);
  ASSERT_EQ(r.sensors->size(), 6u);  // CMU 07 and Bandai normal, 3 layouts each
  for (const auto& s : *r.sensors) {
    ASSERT_TRUE(s.errors.gp && s.errors.mean_pose);
    EXPECT_LT(s.errors.gp->mean, 5.0);
    EXPECT_LT(s.errors.gp->mean, s.errors.mean_pose->mean);
  }
  EXPECT_EQ(r.training_size->size(), 3u);
  ASSERT_TRUE(r.chronological->overall.gp);
  EXPECT_TRUE(std::isfinite(r.chronological->overall.gp->mean));

  const auto dir = std::filesystem::temp_directory_path() / ("imupose_quick_" + std::to_string(::getpid()));
  const auto files = ev::write_study_report(r, dir.string());
  ASSERT_GE(files.size(), 9u);
  for (const auto& f : files) {
    std::ifstream file(f);
    std::stringstream ss;
    ss << file.rdbuf();
    const std::string text = ss.str();
    ASSERT_FALSE(text.empty()) << f;
    if (f.size() > 4 && f.substr(f.size() - 4) == ".svg") {
      const auto chk = imupose::report::check_xml(text);
      EXPECT_TRUE(chk.ok) << f << ": " << chk.error;
    }
    if (f.size() > 5 && f.substr(f.size() - 5) == ".json") {
      EXPECT_TRUE(nlohmann::json::accept(text)) << f;
    }
  }
  std::filesystem::remove_all(dir);
}
