// posedemo-model: builds the shipped demo model and demo sensor log (models/demo/, see its README).
// Trains walk/run/dribble from the CMU clips of the manifest (CMU data may be shipped; never the
// non-commercial Bandai data) with a few clips held out, and synthesises the sensor log of the held-out
// clips back to back (virtual sensors with the default noise model, a different seed than training).
#include <CLI/CLI.hpp>

#include "imupose/core/error.hpp"
#include "imupose/model/model_file.hpp"
#include "imupose/motion/virtual_sensor.hpp"

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "dataset/dataset_builder.hpp"
#include "io/manifest.hpp"
#include "io/sensor_log.hpp"
#include "train/person_trainer.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "posedemo-model: train the shipped CMU demo model (walk, run, dribble) and synthesise a demo sensor "
      "log"};
  std::string manifest = std::string(IMUPOSE_SOURCE_DIR) + "/models/manifests/cmu.yaml";
  std::string data_root;
  std::string out_model = "models/demo/demo.imp";
  std::string out_log = "models/demo/demo_sensors.csv";
  std::vector<std::string> held_out{"07_09", "09_11", "06_09"};
  imupose::train::PersonTrainOptions o;
  o.activities = {"walk", "run", "dribble"};
  o.max_frames_per_activity = 300;
  o.svm_frames_per_activity = 0;  // all frames, as when models/demo/demo.imp was made (README's command)
  std::uint64_t log_seed = 7;
  app.add_option("--manifest", manifest, "CMU manifest");
  app.add_option("--data-root", data_root, "root of the recordings (default: the manifest's)");
  app.add_option("--out", out_model, "model file to write");
  app.add_option("--sensor-log", out_log, "demo sensor log (CSV) to write");
  app.add_option("--held-out", held_out, "sequences left out of training and used for the log")
      ->delimiter(',');
  app.add_option("--max-frames", o.max_frames_per_activity, "GP training frames per activity");
  app.add_option("--svm-frames", o.svm_frames_per_activity, "SVM training frames per activity (0: all)");
  app.add_option("--rate", o.rate_hz, "frame rate [Hz]");
  app.add_option("--seed", o.seed, "training noise seed");
  app.add_option("--log-seed", log_seed, "demo log noise seed");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (const char* env = std::getenv("IMUPOSE_DATA_ROOT"); data_root.empty() && env != nullptr)
      data_root = env;
    o.data_root = data_root;
    o.exclude_sequences = held_out;
    const auto result =
        imupose::train::train_person_model(manifest, o, [](const imupose::train::TrainProgress& p) {
          if (p.stage != "load" || p.done == p.total)
            std::cerr << "[" << p.stage << "] " << p.done << "/" << p.total << " " << p.item << "\n";
        });
    std::cout << imupose::train::format_training_summary(result);
    std::filesystem::create_directories(std::filesystem::path(out_model).parent_path());
    imupose::save_model(result.model, out_model);

    // The held-out clips back to back as one sensor stream.
    imupose::io::ManifestOptions mo;
    mo.data_root = data_root;
    const auto m = imupose::io::load_manifest(manifest, mo);
    imupose::dataset::SynthesisOptions so;
    so.representation = o.representation;
    so.rate_hz = o.rate_hz;
    so.seed = log_seed;
    imupose::io::SensorLog log;
    std::int64_t start = 0;
    for (const auto& id : held_out) {
      bool found = false;
      for (const auto& e : m.entries) {
        if (e.sequence != id) continue;
        found = true;
        const auto seq = imupose::dataset::build_entry(e, so);
        std::vector<std::string> sites;
        for (auto s : so.layout) sites.emplace_back(imupose::site_name(s));
        const auto part = imupose::dataset::sequence_sensor_log(seq, sites, start);
        if (log.sites.empty()) log.sites = part.sites;
        log.samples.insert(log.samples.end(), part.samples.begin(), part.samples.end());
        log.comments.push_back(" " + e.activity + ": " + e.file + " from t = " + std::to_string(start / 1e6) +
                               " s");
        start += static_cast<std::int64_t>(std::llround((seq.frames() + 1) / seq.frame_rate * 1e6));
      }
      if (!found) throw imupose::InvalidArgument("held-out sequence '" + id + "' is not in the manifest");
    }
    log.comments.insert(log.comments.begin(),
                        " imupose demo sensor log: virtual sensors (default noise, seed " +
                            std::to_string(log_seed) +
                            ") from CMU clips not used to train models/demo/demo.imp (mocap.cs.cmu.edu)");
    imupose::io::write_sensor_log(out_log, log);
    std::cerr << "wrote " << out_model << " and " << out_log << "\n";
    return 0;
  } catch (const imupose::InvalidArgument& e) {
    std::cerr << "posedemo-model: " << e.what() << "\n";
    return 2;
  } catch (const imupose::Error& e) {
    // FormatError, missing/unreadable files and other input problems: bad input, not a bug.
    std::cerr << "posedemo-model: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "posedemo-model: internal error: " << e.what() << "\n";
    return 1;
  }
}
