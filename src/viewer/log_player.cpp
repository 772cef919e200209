#include "viewer/log_player.hpp"

#include <algorithm>
#include <cmath>

#include "imupose/core/error.hpp"

namespace imupose::viewer {

LogPlayer::LogPlayer(const std::string& path, ViewModel& model, MessageRouter& router,
                     LogPlayerOptions options)
    : path_(path), model_(model), router_(router), options_(options) {
  if (!(options_.speed > 0) || !std::isfinite(options_.speed))
    throw InvalidArgument("poseview: --speed must be > 0");
  lcm::LogFile log(path, "r");
  if (!log.good()) throw FormatError(path + ": cannot open as an lcm-logger file");
  bool any = false;
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
    if (!any) first_us_ = ev->timestamp;
    any = true;
    last_us_ = std::max(last_us_, ev->timestamp);
    if (ev->channel == router_.channels().skeleton) {
      const auto* bytes = static_cast<const std::uint8_t*>(ev->data);
      skeletons_.push_back({ev->timestamp, ev->channel, {bytes, bytes + ev->datalen}});
    }
  }
  if (!any) throw FormatError(path + ": holds no LCM event (not an lcm-logger file, or empty)");
  paused_ = options_.start_paused;
  position_us_ = first_us_;
  anchor_wall_ = Clock::now();
  seek_to_ = first_us_;
  show_one_pose_ = paused_;
  thread_ = std::thread([this] { run(); });
}

LogPlayer::~LogPlayer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

std::int64_t LogPlayer::clock_locked() const {
  if (paused_ || ended_) return position_us_;
  const double elapsed_us = std::chrono::duration<double, std::micro>(Clock::now() - anchor_wall_).count();
  return position_us_ + static_cast<std::int64_t>(elapsed_us * options_.speed);
}

std::int64_t LogPlayer::now_us() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return clock_locked();
}

SourceInfo LogPlayer::info() const {
  std::lock_guard<std::mutex> lock(mutex_);
  SourceInfo i;
  i.kind = "log";
  i.name = path_;
  i.paused = paused_;
  i.ended = ended_;
  i.position_s = static_cast<double>(std::min(clock_locked(), last_us_) - first_us_) * 1e-6;
  i.duration_s = static_cast<double>(last_us_ - first_us_) * 1e-6;
  return i;
}

bool LogPlayer::set_paused(bool paused, std::string& /*error*/) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (paused == paused_ && !ended_) return true;
    if (!paused && ended_) {
      seek_to_ = first_us_;  // play after the end: from the start
    } else if (paused) {
      position_us_ = clock_locked();
    } else {
      anchor_wall_ = Clock::now();
    }
    paused_ = paused;
  }
  cv_.notify_all();
  model_.changes().bump();
  return true;
}

bool LogPlayer::seek(double position_s, std::string& error) {
  if (!std::isfinite(position_s)) {
    error = "seek position must be a number of seconds";
    return false;
  }
  const auto offset = static_cast<std::int64_t>(std::llround(std::max(0.0, position_s) * 1e6));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    seek_to_ = std::min(first_us_ + offset, last_us_);
  }
  cv_.notify_all();
  return true;
}

void LogPlayer::restart_at(lcm::LogFile& log, std::int64_t target_us) {
  log.seekToTimestamp(target_us);
  model_.clear_stream();
  // The skeleton in force at the target: the newest at or before it, else the first of the log.
  const Event* skeleton = nullptr;
  for (const Event& e : skeletons_) {
    if (e.utime <= target_us || skeleton == nullptr) skeleton = &e;
    if (e.utime > target_us) break;
  }
  if (skeleton != nullptr)
    router_.route(skeleton->channel, skeleton->data.data(), static_cast<int>(skeleton->data.size()),
                  target_us);
}

void LogPlayer::run() {
  lcm::LogFile log(path_, "r");
  std::optional<Event> pending;
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    if (seek_to_) {
      const std::int64_t target = *seek_to_;
      seek_to_.reset();
      pending.reset();
      lock.unlock();
      restart_at(log, target);
      lock.lock();
      position_us_ = target;
      anchor_wall_ = Clock::now();
      ended_ = false;
      show_one_pose_ = paused_;
      continue;
    }
    if (paused_ && !show_one_pose_) {
      cv_.wait(lock, [&] { return stop_ || !paused_ || seek_to_; });
      continue;
    }
    if (!pending) {
      lock.unlock();
      const lcm::LogEvent* ev = log.readNextEvent();
      if (ev != nullptr) {
        const auto* bytes = static_cast<const std::uint8_t*>(ev->data);
        pending = Event{ev->timestamp, ev->channel, {bytes, bytes + ev->datalen}};
      }
      lock.lock();
      if (!pending) {
        if (options_.loop) {
          seek_to_ = first_us_;
        } else {
          position_us_ = last_us_;
          ended_ = true;
          paused_ = true;
          show_one_pose_ = false;
          model_.changes().bump();
        }
        continue;
      }
    }
    if (!paused_) {
      const double ahead_us = static_cast<double>(pending->utime - position_us_) / options_.speed;
      const auto due = anchor_wall_ + std::chrono::microseconds(static_cast<std::int64_t>(ahead_us));
      const auto anchor = anchor_wall_;
      if (cv_.wait_until(lock, due, [&] { return stop_ || paused_ || seek_to_ || anchor_wall_ != anchor; }))
        continue;  // interrupted: re-evaluate with the event kept
    }
    const Event e = std::move(*pending);
    pending.reset();
    if (paused_ && e.channel == router_.channels().pose) show_one_pose_ = false;
    if (paused_) position_us_ = e.utime;
    lock.unlock();
    router_.route(e.channel, e.data.data(), static_cast<int>(e.data.size()), e.utime);
    lock.lock();
  }
}

}  // namespace imupose::viewer
