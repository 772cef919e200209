// The live source: its own LCM instance and thread, subscribed to poseserver's channels, so that
// the HTTP threads never touch LCM and the daemon's publishing never waits for the viewer.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "viewer/message_router.hpp"
#include "viewer/pose_source.hpp"

namespace imupose::viewer {

class LcmFollower final : public PoseSource {
 public:
  /// `url`: LCM provider URL ("" = LCM's default). Throws DeviceError when LCM cannot be created.
  LcmFollower(const std::string& url, MessageRouter& router);
  ~LcmFollower() override;
  LcmFollower(const LcmFollower&) = delete;
  LcmFollower& operator=(const LcmFollower&) = delete;

  [[nodiscard]] std::int64_t now_us() const override;
  [[nodiscard]] SourceInfo info() const override;
  bool set_paused(bool paused, std::string& error) override;
  bool seek(double position_s, std::string& error) override;

 private:
  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void run();

  std::string url_;
  MessageRouter& router_;
  std::unique_ptr<lcm::LCM> lcm_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// Wall-clock microseconds, LCM's receive-time clock.
std::int64_t wall_clock_us();

}  // namespace imupose::viewer
