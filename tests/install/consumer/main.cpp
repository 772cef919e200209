// Uses the installed header library the way an embedding application would, through the umbrella
// header and the public API only: trains a tiny two-activity model (train_gp, train_svm), saves and
// loads it (save_model, load_model), and runs an Estimator for a few frames. Every check compares
// against a value computed another way, so broken installed headers make it fail; the success line is
// printed only when all checks pass (ctest matches it).
#include "imupose/imupose.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

int g_failures = 0;

void check(bool ok, const std::string& what) {
  if (!ok) {
    std::printf("FAILED: %s\n", what.c_str());
    ++g_failures;
  }
}

// Frame i of an activity centred at (cx, 0): a small deterministic circle of inputs, and three joint
// angles that are smooth functions of them.
Eigen::Vector2d frame_input(double cx, int i) {
  const double t = 0.4 * i;
  return {cx + 0.5 * std::cos(t), 0.5 * std::sin(t)};
}
Eigen::Vector3d frame_pose(const Eigen::Vector2d& x) {
  return {std::sin(x(0)), std::cos(x(1)), 0.3 * x(0) * x(1)};
}

}  // namespace

int main() {
  using namespace imupose;
  constexpr int kFrames = 16;
  const std::vector<std::string> activities{"walk", "run"};
  const double centre[] = {-2.0, 2.0};

  Model model;
  Eigen::MatrixXd all_x(2 * kFrames, 2);
  std::vector<std::string> all_labels;
  for (int a = 0; a < 2; ++a) {
    Eigen::MatrixXd x(kFrames, 2);
    Eigen::MatrixXd y(kFrames, 3);
    for (int i = 0; i < kFrames; ++i) {
      x.row(i) = frame_input(centre[a], i).transpose();
      y.row(i) = frame_pose(x.row(i).transpose()).transpose();
      all_x.row(a * kFrames + i) = x.row(i);
      all_labels.push_back(activities[static_cast<std::size_t>(a)]);
    }
    model.activities.push_back(train_gp(activities[static_cast<std::size_t>(a)], x, y).model);
  }
  SvmTrainOptions svm_options;
  svm_options.c_grid = {10.0};
  svm_options.gamma_grid = {0.5};
  svm_options.threads = 1;
  model.classifier = train_svm(all_x, all_labels, svm_options).model;
  WindowSettings window;
  window.frames = 3;
  model.window = window;
  model.metadata.feature_names = {"site.pitch", "site.roll"};
  model.metadata.joint_names = {"j.rx", "j.ry", "j.rz"};
  model.metadata.tool = "imupose-install-consumer";

  const std::string path =
      (std::filesystem::temp_directory_path() / ("imupose-consumer-" + std::to_string(::getpid()) + ".imp"))
          .string();
  save_model(model, path);
  const Model loaded = load_model(path);
  std::filesystem::remove(path);

  check(loaded.classifier.has_value() && loaded.classifier->class_names == activities,
        "class names round-trip in training order");
  check(loaded.metadata.feature_names == model.metadata.feature_names &&
            loaded.metadata.joint_names == model.metadata.joint_names &&
            loaded.metadata.tool == model.metadata.tool,
        "metadata round-trips");
  check(loaded.window.has_value() && loaded.window->frames == 3, "window settings round-trip");
  check(model_to_bytes(loaded) == model_to_bytes(model), "re-saving the loaded model gives the same bytes");

  // Frames of the "run" cluster, between its training inputs: every frame is classified "run", the
  // window then holds only "run" votes, and the blended pose is the run GP's mean (weight 1), which
  // the batch prediction path (predict_mean) computes independently of the Estimator's single frame.
  Estimator estimator(loaded);
  const GpModel* run = loaded.find("run");
  check(run != nullptr, "the run GP is in the loaded model");
  double max_diff = 0.0;
  double max_pose_error = 0.0;
  for (int i = 0; i < 5 && run != nullptr; ++i) {
    const Eigen::Vector2d x = frame_input(centre[1], i) + Eigen::Vector2d(0.02, -0.01);
    check(estimator.update(x, 10000 * i), "update accepts a frame");
    check(estimator.activity_names()[static_cast<std::size_t>(estimator.frame_class())] == "run",
          "frame " + std::to_string(i) + " classified as run");
    const Eigen::VectorXd want = predict_mean(*run, x.transpose()).row(0).transpose();
    max_diff = std::max(max_diff, (estimator.mean() - want).cwiseAbs().maxCoeff());
    max_pose_error = std::max(max_pose_error, (estimator.mean() - frame_pose(x)).cwiseAbs().maxCoeff());
  }
  check(estimator.frames() == 5, "five frames counted");
  check(estimator.weights().size() == 2 && estimator.weights()(1) == 1.0, "all weight on run");
  check(max_diff < 1e-9, "Estimator mean equals the run GP's batch mean");
  check(max_pose_error < 0.05, "the GP reproduces the smooth pose between training frames");

  const auto crc = detail::crc32("123456789", 9);  // the check value of CRC-32 (models/README.md)
  check(crc == 0xCBF43926U, "CRC-32 check value");
  try {
    throw InvalidArgument("consumer: exceptions usable");
  } catch (const Error& e) {
    check(std::string(e.what()) == "consumer: exceptions usable", "Error carries its message");
  }

  if (g_failures != 0) return 1;
  std::printf(
      "imupose consumer OK: classes=%s,%s frames=%llu |estimator-gp|=%.1e |pose error|=%.3f crc32=%08x\n",
      loaded.classifier->class_names[0].c_str(), loaded.classifier->class_names[1].c_str(),
      static_cast<unsigned long long>(estimator.frames()), max_diff, max_pose_error,
      static_cast<unsigned>(crc));
  return 0;
}
