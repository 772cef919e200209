// posetrain: trains a person-specific model (one GP per activity + the activity SVM) and writes the
// binary model file. Input: a tabular CSV (x:/y: columns, optional activity and sequence columns), or a
// dataset manifest of motion-capture recordings and the person (actor) to train for.
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <string>

#include "imupose/core/error.hpp"
#include "imupose/model/model_file.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_table.hpp"
#include "io/noise_yaml.hpp"
#include "train/feature_layout.hpp"
#include "train/model_training.hpp"
#include "train/person_trainer.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitBadInput = 2;

struct Cli {
  std::string csv;
  std::string body_model;
  std::string manifest;
  std::string actor;
  std::vector<std::string> activities;
  std::vector<std::string> sites;
  std::string data_root;
  double rate = 30.0;
  std::string noise = "default";
  std::string features = "gravity";
  std::string window = "histogram";
  int window_frames = 15;
  int svm_frames = imupose::train::PersonTrainOptions{}.svm_frames_per_activity;
  std::uint64_t seed = 1;
  std::string out;
  std::string report;
  std::string kernel = "isotropic";
  bool no_standardize = false;
  double min_gamma = 0.0;
  double min_gamma_fraction = 1e-2;
  int max_iterations = 200;
  int restarts = 0;
  long max_frames = -1;
  bool no_classifier = false;
  int svm_folds = 5;
  unsigned threads = 0;
  bool quiet = false;
};

void write_report(const std::string& path, const nlohmann::json& j) {
  imupose::io::write_file_atomic(path, j.dump(2) + "\n");
}

