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

#include "cli/batch_memory.hpp"
#include "cli/numeric_option.hpp"
#include "cli/tool_chain_defaults.hpp"
#include "cli/tool_main.hpp"
#include "dataset/dataset_loader.hpp"
#include "eval/study.hpp"
#include "eval/study_report.hpp"
#include "io/noise_yaml.hpp"
#include "io/output_set.hpp"

namespace {

using Clock = std::chrono::steady_clock;
namespace ev = imupose::eval;
namespace cli = imupose::cli;
namespace fs = std::filesystem;

const cli::RealRange kRateRange{1.0, 1000.0, "Hz"};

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
  std::string features = cli::kDefaultFeatures;
  std::string kernel = "isotropic";
  std::uint64_t seed = 1;
  double rate = 30.0;
  double walk_rate = 60.0;
  std::vector<std::string> walk_subjects{"07", "08"};
  ev::StudyOptions study;
  // The study's "0: all" encodings, spelled on the command line (nullopt: all).
  std::optional<int> max_train_frames = ev::StudyOptions{}.max_train_frames;
  std::optional<int> max_folds;
  std::optional<unsigned> threads;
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
  cli::add_integer(app, "--seed", c.seed, {0, INT64_MAX, ""}, "noise seed;");
  cli::add_real(app, "--rate", c.rate, kRateRange, "benchmark frame rate (Bandai: 30 native);");
  cli::add_real(app, "--walking-rate", c.walk_rate, kRateRange, "walking (CMU, 120 Hz native) frame rate;");
  app.add_option("--features", c.features, "sensor features: gravity | pitch_roll")
      ->check(CLI::IsMember({"gravity", "pitch_roll"}));
  app.add_option("--kernel", c.kernel, "GP kernel: isotropic (the paper's, Eq. 1) | ard")
      ->check(CLI::IsMember({"isotropic", "ard"}));
  ev::StudyOptions& so = c.study;
  cli::add_integer(app, "--max-train-frames", c.max_train_frames, {1, cli::kMaxGpFramesPerActivity, "frames"},
                   {"all", "every frame"}, "GP/baseline training frames per activity (even subsample);");
  cli::add_integer(app, "--svm-frames", so.svm_frames_per_activity,
                   {1, cli::kMaxSvmFramesPerActivity, "frames"}, "SVM training frames per activity;");
  // The same name as posetrain's: a length in frames (posetrain's --window is the weighting mode).
  cli::add_integer(app, "--window-frames", so.window, {1, cli::kMaxWindowFrames, "frames"},
                   "activity window length w (Eq. 7);");
  cli::add_integer(app, "--threads", c.threads, {1, 1024, ""}, {"all", "one per core"}, "worker threads;");
  cli::add_integer(app, "--max-folds", c.max_folds, {1, 100'000, ""}, {"all", "every take"},
                   "leave-one-out folds per person;");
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

// Stages the report's files in --out and commits them together.
void write_report(imupose::io::OutputSet& outputs, const ev::StudyResult& result, const Cli& c,
                  bool with_json, const std::function<void(const std::string&)>& log) {
  for (const ev::ReportFile& f : ev::study_report_files(result, with_json))
    outputs.stage((fs::path(c.out_dir) / f.name).string(), f.content);
  for (const auto& f : outputs.commit()) log("wrote " + f);
}

// --render: report.json -> StudyResult -> report.md and the plots (report.json itself is the input,
// so it is not written again).
int render_only(const Cli& c, imupose::io::OutputSet& outputs,
                const std::function<void(const std::string&)>& log) {
  std::ifstream in(c.render);
  ev::StudyResult result;
  try {
    result = nlohmann::json::parse(in).get<ev::StudyResult>();
  } catch (const nlohmann::json::exception& e) {
    throw imupose::FormatError(c.render + ": not a poseeval report.json (" + e.what() + ")");
  }
  write_report(outputs, result, c, false, log);
  return cli::kExitOk;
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
void run(const Cli& c, imupose::io::OutputSet& outputs, int argc, char** argv, Clock::time_point t0,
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
  so.max_train_frames = c.max_train_frames.value_or(0);
  so.max_folds = c.max_folds.value_or(0);
  so.threads = c.threads.value_or(0);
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
  write_report(outputs, result, c, true, log);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "poseeval: reproduce the experiments of Section 3 (known activity, classification, combined "
      "sequences, sensor count, training size, chronological split, baselines) on motion-capture data"};
  cli::standard_options(app, "poseeval");
  Cli c;
  add_options(app, c);
  if (const auto rc = cli::parse(app, argc, argv)) return *rc;
  const auto t0 = Clock::now();
  const std::function<void(const std::string&)> log = [&](const std::string& s) {
    if (c.quiet) return;
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    std::cerr << "[" << static_cast<int>(t) << " s] " << s << std::endl;
  };
  cli::keep_freed_memory_for_reuse();
  return cli::run_tool("poseeval", [&] {
    imupose::io::OutputSet outputs;
    outputs.add_input("--render", c.render);
    outputs.add_folder("--out", c.out_dir);
    if (!c.render.empty()) return render_only(c, outputs, log);
    if (!fs::is_directory(c.data_root))
      throw imupose::InvalidArgument("data root '" + c.data_root +
                                     "' is not a folder (set --data-root or IMUPOSE_DATA_ROOT)");
    run(c, outputs, argc, argv, t0, log);
    return cli::kExitOk;
  });
}
