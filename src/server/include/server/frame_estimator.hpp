// The seam between poseserver's pipeline and the estimator (SVM -> activity window -> blended GP,
// paper Eq. 6-7). The real implementation adapts imupose::Estimator (model_loader.hpp); tests
// use small fakes. One instance per stream: update() carries the activity window's state.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "imupose/motion/body_skeleton.hpp"
#include "imupose/motion/sensor_features.hpp"

namespace imupose::server {

/// What the daemon needs to know about a loaded model (published in skeleton_t / status_t).
struct ModelInfo {
  std::string id;                           ///< e.g. "<file name> crc32=<hex>"
  std::vector<std::string> joint_names;     ///< output order
  std::vector<std::string> activity_names;  ///< class order
  std::vector<std::string> site_names;      ///< input site order; empty when the model does not say
  FeatureRepresentation representation = FeatureRepresentation::kPitchRoll;
  Eigen::VectorXd roll_centres;  ///< per site (pitch_roll); empty: zeros
  int input_dim = 0;
  int variance_dim = 1;  ///< 1 (shared by all joints) or joint count
  /// The model's default low-confidence threshold (RMS per-joint sigma, rad; 0: none), applied when
  /// the per-joint variance is published (variance_dim == joint count).
  double low_confidence_sigma = 0.0;
  std::optional<BodySkeleton> body;  ///< the person's skeleton (skeleton_t), when the model has one
};

/// One frame's estimate. Buffers are sized once by FrameEstimator::make_output().
struct PoseOutput {
  Eigen::VectorXd mean;              ///< joint angles (rad)
  Eigen::VectorXd variance;          ///< variance_dim values
  double uncertainty = 0.0;          ///< RMS over joints of the predictive sigma (rad), or sqrt(shared)
  Eigen::VectorXd activity_weights;  ///< lambda_n / w
  int frame_class = -1;
  int window_class = -1;
};

class FrameEstimator {
 public:
  virtual ~FrameEstimator() = default;
  FrameEstimator() = default;
  FrameEstimator(const FrameEstimator&) = delete;
  FrameEstimator& operator=(const FrameEstimator&) = delete;

  [[nodiscard]] virtual const ModelInfo& info() const noexcept = 0;
  /// Restarts the activity window (e.g. after a long input gap).
  virtual void reset() noexcept = 0;
  /// Whether update() computes the predictive variance (config output.variance). Called at start-up and
  /// reload, never per frame (it may rebuild buffers). Estimators without a variance ignore it.
  virtual void set_compute_variance(bool /*on*/) {}
  /// Whether update() computes the variance now (what the last set_compute_variance() left in the
  /// estimator itself). Estimators without a variance: false.
  [[nodiscard]] virtual bool computes_variance() const noexcept { return false; }
  /// Per-joint variance (config output.joint_variance) when the model has its factors; false: the shared
  /// one. Called at start-up before make_output(): it sets info().variance_dim.
  virtual void set_joint_variance(bool /*on*/) {}
  /// x: info().input_dim features. Returns false if the estimate failed (then `out` is unspecified).
  virtual bool update(const Eigen::Ref<const Eigen::VectorXd>& x, PoseOutput& out) noexcept = 0;

  [[nodiscard]] PoseOutput make_output() const {
    PoseOutput o;
    o.mean = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(info().joint_names.size()));
    o.variance = Eigen::VectorXd::Zero(info().variance_dim);
    o.activity_weights = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(info().activity_names.size()));
    return o;
  }
};

/// Loads a model file into an estimator; throws imupose::Error (FormatError naming the file) when the
/// file is missing or invalid.
using EstimatorLoader = std::function<std::unique_ptr<FrameEstimator>(const std::string& model_path)>;

}  // namespace imupose::server
