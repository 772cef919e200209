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
double num(const nlohmann::json& j, const char* ptr) {
  const auto& v = j.at(nlohmann::json::json_pointer(ptr));
  return v.is_number() ? v.get<double>() : std::nan("");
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
  const nlohmann::json r = ev::run_study(in, o);

  // Loose bounds: the reference implementation reached ~1.7° (GP) and ~5.4° (mean pose) here.
  const double gp = num(r, "/known_activity/overall/gp/mean");
  const double mp = num(r, "/known_activity/overall/mean_pose/mean");
  EXPECT_TRUE(std::isfinite(gp));
  EXPECT_LT(gp, 3.0);
  EXPECT_LT(gp, 0.6 * mp);
  for (const char* m : {"nn", "ridge"}) {
    const double b = r.at("known_activity").at("overall").at(m).at("mean").get<double>();
    EXPECT_TRUE(std::isfinite(b)) << m;
    EXPECT_LT(b, mp) << m;
  }
  EXPECT_GT(num(r, "/classification/frame_svm/accuracy"), 0.8);
  for (const char* k : {"frame_svm", "window", "hmm"}) {
    for (const auto& row : r.at("classification").at(k).at("row_normalised")) {
      double s = 0;
      for (const auto& v : row) s += v.get<double>();
      EXPECT_NEAR(s, 1.0, 1e-9) << k;
    }
  }
  EXPECT_LT(num(r, "/combined/overall/error/window/mean"), 4.0);
  EXPECT_LT(num(r, "/combined/overall/error/oracle/mean"), 3.0);
  ASSERT_EQ(r.at("sensors").size(), 6u);  // CMU 07 and Bandai normal, 3 layouts each
  for (const auto& s : r.at("sensors")) {
    EXPECT_LT(s.at("gp").at("mean").get<double>(), 5.0);
    EXPECT_LT(s.at("gp").at("mean").get<double>(), s.at("mean_pose").at("mean").get<double>());
  }
  EXPECT_EQ(r.at("training_size").size(), 3u);
  EXPECT_TRUE(std::isfinite(num(r, "/chronological/overall/gp/mean")));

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
