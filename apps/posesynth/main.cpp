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

#include <cstdint>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "cli/numeric_option.hpp"
#include "cli/tool_chain_defaults.hpp"
#include "cli/tool_main.hpp"
#include "dataset/dataset_builder.hpp"
#include "io/body_model_yaml.hpp"
#include "io/noise_yaml.hpp"
#include "io/output_set.hpp"

namespace fs = std::filesystem;
namespace cli = imupose::cli;

namespace {

// Frame numbers and rates are capped so that no input can make the tool allocate without bound: at
// the highest rate an hour of motion is 3.6 M frames (about 1.3 GB of CSV text), at the lowest one
// frame per second still samples every posture of a take.
const cli::RealRange kRateRange{1.0, 1000.0, "Hz"};
constexpr std::int64_t kMaxFrameIndex = 100'000'000;

struct Cli {
  std::string bvh_path, body_model_path, out_path, log_path, real_log_path;
  std::string noise_spec = "default";
  std::string features = cli::kDefaultFeatures;
  std::string activity = "unlabelled", sequence, actor;
  std::string body_model_dir = imupose::io::default_body_model_dir().string();
  int sensors = 4;
  std::optional<double> rate;
  std::uint64_t seed = 1;
  int first_frame = 0;
  std::optional<int> last_frame;
  std::int64_t start_utime = 0;
  bool keep_leading = false;
  double max_offset = 10.0;
};

void add_options(CLI::App& app, Cli& c) {
  app.add_option("--bvh", c.bvh_path, "input BVH file")->required()->check(CLI::ExistingFile);
  app.add_option("--body-model", c.body_model_path,
                 "body-model YAML (default: the model in --body-model-dir that fits the skeleton)")
      ->check(CLI::ExistingFile);
  app.add_option("--body-model-dir", c.body_model_dir, "folder searched when --body-model is omitted");
  cli::add_integer(app, "--sensors", c.sensors, {2, 4, ""},
                   "sensor layout: 4 = both wrists and shins; 3 = both wrists + left shin; 2 = left wrist + "
                   "right shin;");
  app.add_option("--noise", c.noise_spec,
                 "sensor noise: none | default (BNO08x-like) | white:DEG | noise YAML file");
  app.add_option("--features", c.features,
                 "feature representation: gravity (what posetrain and poseserver use by default) | "
                 "pitch_roll (the paper's)")
      ->check(CLI::IsMember({"pitch_roll", "gravity"}));
  app.add_option("--activity", c.activity, "activity label written to the 'activity' column");
  app.add_option("--sequence", c.sequence, "sequence id (default: the BVH file name without extension)");
  app.add_option("--actor", c.actor, "actor; the sequence column becomes ACTOR/SEQUENCE");
  cli::add_real(app, "--rate", c.rate, kRateRange, {"file", "the BVH file's own frame rate"},
                "output frame rate, resampled with slerp;");
  cli::add_integer(app, "--seed", c.seed, {0, INT64_MAX, ""}, "noise seed (same seed, same noise);");
  cli::add_integer(app, "--first-frame", c.first_frame, {0, kMaxFrameIndex, ""},
                   "first file frame used (0-based, before dropping reference-pose frames);");
  cli::add_integer(app, "--last-frame", c.last_frame, {0, kMaxFrameIndex, ""},
                   {"last", "the file's last frame"}, "last file frame used (0-based, inclusive);");
  app.add_flag("--keep-leading-frames", c.keep_leading,
               "keep leading reference-pose / degenerate frames (dropped by default)");
  app.add_option("--out", c.out_path, "output tabular CSV (written atomically, with --sensor-log)")
      ->required();
  app.add_option("--sensor-log", c.log_path, "also write the raw sensor log (CSV) here");
  cli::add_integer(app, "--start-utime", c.start_utime, {0, INT64_MAX / 2, "us"},
                   "utime of the first frame in the sensor log;");
  app.add_option(
         "--real-log", c.real_log_path,
         "a real sensor log recorded with the take: its clock offset is estimated by cross-correlation "
         "with the virtual sensors and its readings (resampled to the frames, no noise added) replace them")
      ->check(CLI::ExistingFile);
  cli::add_real(app, "--max-offset", c.max_offset, {0.001, 3600.0, "s"},
                "largest clock offset searched with --real-log;");
}

// Every path of the run, checked before the BVH is read: outputs writable, distinct, not an input.
void register_paths(imupose::io::OutputSet& outputs, const Cli& c) {
  outputs.add_input("--bvh", c.bvh_path);
  outputs.add_input("--body-model", c.body_model_path);
  outputs.add_input("--real-log", c.real_log_path);
  if (fs::is_regular_file(c.noise_spec)) outputs.add_input("--noise", c.noise_spec);
  outputs.add_file("--out", c.out_path);
  if (!c.log_path.empty()) outputs.add_file("--sensor-log", c.log_path);
}

imupose::BodyModel body_model_for(const Cli& c, const imupose::Motion& motion) {
  if (!c.body_model_path.empty()) return imupose::io::load_body_model(c.body_model_path);
  std::vector<std::string> problems;
  auto match = imupose::io::detect_body_model(motion.skeleton, c.body_model_dir, &problems);
  if (!match) {
    std::string msg = "no body model in '" + c.body_model_dir + "' fits the skeleton of " + c.bvh_path +
                      "; pass --body-model";
    for (const auto& p : problems) msg += "\n  " + p;
    throw imupose::InvalidArgument(msg);
  }
  return std::move(match->model);
}

int synthesize(Cli& c) {
  if (c.last_frame && *c.last_frame < c.first_frame)
    throw imupose::InvalidArgument("--last-frame " + std::to_string(*c.last_frame) +
                                   " is before --first-frame " + std::to_string(c.first_frame));
  imupose::io::OutputSet outputs;
  register_paths(outputs, c);
  imupose::dataset::SynthesisOptions options;
  options.layout = imupose::sensor_layout(c.sensors);
  options.representation = imupose::parse_feature_representation(c.features);
  options.noise = imupose::io::noise_from_spec(c.noise_spec);
  options.seed = c.seed;
  options.rate_hz = c.rate.value_or(0.0);
  options.drop_leading_frames = !c.keep_leading;
  options.alignment.max_offset_s = c.max_offset;

  imupose::Motion motion = imupose::load_bvh(c.bvh_path);
  const imupose::BodyModel model = body_model_for(c, motion);
  if (model.length_scale != 1.0) imupose::scale_lengths(motion, model.length_scale);
  if (c.sequence.empty()) c.sequence = fs::path(c.bvh_path).stem().string();

  imupose::dataset::TrainingSet set;
  set.representation = options.representation;
  set.sites = imupose::site_names(options.layout);
  set.feature_names = imupose::feature_names(set.sites, options.representation);
  set.target_names = model.dof_names();
  std::optional<imupose::io::SensorLog> real_log;
  if (!c.real_log_path.empty()) real_log = imupose::io::read_sensor_log(c.real_log_path);
  set.sequences.push_back(imupose::dataset::synthesize_sequence(
      motion, model, options, c.actor, c.activity, c.sequence, c.first_frame, c.last_frame.value_or(-1),
      real_log ? &*real_log : nullptr));
  const imupose::dataset::SequenceData& s = set.sequences.front();
  if (s.alignment)
    std::cerr << "posesynth: " << c.real_log_path << ": clock offset " << s.alignment->offset_s
              << " s (mocap time = log time + offset), correlation peak " << s.alignment->correlation << ", "
              << s.alignment->frames_dropped << " frames outside the log dropped\n";
  if (!c.log_path.empty())
    outputs.stage_with(c.log_path, [&](const std::string& tmp) {
      imupose::io::write_sensor_log(tmp, imupose::dataset::sequence_sensor_log(s, set.sites, c.start_utime));
    });
  outputs.stage_with(c.out_path,
                     [&](const std::string& tmp) { imupose::dataset::write_training_csv(tmp, set); });
  outputs.commit();
  std::cerr << "posesynth: " << c.bvh_path << " (body model " << model.name << ") -> " << c.out_path << ": "
            << s.frames() << " frames at " << s.frame_rate << " Hz, " << set.feature_names.size()
            << " features (" << c.features << "), " << set.target_names.size() << " joint angles, noise "
            << c.noise_spec << (c.log_path.empty() ? "" : ", sensor log " + c.log_path) << "\n";
  return cli::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "posesynth: BVH motion capture -> virtual orientation sensors (yaw/pitch/roll, noise model) -> "
      "the tabular training CSV (sequence, activity, x:<feature>, y:<joint dof> [rad]) and optionally "
      "the raw sensor log"};
  cli::standard_options(app, "posesynth");
  Cli c;
  add_options(app, c);
  if (const auto rc = cli::parse(app, argc, argv)) return *rc;
  return cli::run_tool("posesynth", [&] { return synthesize(c); });
}
