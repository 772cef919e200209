// posetrain: trains a person-specific model (one GP per activity + the activity SVM) and writes the
// binary model file. Input: the tabular CSV (x:/y: columns, optional activity and sequence columns).
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include "imupose/error.hpp"
#include "imupose/model_file.hpp"
#include "io/csv_table.hpp"
#include "train/feature_layout.hpp"
#include "train/model_training.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitBadInput = 2;

struct Cli {
  std::string csv;
  std::string out;
  std::string report;
  std::string kernel = "isotropic";
  bool no_standardize = false;
  double min_gamma = 0.0;
  double min_gamma_fraction = 1e-2;
  int max_iterations = 200;
  int restarts = 0;
  long max_frames = 0;
  bool no_classifier = false;
  int svm_folds = 5;
  unsigned threads = 0;
  bool quiet = false;
};

void write_report(const std::string& path, const nlohmann::json& j) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp);
    if (!out) throw imupose::InvalidArgument(path + ": cannot open report for writing");
    out << j.dump(2) << '\n';
    if (!out) throw imupose::InvalidArgument(path + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw imupose::InvalidArgument(path + ": cannot move the report into place");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "posetrain: train a person-specific pose model (one Gaussian process per activity, paper Eq. 1-6, and "
      "a\n"
      "one-vs-all SVM activity classifier) from a tabular CSV and write the binary model file.\n"
      "CSV: header row; feature columns x:<name>, joint-angle columns y:<name> (radians); optional\n"
      "'activity' (one GP each; >= 2 activities also train the classifier) and 'sequence' columns."};
  Cli cli;
  app.add_option("--csv", cli.csv, "training CSV (x:/y: columns)")->required()->check(CLI::ExistingFile);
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
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }

  const bool tty = ::isatty(STDERR_FILENO) != 0;
  try {
    const auto data = imupose::io::to_tabular(imupose::io::read_csv(cli.csv), true);
    imupose::train::TrainingFrames frames{data.x, data.y, data.activity, data.sequence};

    imupose::ModelMetadata md;
    md.feature_names = data.feature_names;
    md.joint_names = data.target_names;
    const auto layout = imupose::train::infer_feature_layout(data.feature_names);
    md.feature_representation = layout.representation;
    md.sensor_sites = layout.sites;
    md.units = "rad";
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
    opt.max_frames_per_activity = cli.max_frames;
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
    const auto result = imupose::train::train_model(frames, md, opt, progress);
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
