// posetrain: trains a person-specific model (one GP per activity + the activity SVM) and writes the
// binary model file. Input: a tabular CSV (x:/y: columns, optional activity and sequence columns), or a
// dataset manifest of motion-capture recordings and the person (actor) to train for.
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <string>

#include "cli/batch_memory.hpp"
#include "cli/numeric_option.hpp"
#include "cli/stage_progress.hpp"
#include "cli/tool_chain_defaults.hpp"
#include "cli/tool_main.hpp"
#include "imupose/core/error.hpp"
#include "imupose/model/model_file.hpp"
#include "io/csv_table.hpp"
#include "io/noise_yaml.hpp"
#include "io/output_set.hpp"
#include "train/feature_layout.hpp"
#include "train/model_training.hpp"
#include "train/person_trainer.hpp"

namespace {

namespace ic = imupose::cli;

// Per-activity frame caps when --max-frames is not given: the manifest path subsamples takes of many
// minutes (the GP is O(M^3)); a CSV is taken whole, as its author prepared it.
constexpr long kManifestMaxFrames = 500;

struct Cli {
  std::string csv;
  std::string body_model;
  std::string manifest;
  std::string actor;
  std::vector<std::string> activities;
  std::vector<std::string> sites;
  std::string data_root;
  std::optional<double> rate = 30.0;
  std::string noise = "default";
  std::string features = ic::kDefaultFeatures;
  std::string window = "histogram";
  int window_frames = 15;
  int svm_frames = imupose::train::PersonTrainOptions{}.svm_frames_per_activity;
  std::uint64_t seed = 1;
  std::string out;
  std::string report;
  std::string kernel = "isotropic";
  std::string optimizer = "bfgs";
  bool no_standardize = false;
  double min_gamma = 0.0;
  double min_gamma_fraction = 1e-2;
  int max_iterations = 200;
  int restarts = 0;
  std::optional<long> max_frames;  ///< nullopt: all frames (given as "all") or the mode's default
  bool max_frames_given = false;
  bool no_classifier = false;
  int svm_folds = 5;
  std::optional<unsigned> threads;  ///< nullopt: all cores
  bool quiet = false;
};

void stage_model_and_report(imupose::io::OutputSet& outputs, const Cli& cli, const imupose::Model& model,
                            const nlohmann::json* report) {
  outputs.stage_with(cli.out, [&](const std::string& tmp) { imupose::save_model(model, tmp); });
  if (report != nullptr) outputs.stage(cli.report, report->dump(2) + "\n");
  outputs.commit();
}

imupose::GpOptimizer gp_optimizer(const Cli& cli) {
  return cli.optimizer == "cg" ? imupose::GpOptimizer::kCg : imupose::GpOptimizer::kBfgs;
}

long max_frames_for(const Cli& cli, long mode_default) {
  if (!cli.max_frames_given) return mode_default;
  return cli.max_frames.value_or(0);  // 0: every frame, as the trainers take it
}

int train_from_manifest(const Cli& cli, const imupose::WindowSettings& window, bool tty,
                        imupose::io::OutputSet& outputs) {
  imupose::train::PersonTrainOptions opt;
  opt.actor = cli.actor;
  opt.activities = cli.activities;
  opt.sites = cli.sites;
  opt.data_root = cli.data_root;
  opt.rate_hz = cli.rate.value_or(0.0);
  opt.max_frames_per_activity = static_cast<int>(max_frames_for(cli, kManifestMaxFrames));
  opt.svm_frames_per_activity = cli.svm_frames;
  opt.ard = cli.kernel == "ard";
  opt.optimizer = gp_optimizer(cli);
  opt.representation = imupose::parse_feature_representation(cli.features);
  opt.noise = imupose::io::noise_from_spec(cli.noise);
  opt.seed = cli.seed;
  opt.window = window;
  opt.probability = window.mode == imupose::WindowMode::kHmm;
  opt.svm_folds = cli.svm_folds;
  opt.threads = cli.threads.value_or(0);
  imupose::train::TrainProgressFn progress;
  ic::StageProgress printer("posetrain", tty, std::cerr);
  if (!cli.quiet)
    progress = [&printer](const imupose::train::TrainProgress& p) {
      printer.update(p.stage, p.item, p.done, p.total);
    };
  const auto result = imupose::train::train_person_model(cli.manifest, opt, progress);
  printer.finish();
  auto j = imupose::train::training_report_json(result);
  j["model"] = cli.out;
  j["manifest"] = cli.manifest;
  j["actor"] = cli.actor;
  stage_model_and_report(outputs, cli, result.model, cli.report.empty() ? nullptr : &j);
  if (!cli.quiet) {
    std::cout << imupose::train::format_training_summary(result);
    std::cout << "model written to " << cli.out << "\n";
  }
  return ic::kExitOk;
}

// Inputs and outputs, checked before any data is read: a bad --out or --report fails in
// milliseconds, not after the training.
void register_paths(imupose::io::OutputSet& outputs, const Cli& cli) {
  outputs.add_input("--csv", cli.csv);
  outputs.add_input("--manifest", cli.manifest);
  if (std::filesystem::is_regular_file(cli.noise)) outputs.add_input("--noise", cli.noise);
  outputs.add_file("--out", cli.out);
  if (!cli.report.empty()) outputs.add_file("--report", cli.report);
}

int train(Cli& cli) {
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  imupose::WindowSettings window;
  window.mode = imupose::parse_window_mode(cli.window);
  window.frames = cli.window_frames;
  imupose::io::OutputSet outputs;
  register_paths(outputs, cli);
  if (!cli.manifest.empty()) return train_from_manifest(cli, window, tty, outputs);
  const auto data = imupose::io::to_tabular(imupose::io::read_csv(cli.csv), true);
  imupose::train::TrainingFrames frames{data.x, data.y, data.activity, data.sequence};

  imupose::ModelMetadata md;
  md.feature_names = data.feature_names;
  md.joint_names = data.target_names;
  const auto layout = imupose::train::infer_feature_layout(data.feature_names);
  md.feature_representation = layout.representation;
  md.sensor_sites = layout.sites;
  md.units = "rad";
  md.body_model = cli.body_model;
  md.tool = "posetrain";
  md.tool_version = IMUPOSE_VERSION;
  md.extra.emplace_back("source_csv", cli.csv);
  if (layout.representation.empty() && !cli.quiet)
    std::cerr
        << "posetrain: note: feature names are not <site>.pitch/.roll or <site>.gx/.gy/.gz: the model is "
           "usable offline (posepredict) but poseserver cannot compute its features\n";

  imupose::train::TrainOptions opt;
  opt.gp.kernel = cli.kernel == "ard" ? imupose::KernelKind::kArd : imupose::KernelKind::kIsotropic;
  opt.gp.standardize_inputs = !cli.no_standardize;
  opt.gp.min_gamma = cli.min_gamma;
  opt.gp.min_gamma_fraction = cli.min_gamma_fraction;
  opt.gp.optimizer = gp_optimizer(cli);
  opt.gp.cg.max_iterations = cli.max_iterations;
  opt.gp.bfgs.max_iterations = cli.max_iterations;
  opt.gp.restarts = cli.restarts;
  opt.max_frames_per_activity = max_frames_for(cli, 0);
  opt.svm.probability = window.mode == imupose::WindowMode::kHmm;
  opt.train_classifier = !cli.no_classifier;
  opt.svm.folds = cli.svm_folds;
  opt.svm.threads = cli.threads.value_or(0);
  opt.threads = cli.threads.value_or(0);

  imupose::train::ProgressFn progress;
  ic::StageProgress printer("posetrain", tty, std::cerr);
  if (!cli.quiet) {
    progress = [&printer](const std::string& stage, const std::string& message) {
      printer.update(stage, message);
    };
    std::cerr << "posetrain: " << data.x.rows() << " frames, " << data.x.cols() << " features, "
              << data.y.cols() << " outputs from " << cli.csv << "\n";
  }
  auto result = imupose::train::train_model(frames, md, opt, progress);
  printer.finish();
  result.model.window = window;
  auto j = imupose::train::report_to_json(result.report);
  j["model"] = cli.out;
  j["csv"] = cli.csv;
  stage_model_and_report(outputs, cli, result.model, cli.report.empty() ? nullptr : &j);
  if (!cli.quiet) {
    std::cout << imupose::train::summary_table(result.report);
    std::cout << "model written to " << cli.out << "\n";
  }
  return ic::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "posetrain: train a person-specific pose model (one Gaussian process per activity, paper Eq. 1-6, and "
      "a\n"
      "one-vs-all SVM activity classifier) from a tabular CSV and write the binary model file.\n"
      "From a CSV (--csv): header row; feature columns x:<name>, joint-angle columns y:<name> (radians);\n"
      "optional 'activity' (one GP each; >= 2 activities also train the classifier) and 'sequence' columns.\n"
      "From recordings (--manifest M.yaml --actor A): the person's BVH takes become virtual-sensor features\n"
      "(noise model) and 35 joint angles (body model); the sensor layout is recorded in the model."};
  ic::standard_options(app, "posetrain");
  Cli cli;
  auto* csv_opt = app.add_option("--csv", cli.csv, "training CSV (x:/y: columns)")->check(CLI::ExistingFile);
  auto* manifest_opt = app.add_option("--manifest", cli.manifest, "dataset manifest (YAML) of recordings")
                           ->check(CLI::ExistingFile);
  csv_opt->excludes(manifest_opt);
  app.add_option(
         "--body-model", cli.body_model,
         "with --csv: the shipped body model the y: columns are (e.g. cmu_cgspeed), so that viewers and "
         "BVH export use its default skeleton; empty: none")
      ->needs(csv_opt);
  app.add_option("--actor", cli.actor, "with --manifest: the person to train for (the manifest's actor)")
      ->needs(manifest_opt);
  app.add_option("--activities", cli.activities,
                 "with --manifest: activities to train (default: all of the actor's)")
      ->delimiter(',')
      ->needs(manifest_opt);
  app.add_option("--sites", cli.sites,
                 "with --manifest: sensor sites in input order (default: "
                 "left_wrist,right_wrist,left_shin,right_shin)")
      ->delimiter(',')
      ->needs(manifest_opt);
  app.add_option("--data-root", cli.data_root, "with --manifest: folder the entries' paths are relative to")
      ->needs(manifest_opt);
  ic::add_real(app, "--rate", cli.rate, {1.0, 1000.0, "Hz"}, {"file", "the recordings' own rates"},
               "with --manifest: frame rate the takes are resampled to;")
      ->needs(manifest_opt);
  app.add_option("--noise", cli.noise,
                 "with --manifest: virtual-sensor noise: none | default | white:DEG | FILE.yaml")
      ->needs(manifest_opt);
  app.add_option("--features", cli.features,
                 "with --manifest: sensor features: gravity or pitch_roll (the paper's)")
      ->check(CLI::IsMember({"gravity", "pitch_roll"}))
      ->needs(manifest_opt);
  app.add_option("--window", cli.window,
                 "activity weighting mode stored in the model: histogram (Eq. 7), frame or hmm")
      ->check(CLI::IsMember({"histogram", "frame", "hmm"}));
  ic::add_integer(app, "--window-frames", cli.window_frames, {1, ic::kMaxWindowFrames, "frames"},
                  "length w of the activity window (Eq. 7) stored in the model;");
  ic::add_integer(app, "--svm-frames", cli.svm_frames, {1, ic::kMaxSvmFramesPerActivity, "frames"},
                  "with --manifest: SVM training frames per activity;")
      ->needs(manifest_opt);
  ic::add_integer(app, "--seed", cli.seed, {0, INT64_MAX, ""}, "with --manifest: noise seed;")
      ->needs(manifest_opt);
  app.add_option("--out", cli.out, "model file to write (written atomically, after every input was read)")
      ->required();
  app.add_option("--report", cli.report,
                 "write the fit reports as JSON to this file (with --out, all or none)");
  app.add_option("--kernel", cli.kernel,
                 "GP kernel: isotropic (the paper's, Eq. 1) or ard (one length-scale per input)")
      ->check(CLI::IsMember({"isotropic", "ard"}));
  app.add_option("--optimizer", cli.optimizer,
                 "GP likelihood minimiser: bfgs (quasi-Newton, fewest likelihood evaluations) or cg (the "
                 "paper's conjugate gradients, Rasmussen's minimize.m)")
      ->check(CLI::IsMember({"bfgs", "cg"}))
      ->capture_default_str();
  app.add_flag("--no-standardize", cli.no_standardize, "do not standardise the GP inputs per feature");
  // The noise bounds are angles (radians): beyond pi a "noise" exceeds every joint's range.
  ic::add_real(app, "--min-gamma", cli.min_gamma, {0.0, 3.14159, "rad"},
               "absolute lower bound on the GP noise gamma;");
  ic::add_real(app, "--min-gamma-fraction", cli.min_gamma_fraction, {0.0, 1.0, ""},
               "lower bound on gamma as a fraction of the targets' RMS standard deviation;");
  ic::add_integer(app, "--max-iterations", cli.max_iterations, {1, 100'000, ""},
                  "optimiser iteration limit per activity (CG line searches, BFGS steps);");
  ic::add_integer(app, "--restarts", cli.restarts, {0, 100, ""},
                  "extra optimiser runs from perturbed starts (best NLL wins);");
  auto* max_frames_opt =
      ic::add_integer(app, "--max-frames", cli.max_frames, {1, ic::kMaxGpFramesPerActivity, "frames"},
                      {"all", "every frame"}, "cap on GP training frames per activity, evenly spaced;");
  max_frames_opt->default_str(std::to_string(kManifestMaxFrames) + " with --manifest, all with --csv");
  app.add_flag("--no-classifier", cli.no_classifier, "do not train the activity SVM");
  ic::add_integer(app, "--svm-folds", cli.svm_folds, {2, 50, ""},
                  "cross-validation folds for the SVM (C, gamma) grid;");
  ic::add_integer(app, "--threads", cli.threads, {1, 1024, ""}, {"all", "one per core"}, "worker threads;");
  app.add_flag("-q,--quiet", cli.quiet, "no progress output");
  if (const auto rc = ic::parse(app, argc, argv)) return *rc;
  if (cli.csv.empty() && cli.manifest.empty()) {
    ic::print_error("posetrain", "--csv FILE or --manifest FILE is required (see --help)");
    return ic::kExitBadInput;
  }
  cli.max_frames_given = max_frames_opt->count() > 0;
  ic::keep_freed_memory_for_reuse();
  return ic::run_tool("posetrain", [&] { return train(cli); });
}
