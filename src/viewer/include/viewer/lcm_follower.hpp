// The live source: its own LCM instance and thread, subscribed to poseserver's channels, so that
// the HTTP threads never touch LCM and the daemon's publishing never waits for the viewer.
//
// The thread takes the messages in batches, at most one batch per `batch_period` (default: the
// fastest display period, 1/60 s): it waits for a message, takes it and everything queued with it,
// tells the page streams once, and sleeps out the period while the next messages queue up. A udpm://
// URL (LCM's multicast, the live case) is read by the viewer's own UdpmReceiver: one recvmmsg() per
// batch instead of LCM 1.3.1's five system calls and two thread hand-offs per message, which at 100
// poses/s (a pose and a sensor frame each) was most of the viewer's CPU. Other providers go through
// LCM. Receive times stay exact either way: the kernel's (SO_TIMESTAMP) or LCM's, per message.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "viewer/change_signal.hpp"
#include "viewer/message_router.hpp"
#include "viewer/pose_source.hpp"
#include "viewer/udpm_receiver.hpp"

namespace imupose::viewer {

class LcmFollower final : public PoseSource {
 public:
  static constexpr std::chrono::microseconds kDefaultBatchPeriod{16667};

  /// `url`: LCM provider URL ("" = LCM's default); `changes`: the signal the routed messages bump
  /// (held for each batch). Throws DeviceError when LCM cannot be created.
  LcmFollower(const std::string& url, MessageRouter& router, ChangeSignal& changes,
              std::chrono::microseconds batch_period = kDefaultBatchPeriod);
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
  /// One batch: waits up to 100 ms for a message, takes everything queued; false when none came.
  bool take_batch();

  std::string url_;
  MessageRouter& router_;
  ChangeSignal& changes_;
  std::chrono::microseconds batch_period_;
  std::unique_ptr<UdpmReceiver> udpm_;  ///< udpm:// URLs
  std::unique_ptr<lcm::LCM> lcm_;       ///< any other provider
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// Wall-clock microseconds, LCM's receive-time clock.
std::int64_t wall_clock_us();

}  // namespace imupose::viewer
