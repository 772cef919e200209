// The recorded source: plays an lcm-logger file at its recorded pace (or `speed` times that) through
// the router, with pause and seek for the page's controls. Log time is the clock of everything it
// delivers (an event's receive time is its log time stamp), so site and staleness rules work in a
// recording exactly as live. Reads the file only: no LCM instance, no network, no multicast.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "viewer/message_router.hpp"
#include "viewer/pose_source.hpp"

namespace imupose::viewer {

struct LogPlayerOptions {
  double speed = 1.0;  ///< > 0
  bool loop = false;   ///< at the end start again; else pause on the last frame
  bool start_paused = false;
};

class LogPlayer final : public PoseSource {
 public:
  /// Scans the log once (its time span and skeleton messages). Throws FormatError naming the file when
  /// it cannot be read or holds no event, InvalidArgument for a speed <= 0.
  LogPlayer(const std::string& path, ViewModel& model, MessageRouter& router, LogPlayerOptions options = {});
  ~LogPlayer() override;
  LogPlayer(const LogPlayer&) = delete;
  LogPlayer& operator=(const LogPlayer&) = delete;

  [[nodiscard]] std::int64_t now_us() const override;
  [[nodiscard]] SourceInfo info() const override;
  bool set_paused(bool paused, std::string& error) override;
  /// Jumps to `position_s` after the first event (clamped to the log); while paused, the first pose
  /// at or after it is shown.
  bool seek(double position_s, std::string& error) override;

  [[nodiscard]] std::int64_t first_us() const noexcept { return first_us_; }
  [[nodiscard]] std::int64_t last_us() const noexcept { return last_us_; }

 private:
  struct Event {
    std::int64_t utime = 0;
    std::string channel;
    std::vector<std::uint8_t> data;
  };
  using Clock = std::chrono::steady_clock;

  void run();
  void restart_at(lcm::LogFile& log, std::int64_t target_us);
  std::int64_t clock_locked() const;

  std::string path_;
  ViewModel& model_;
  MessageRouter& router_;
  LogPlayerOptions options_;
  std::int64_t first_us_ = 0;
  std::int64_t last_us_ = 0;
  std::vector<Event> skeletons_;  ///< every skeleton message, to restore the right one after a seek

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  bool paused_ = false;
  bool ended_ = false;
  bool show_one_pose_ = false;  ///< paused, after a seek: deliver up to the next pose
  std::optional<std::int64_t> seek_to_;
  std::int64_t position_us_ = 0;  ///< log time when paused, or of the clock's anchor when playing
  Clock::time_point anchor_wall_;
  std::thread thread_;
};

}  // namespace imupose::viewer
