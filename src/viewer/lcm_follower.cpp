#include "viewer/lcm_follower.hpp"

#include <chrono>

#include "imupose/core/error.hpp"

namespace imupose::viewer {

std::int64_t wall_clock_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

LcmFollower::LcmFollower(const std::string& url, MessageRouter& router, ChangeSignal& changes,
                         std::chrono::microseconds batch_period)
    : url_(url), router_(router), changes_(changes), batch_period_(batch_period) {
  if (const std::optional<UdpmAddress> group = parse_udpm_url(url)) {
    udpm_ = std::make_unique<UdpmReceiver>(*group);
  } else {
    lcm_ = std::make_unique<lcm::LCM>(url);
    if (!lcm_->good()) throw DeviceError("poseview: cannot create an LCM instance for '" + url + "'");
    const ViewerChannels& c = router_.channels();
    for (const std::string* ch : {&c.pose, &c.sensors, &c.status, &c.skeleton}) {
      if (!ch->empty()) lcm_->subscribe(*ch, &LcmFollower::on_message, this);
    }
  }
  thread_ = std::thread([this] { run(); });
}

LcmFollower::~LcmFollower() {
  stop_ = true;
  thread_.join();
}

void LcmFollower::run() {
  while (!stop_) {
    bool took = false;
    {
      const ChangeSignal::Batch batch(changes_);
      took = take_batch();
    }
    if (took) std::this_thread::sleep_for(batch_period_);  // let the next batch gather
  }
}

bool LcmFollower::take_batch() {
  // The 100 ms only bound how long a stop waits.
  if (udpm_) {
    if (!udpm_->wait(100)) return false;
    udpm_->drain([this](const std::string& channel, const std::uint8_t* data, std::size_t size,
                        std::int64_t received_us) {
      router_.route(channel, data, static_cast<int>(size), received_us);
    });
    return true;
  }
  const int handled = lcm_->handleTimeout(100);
  while (handled > 0 && !stop_ && lcm_->handleTimeout(0) > 0) {
  }
  return handled != 0;  // an LCM error too: it must not spin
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
