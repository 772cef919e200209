// posesynth: a BVH take -> the tabular training CSV (sequence, activity, x:<sensor feature>,
// y:<joint dof> in radians) through virtual orientation sensors with a noise model, and optionally the
// raw sensor log (utime,site,yaw_rad,pitch_rad,roll_rad) that poseserver's replay input reads.
// Thin: parse the command line, call the dataset builder (dataset/dataset_builder.hpp), write.
#include <CLI/CLI.hpp>

#include "imupose/core/error.hpp"
#include "imupose/motion/body_model.hpp"
#include "imupose/motion/bvh.hpp"
#include "imupose/motion/sensor_features.hpp"
#include "imupose/motion/virtual_sensor.hpp"

#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "dataset/dataset_builder.hpp"
#include "io/body_model_yaml.hpp"
#include "io/noise_yaml.hpp"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  CLI::App app{
      "posesynth: BVH motion capture -> virtual orientation sensors (yaw/pitch/roll, noise model) -> "
      "the tabular training CSV (sequence, activity, x:<feature>, y:<joint dof> [rad]) and optionally "
      "the raw sensor log"};
  std::string bvh_path, body_model_path, out_path, log_path, real_log_path, noise_spec = "default",
                                                                            features = "pitch_roll";
  std::string activity = "unlabelled", sequence, actor;
  std::string body_model_dir = imupose::io::default_body_model_dir().string();
  int sensors = 4;
  double rate = 0.0;
  std::uint64_t seed = 1;
  int first_frame = 0, last_frame = -1;
  std::int64_t start_utime = 0;
  bool keep_leading = false;
  app.add_option("--bvh", bvh_path, "input BVH file")->required();
  app.add_option("--body-model", body_model_path,
                 "body-model YAML (default: the model in --body-model-dir that fits the skeleton)");
  app.add_option("--body-model-dir", body_model_dir, "folder searched when --body-model is omitted");
  app.add_option(
         "--sensors", sensors,
         "sensor layout: 4 = both wrists and shins; 3 = both wrists + left shin; 2 = left wrist + right shin")
      ->check(CLI::IsMember({2, 3, 4}));
  app.add_option("--noise", noise_spec,
                 "sensor noise: none | default (BNO08x-like) | white:DEG | noise YAML file");
  app.add_option("--features", features, "feature representation: pitch_roll (the paper's) | gravity")
      ->check(CLI::IsMember({"pitch_roll", "gravity"}));
  app.add_option("--activity", activity, "activity label written to the 'activity' column");
  app.add_option("--sequence", sequence, "sequence id (default: the BVH file name without extension)");
  app.add_option("--actor", actor, "actor; the sequence column becomes ACTOR/SEQUENCE");
  app.add_option("--rate", rate, "output frame rate [Hz] (default: the file's); resampled with slerp")
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "noise seed (same seed, same noise)");
  app.add_option("--first-frame", first_frame,
                 "first file frame used (before dropping reference-pose frames)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--last-frame", last_frame, "last file frame used (inclusive; -1 = the last)");
  app.add_flag("--keep-leading-frames", keep_leading,
               "keep leading reference-pose / degenerate frames (dropped by default)");
  app.add_option("--out", out_path, "output tabular CSV")->required();
  app.add_option("--sensor-log", log_path, "also write the raw sensor log (CSV) here");
  app.add_option("--start-utime", start_utime, "utime [us] of the first frame in the sensor log");
  app.add_option(
         "--real-log", real_log_path,
         "a real sensor log recorded with the take: its clock offset is estimated by cross-correlation "
         "with the virtual sensors and its readings (resampled to the frames, no noise added) replace them")
      ->check(CLI::ExistingFile);
  double max_offset = 10.0;
  app.add_option("--max-offset", max_offset, "largest clock offset searched with --real-log [s]")
      ->check(CLI::PositiveNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    imupose::dataset::SynthesisOptions options;
    options.layout = imupose::sensor_layout(sensors);
    options.representation = imupose::parse_feature_representation(features);
    options.noise = imupose::io::noise_from_spec(noise_spec);
    options.seed = seed;
    options.rate_hz = rate;
    options.drop_leading_frames = !keep_leading;
    options.alignment.max_offset_s = max_offset;

    imupose::Motion motion = imupose::load_bvh(bvh_path);
    imupose::BodyModel model;
    if (body_model_path.empty()) {
      std::vector<std::string> problems;
      auto match = imupose::io::detect_body_model(motion.skeleton, body_model_dir, &problems);
      if (!match) {
        std::string msg = "no body model in '" + body_model_dir + "' fits the skeleton of " + bvh_path +
                          "; pass --body-model";
        for (const auto& p : problems) msg += "\n  " + p;
        throw imupose::InvalidArgument(msg);
      }
      model = std::move(match->model);
    } else {
      model = imupose::io::load_body_model(body_model_path);
    }
    if (model.length_scale != 1.0) imupose::scale_lengths(motion, model.length_scale);
    if (sequence.empty()) sequence = fs::path(bvh_path).stem().string();

    imupose::dataset::TrainingSet set;
    set.representation = options.representation;
    set.sites = imupose::site_names(options.layout);
    set.feature_names = imupose::feature_names(set.sites, options.representation);
    set.target_names = model.dof_names();
    std::optional<imupose::io::SensorLog> real_log;
    if (!real_log_path.empty()) real_log = imupose::io::read_sensor_log(real_log_path);
    set.sequences.push_back(imupose::dataset::synthesize_sequence(motion, model, options, actor, activity,
                                                                  sequence, first_frame, last_frame,
                                                                  real_log ? &*real_log : nullptr));
    const imupose::dataset::SequenceData& s = set.sequences.front();
    if (s.alignment)
      std::cerr << "posesynth: " << real_log_path << ": clock offset " << s.alignment->offset_s
                << " s (mocap time = log time + offset), correlation peak " << s.alignment->correlation
                << ", " << s.alignment->frames_dropped << " frames outside the log dropped\n";
    // Write the log first: if it fails, no CSV claims a log exists; both writes are atomic.
    if (!log_path.empty())
      imupose::io::write_sensor_log(log_path,
                                    imupose::dataset::sequence_sensor_log(s, set.sites, start_utime));
    imupose::dataset::write_training_csv(out_path, set);
    std::cerr << "posesynth: " << bvh_path << " (body model " << model.name << ") -> " << out_path << ": "
              << s.frames() << " frames at " << s.frame_rate << " Hz, " << set.feature_names.size()
              << " features (" << features << "), " << set.target_names.size() << " joint angles, noise "
              << noise_spec << (log_path.empty() ? "" : ", sensor log " + log_path) << "\n";
    return 0;
  } catch (const imupose::InvalidArgument& e) {
    std::cerr << "posesynth: error: " << e.what() << "\n";
    return 2;
  } catch (const imupose::Error& e) {  // FormatError, unreadable/unwritable files
    std::cerr << "posesynth: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "posesynth: internal error: " << e.what() << "\n";
    return 1;
  }
}
