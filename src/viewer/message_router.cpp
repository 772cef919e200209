#include "viewer/message_router.hpp"

#include "imupose/pose_t.hpp"
#include "imupose/sensor_frame_t.hpp"
#include "imupose/status_t.hpp"

namespace imupose::viewer {

namespace {

template <typename Msg>
bool decode(const void* data, int size, Msg& msg) {
  return msg.decode(data, 0, size) >= 0;
}

}  // namespace

void MessageRouter::route(const std::string& channel, const void* data, int size, std::int64_t received_us) {
  if (channel == channels_.pose) {
    imupose::pose_t msg;
    if (!decode(data, size, msg)) return void(++undecodable_);
    model_.on_pose(msg, received_us);
  } else if (channel == channels_.sensors) {
    imupose::sensor_frame_t msg;
    if (!decode(data, size, msg)) return void(++undecodable_);
    model_.on_sensor_frame(msg, received_us);
  } else if (channel == channels_.status) {
    imupose::status_t msg;
    if (!decode(data, size, msg)) return void(++undecodable_);
    model_.on_status(msg, received_us);
  } else if (channel == channels_.skeleton) {
    imupose::skeleton_t msg;
    if (!decode(data, size, msg)) return void(++undecodable_);
    model_.on_skeleton(msg);
    // Published at 1 Hz: rebuild the figure only when the skeleton itself changed (a reload), i.e.
    // when anything but the time stamp differs.
    imupose::skeleton_t timeless = msg;
    timeless.utime = 0;
    std::string encoded(static_cast<std::size_t>(timeless.getEncodedSize()), '\0');
    timeless.encode(encoded.data(), 0, static_cast<int>(encoded.size()));
    if (encoded == figure_for_) return;
    std::string problem;
    model_.set_figure(figures_ ? figures_(msg, problem) : nullptr,
                      problem.empty() ? "no figure model" : problem);
    figure_for_ = std::move(encoded);
  }
}

}  // namespace imupose::viewer
