// Everything a reload replaces: config, estimator, sources, frame assembly, calibration, features, the
// LCM link and the per-frame buffers. build_runtime() makes a complete one before it takes over, so an
// invalid config or model on SIGHUP leaves the running one untouched.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "imupose/motion/sensor_features.hpp"
#include "imupose/sensors/site_sample.hpp"
#include "server/calibration.hpp"
#include "server/config.hpp"
#include "server/frame_assembler.hpp"
#include "server/frame_estimator.hpp"
#include "server/lcm_link.hpp"
#include "server/poll_set.hpp"
#include "server/server.hpp"
#include "server/source_slot.hpp"

namespace imupose::server {

struct Runtime {
  Runtime(ServerConfig config, std::unique_ptr<FrameEstimator> estimator);
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  ServerConfig cfg;
  std::unique_ptr<FrameEstimator> est;
  std::unique_ptr<LcmLink> lcm;
  std::vector<SourceSlot> slots;
  FrameAssembler assembler;
  MountingCalibration calibration;
  SensorFeatures features;
  int master_site = -1;  ///< trigger: master: the site whose samples take frames; else -1

  // Per-frame buffers, sized once here.
  AssembledFrame frame;
  Eigen::Matrix3Xd corrected;
  Eigen::VectorXd x;
  PoseOutput out;
  /// STATUS_LOW_CONFIDENCE above this RMS per-joint sigma (rad); 0: never. Config, else the model's.
  double low_confidence_sigma = 0.0;
  std::vector<SiteSample> samples;
  PollSet poll_set;
  std::vector<char> slot_ready;  ///< per slot: poll() reported its fd (or it has none): read it this round
};

/// Loads the config at `config_path` and the model, checks one against the other, builds the sources
/// (not opened), loads the calibration file if present and creates the LCM link with `on_calibrate`
/// subscribed. Throws imupose::Error naming the key or file.
std::unique_ptr<Runtime> build_runtime(const std::string& config_path, const ServerOptions& options,
                                       LcmLink::CalibrateHandler on_calibrate);

/// Checks the model against the config (site count, input dimension, site names if the model has
/// them, roll centres). Throws FormatError naming both.
void check_model_against_config(const ModelInfo& model, const ServerConfig& config);

/// calibration.reference as 3 x sites (missing sites: zero).
Eigen::Matrix3Xd reference_matrix(const ServerConfig& config);

}  // namespace imupose::server
