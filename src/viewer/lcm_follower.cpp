#include "viewer/lcm_follower.hpp"

#include <chrono>

#include "imupose/core/error.hpp"

namespace imupose::viewer {

std::int64_t wall_clock_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

LcmFollower::LcmFollower(const std::string& url, MessageRouter& router)
    : url_(url), router_(router), lcm_(std::make_unique<lcm::LCM>(url)) {
  if (!lcm_->good()) throw DeviceError("poseview: cannot create an LCM instance for '" + url + "'");
  const ViewerChannels& c = router_.channels();
  for (const std::string* ch : {&c.pose, &c.sensors, &c.status, &c.skeleton}) {
    if (!ch->empty()) lcm_->subscribe(*ch, &LcmFollower::on_message, this);
  }
  thread_ = std::thread([this] { run(); });
}

LcmFollower::~LcmFollower() {
  stop_ = true;
  thread_.join();
}

void LcmFollower::run() {
  // The timeout only bounds how long a stop waits.
  while (!stop_) lcm_->handleTimeout(100);
}

void LcmFollower::on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  router_.route(channel, rbuf->data, static_cast<int>(rbuf->data_size), rbuf->recv_utime);
}

std::int64_t LcmFollower::now_us() const {
  return wall_clock_us();
}

SourceInfo LcmFollower::info() const {
  SourceInfo i;
  i.kind = "live";
  i.name = url_.empty() ? "LCM default URL" : url_;
  return i;
}

bool LcmFollower::set_paused(bool, std::string& error) {
  error = "a live LCM subscription cannot be paused (only an --lcm-log recording)";
  return false;
}

bool LcmFollower::seek(double, std::string& error) {
  error = "a live LCM subscription cannot seek (only an --lcm-log recording)";
  return false;
}

}  // namespace imupose::viewer