int train_from_manifest(const Cli& cli, const imupose::WindowSettings& window, bool tty) {
  imupose::train::PersonTrainOptions opt;
  opt.actor = cli.actor;
  opt.activities = cli.activities;
  opt.sites = cli.sites;
  opt.data_root = cli.data_root;
  opt.rate_hz = cli.rate;
  opt.max_frames_per_activity = cli.max_frames < 0 ? 500 : static_cast<int>(cli.max_frames);
  opt.svm_frames_per_activity = cli.svm_frames;
  opt.ard = cli.kernel == "ard";
  opt.representation = imupose::parse_feature_representation(cli.features);
  opt.noise = imupose::io::noise_from_spec(cli.noise);
  opt.seed = cli.seed;
  opt.window = window;
  opt.probability = window.mode == imupose::WindowMode::kHmm;
  opt.svm_folds = cli.svm_folds;
  opt.threads = cli.threads;
  imupose::train::TrainProgressFn progress;
  if (!cli.quiet) {
    progress = [tty](const imupose::train::TrainProgress& p) {
      if (tty) {
        std::cerr << "\rposetrain: " << p.stage << " " << p.done << "/" << p.total << " " << p.item
                  << "        " << std::flush;
      } else if (p.done == p.total || p.stage == "gp") {
        std::cerr << "posetrain: " << p.stage << " " << p.done << "/" << p.total << " " << p.item << "\n";
      }
    };
  }
  const auto result = imupose::train::train_person_model(cli.manifest, opt, progress);
  if (!cli.quiet && tty) std::cerr << "\n";
  imupose::save_model(result.model, cli.out);
  if (!cli.report.empty()) {
    auto j = imupose::train::training_report_json(result);
    j["model"] = cli.out;
    j["manifest"] = cli.manifest;
    j["actor"] = cli.actor;
    write_report(cli.report, j);
  }
  if (!cli.quiet) {
    std::cout << imupose::train::format_training_summary(result);
    std::cout << "model written to " << cli.out << "\n";
  }
  return kExitOk;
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
  app.add_option("--rate", cli.rate,
                 "with --manifest: frame rate to resample the takes to (Hz; 0: the files')")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str()
      ->needs(manifest_opt);
  app.add_option("--noise", cli.noise,
                 "with --manifest: virtual-sensor noise: none | default | white:DEG | FILE.yaml")
      ->capture_default_str()
      ->needs(manifest_opt);
  app.add_option("--features", cli.features,
                 "with --manifest: sensor features: gravity or pitch_roll (the paper's)")
      ->check(CLI::IsMember({"gravity", "pitch_roll"}))
      ->capture_default_str()
      ->needs(manifest_opt);
  app.add_option("--window", cli.window,
                 "activity weighting stored in the model: histogram (Eq. 7), frame or hmm")
      ->check(CLI::IsMember({"histogram", "frame", "hmm"}))
      ->capture_default_str();
  app.add_option("--window-frames", cli.window_frames, "histogram window length w in frames")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--svm-frames", cli.svm_frames, "with --manifest: SVM training frames per activity")
      ->check(CLI::PositiveNumber)
      ->capture_default_str()
      ->needs(manifest_opt);
  app.add_option("--seed", cli.seed, "with --manifest: noise seed")
      ->capture_default_str()
      ->needs(manifest_opt);
  app.add_option("--out", cli.out, "model file to write (written atomically)")->required();
  app.add_option("--report", cli.report, "write the fit reports as JSON to this file");
  app.add_option("--kernel", cli.kernel,
                 "GP kernel: isotropic (the paper's, Eq. 1) or ard (one length-scale per input)")
      ->check(CLI::IsMember({"isotropic", "ard"}))
      ->capture_default_str();
  app.add_flag("--no-standardize", cli.no_standardize, "do not standardise the GP inputs per feature");
  app.add_option("--min-gamma", cli.min_gamma, "absolute lower bound on the GP noise gamma (radians)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--min-gamma-fraction", cli.min_gamma_fraction,
                 "lower bound on gamma as a fraction of the targets' RMS standard deviation")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--max-iterations", cli.max_iterations, "conjugate-gradient iteration limit per activity")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--restarts", cli.restarts, "extra optimiser runs from perturbed starts (best NLL wins)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--max-frames", cli.max_frames,
                 "cap on GP training frames per activity, evenly spaced (0: all)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--no-classifier", cli.no_classifier, "do not train the activity SVM");
  app.add_option("--svm-folds", cli.svm_folds, "cross-validation folds for the SVM (C, gamma) grid")
      ->check(CLI::Range(2, 50))
      ->capture_default_str();
  app.add_option("--threads", cli.threads, "worker threads (0: all cores)")->capture_default_str();
  app.add_flag("-q,--quiet", cli.quiet, "no progress output");
  app.set_version_flag("--version", std::string("posetrain ") + IMUPOSE_VERSION);
  try {
    app.parse(argc, argv);
    if (cli.csv.empty() && cli.manifest.empty())
      throw CLI::ValidationError("--csv or --manifest", "one is required");
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }

  const bool tty = ::isatty(STDERR_FILENO) != 0;
  imupose::WindowSettings window;
  window.mode = imupose::parse_window_mode(cli.window);
  window.frames = cli.window_frames;
  try {
    if (!cli.manifest.empty()) return train_from_manifest(cli, window, tty);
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
    opt.gp.cg.max_iterations = cli.max_iterations;
    opt.gp.restarts = cli.restarts;
    opt.max_frames_per_activity = cli.max_frames < 0 ? 0 : cli.max_frames;
    opt.svm.probability = window.mode == imupose::WindowMode::kHmm;
    opt.train_classifier = !cli.no_classifier;
    opt.svm.folds = cli.svm_folds;
    opt.svm.threads = cli.threads;
    opt.threads = cli.threads;

    imupose::train::ProgressFn progress;
    if (!cli.quiet) {
      progress = [tty](const std::string& stage, const std::string& message) {
        if (stage == "svm-cv") {
          // A rewritten progress line on a terminal; nothing per grid task in logs.
          if (tty) std::cerr << "\rposetrain: svm cross-validation " << message << "   " << std::flush;
          return;
        }
        if (tty) std::cerr << "\r";
        std::cerr << "posetrain: " << stage << ": " << message << "\n";
      };
      std::cerr << "posetrain: " << data.x.rows() << " frames, " << data.x.cols() << " features, "
                << data.y.cols() << " outputs from " << cli.csv << "\n";
    }
    auto result = imupose::train::train_model(frames, md, opt, progress);
    result.model.window = window;
    if (!cli.quiet && tty) std::cerr << "\r";
    imupose::save_model(result.model, cli.out);
    if (!cli.report.empty()) {
      auto j = imupose::train::report_to_json(result.report);
      j["model"] = cli.out;
      j["csv"] = cli.csv;
      write_report(cli.report, j);
    }
    if (!cli.quiet) {
      std::cout << imupose::train::summary_table(result.report);
      std::cout << "model written to " << cli.out << "\n";
    }
    return kExitOk;
  } catch (const imupose::NumericalError& e) {
    std::cerr << "posetrain: numerical failure: " << e.what() << "\n";
    return kExitInternal;
  } catch (const imupose::Error& e) {
    std::cerr << "posetrain: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "posetrain: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}
