// poseeval: the experiments of the paper's Section 3 on the motion-capture data (see eval/study.hpp),
// writing report.md, report.json and SVG plots. Thin: parse the command line, load, run, write.
#include <CLI/CLI.hpp>

#include "imupose/core/error.hpp"
#include "imupose/motion/sensor_features.hpp"
#include "imupose/motion/sensor_noise.hpp"
#include "imupose/motion/virtual_sensor.hpp"

#include <sys/resource.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "dataset/dataset_loader.hpp"
#include "eval/study.hpp"
#include "eval/study_report.hpp"
#include "io/noise_yaml.hpp"

namespace {

using Clock = std::chrono::steady_clock;
namespace ev = imupose::eval;

std::string default_data_root() {
  if (const char* env = std::getenv("IMUPOSE_DATA_ROOT"); env != nullptr && *env != '\0') return env;
  return std::string(IMUPOSE_SOURCE_DIR) + "/../shared/data";
}

std::vector<std::string> site_names(int count) {
  std::vector<std::string> out;
  for (imupose::BodySite s : imupose::sensor_layout(count)) out.emplace_back(imupose::site_name(s));
  return out;
}

struct Cli {
  std::string data_root = default_data_root();
  std::string bench_manifest = std::string(IMUPOSE_SOURCE_DIR) + "/models/manifests/bandai_namco.yaml";
  std::string walk_manifest = std::string(IMUPOSE_SOURCE_DIR) + "/models/manifests/cmu.yaml";
  std::string out_dir = "poseeval-report";
  std::string noise = "default";
  std::string features = "gravity";
  std::string kernel = "iso";
  std::uint64_t seed = 1;
  double rate = 30.0;
  double walk_rate = 60.0;
  std::vector<std::string> walk_subjects{"07", "08"};
  ev::StudyOptions study;
  bool quiet = false;
  std::string render;  ///< re-render from this report.json only
};

void add_options(CLI::App& app, Cli& c) {
  app.add_option("--data-root", c.data_root,
                 "root of the recordings (default $IMUPOSE_DATA_ROOT or ../shared/data)");
  app.add_option("--benchmark-manifest", c.bench_manifest, "multi-activity benchmark manifest (Bandai)");
  app.add_option("--walking-manifest", c.walk_manifest,
                 "per-person walking manifest (CMU; its walk entries are used); '' to skip");
  app.add_option("--walking-subjects", c.walk_subjects, "CMU subjects of the walking experiments")
      ->delimiter(',');
  app.add_option("--out,-o", c.out_dir, "output folder for report.md, report.json and the SVG plots");
  app.add_option("--noise", c.noise, "sensor noise: none | default | white:DEG | noise YAML file");
  app.add_option("--seed", c.seed, "noise seed");
  app.add_option("--rate", c.rate, "benchmark frame rate [Hz] (Bandai: 30 native)");
  app.add_option("--walking-rate", c.walk_rate, "walking (CMU, 120 Hz native) frame rate [Hz]");
  app.add_option("--features", c.features, "sensor features: gravity | pitch_roll")
      ->check(CLI::IsMember({"gravity", "pitch_roll"}));
  app.add_option("--kernel", c.kernel, "GP kernel: iso (paper) | ard")->check(CLI::IsMember({"iso", "ard"}));
  ev::StudyOptions& so = c.study;
  app.add_option("--max-train-frames", so.max_train_frames,
                 "GP/baseline training frames per activity (subsample)");
  app.add_option("--svm-frames", so.svm_frames_per_activity, "SVM training frames per activity");
  app.add_option("--window", so.window, "activity window length [frames] (Eq. 7)");
  app.add_option("--threads", so.threads, "worker threads (0: all cores)");
  app.add_option("--max-folds", so.max_folds, "limit leave-one-out folds per person (0: all)");
  app.add_option(
         "--sections", so.sections,
         "experiments to run (default all): activity (3.2-3.4), sensors, training-size, chronological")
      ->delimiter(',')
      ->check(CLI::IsMember(ev::kSectionNames));
  app.add_flag("--quick", so.quick, "CI subset: one actor, 3 folds, fewer training sizes");
  app.add_flag("--quiet,-q", c.quiet, "no progress on stderr");
  app.add_option("--render", c.render,
                 "only re-render report.md and the SVG plots into --out from an existing report.json "
                 "(no study is run)")
      ->check(CLI::ExistingFile);
}

// --render: report.json -> StudyResult -> report files.
int render_only(const Cli& c, const std::function<void(const std::string&)>& log) {
  try {
    std::ifstream in(c.render);
    const auto result = nlohmann::json::parse(in).get<ev::StudyResult>();
    for (const auto& f : ev::write_study_report(result, c.out_dir)) log("wrote " + f);
    return 0;
  } catch (const nlohmann::json::exception& e) {
    std::cerr << "poseeval: " << c.render << ": not a poseeval report.json: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "poseeval: " << e.what() << "\n";
    return 2;
  }
}

struct Datasets {
  imupose::dataset::Dataset benchmark, walking;
  bool have_walking = false;
};

Datasets load_datasets(const Cli& c, const std::function<void(const std::string&)>& log) {
  imupose::dataset::LoadOptions lo;
  lo.data_root = c.data_root;
  lo.seed = c.seed;
  lo.rate_hz = c.rate;
  lo.representation = imupose::parse_feature_representation(c.features);
  lo.noise = imupose::io::noise_from_spec(c.noise);
  if (c.study.quick) lo.actors = {"normal"};
  int last = -1;
  lo.progress = [&](int done, int total) {
    if (done * 10 / total != last) {
      last = done * 10 / total;
      log("  loaded " + std::to_string(done) + "/" + std::to_string(total) + " takes");
    }
  };
  Datasets d;
  log("loading benchmark " + c.bench_manifest);
  d.benchmark = imupose::dataset::load_dataset(c.bench_manifest, lo);
  if (!c.walk_manifest.empty()) {
    imupose::dataset::LoadOptions wl = lo;
    wl.rate_hz = c.walk_rate;
    wl.activities = {"walk"};
    wl.actors = c.study.quick ? std::vector<std::string>{c.walk_subjects.front()} : c.walk_subjects;
    last = -1;
    log("loading walking " + c.walk_manifest);
    d.walking = imupose::dataset::load_dataset(c.walk_manifest, wl);
    d.have_walking = true;
  }
  return d;
}

// Loads, runs the study, writes the report.
void run(const Cli& c, int argc, char** argv, Clock::time_point t0,
         const std::function<void(const std::string&)>& log) {
  const Datasets data = load_datasets(c, log);
  ev::StudyInputs in;
  in.benchmark = &data.benchmark;
  in.walking = data.have_walking ? &data.walking : nullptr;
  in.layouts = {site_names(4), site_names(3), site_names(2)};
  in.layout_names = {"4", "3", "2"};
  ev::StudyOptions so = c.study;
  so.log = log;
  so.ard = c.kernel == "ard";
  ev::StudyResult result = ev::run_study(in, so);
  std::string cmd;
  for (int i = 0; i < argc; ++i) cmd += (i ? " " : "") + std::string(argv[i]);
  result.run = ev::RunInfo{c.noise, c.seed, c.features, c.rate, c.walk_rate, cmd, c.data_root};
  result.timing.wall_seconds_including_loading = std::chrono::duration<double>(Clock::now() - t0).count();
  // CPU time of the process (all threads): on a shared machine the wall time depends on the load.
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  result.timing.cpu_seconds = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                              1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  for (const auto& f : ev::write_study_report(result, c.out_dir)) log("wrote " + f);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "poseeval: reproduce the experiments of Section 3 (known activity, classification, combined "
      "sequences, sensor count, training size, chronological split, baselines) on motion-capture data"};
  Cli c;
  add_options(app, c);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const auto t0 = Clock::now();
  const std::function<void(const std::string&)> log = [&](const std::string& s) {
    if (c.quiet) return;
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    std::cerr << "[" << static_cast<int>(t) << " s] " << s << std::endl;
  };
  if (!c.render.empty()) return render_only(c, log);
  if (!std::filesystem::is_directory(c.data_root)) {
    std::cerr << "poseeval: data root '" << c.data_root
              << "' is not a folder (set --data-root or IMUPOSE_DATA_ROOT)\n";
    return 2;
  }
  try {
    run(c, argc, argv, t0, log);
    return 0;
  } catch (const imupose::InvalidArgument& e) {
    std::cerr << "poseeval: " << e.what() << "\n";
    return 2;
  } catch (const imupose::Error& e) {
    // FormatError, missing/unreadable files and other input problems: bad input, not a bug.
    std::cerr << "poseeval: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "poseeval: internal error: " << e.what() << "\n";
    return 1;
  }
}
