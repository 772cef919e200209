// poseserver's LCM side: per frame it marshals imupose.pose_t and imupose.sensor_frame_t into messages
// and a buffer sized at start-up (no allocation on the per-frame path); once a second skeleton_t (built
// once, at construction) and status_t; in, calibrate_t commands on lcm.calibrate_channel.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include "imupose/calibrate_t.hpp"
#include "imupose/pose_t.hpp"
#include "imupose/sensor_frame_t.hpp"
#include "imupose/skeleton_t.hpp"
#include "imupose/status_t.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "server/config.hpp"
#include "server/frame_assembler.hpp"
#include "server/frame_estimator.hpp"

namespace imupose::server {

class LcmLink {
 public:
  using CalibrateHandler = std::function<void(double duration_s)>;

  /// `lcm`: a shared instance (in-process memq:// tests), or null for a new one on config.lcm.url.
  /// `pose_template`: the estimator's output buffers (their sizes fix the messages' array lengths);
  /// with output.variance off pose_t.variance is empty, so nobody mistakes 0 for a variance.
  /// Throws DeviceError "<config>: lcm.url: ..." when the instance cannot be created.
  LcmLink(std::shared_ptr<lcm::LCM> lcm, const ServerConfig& config, const ModelInfo& model,
          const PoseOutput& pose_template);
  ~LcmLink();
  LcmLink(const LcmLink&) = delete;
  LcmLink& operator=(const LcmLink&) = delete;

  /// Subscribes `handler` to lcm.calibrate_channel (nothing when that is empty).
  void subscribe_calibrate(CalibrateHandler handler);
  /// The descriptor the loop polls for incoming commands.
  [[nodiscard]] int fd() const;
  /// Dispatches the commands already received, without waiting.
  void handle_pending();

  /// sensor_frame_t of `frame` on lcm.sensor_channel (nothing when that is empty).
  void publish_sensor_frame(const AssembledFrame& frame, std::int64_t seq) noexcept;
  /// pose_t of `frame` and `out` on lcm.pose_channel; `status`: pose_t::STATUS_* bits.
  void publish_pose(const AssembledFrame& frame, const PoseOutput& out, std::int64_t seq, std::int32_t status,
                    std::int64_t latency_us) noexcept;
  /// The model's names and body and the config's sites, as given at construction, stamped `now` (once a
  /// second, so late subscribers learn them). Allocation-free after the first call.
  void publish_skeleton(std::int64_t now);
  void publish_status(const imupose::status_t& status);

 private:
  void on_calibrate(const lcm::ReceiveBuffer*, const std::string&, const imupose::calibrate_t* msg);
  void publish_buffer(const std::string& channel, int len) noexcept;
  template <typename Msg>
  void publish_message(const std::string& channel, const Msg& msg);

  std::shared_ptr<lcm::LCM> lcm_;
  LcmConfig channels_;
  std::vector<std::string> sites_;
  lcm::Subscription* calibrate_sub_ = nullptr;
  CalibrateHandler on_calibrate_;
  imupose::pose_t pose_;
  imupose::sensor_frame_t sensor_frame_;
  imupose::skeleton_t skeleton_;
  std::vector<std::uint8_t> buf_;
};

}  // namespace imupose::server
