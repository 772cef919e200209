#include "viewer/message_router.hpp"

#include <algorithm>
#include <iostream>
#include <utility>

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

void warn_on_stderr(const std::string& line) {
  std::cerr << line << std::endl;
}

void MessageRouter::skip(const std::string& channel, const char* type) {
  ++undecodable_;
  if (std::find(warned_channels_.begin(), warned_channels_.end(), channel) != warned_channels_.end()) return;
  warned_channels_.push_back(channel);
  if (warn_)
    warn_(std::string("poseview: skipping messages on ") + channel + " that do not decode as " + type +
          " (another version of the type, e.g. a recording of an older poseserver; said once per channel)");
}

void MessageRouter::route(const std::string& channel, const void* data, int size, std::int64_t received_us) {
  if (channel == channels_.pose) {
    imupose::pose_t msg;
    if (!decode(data, size, msg)) return skip(channel, "imupose.pose_t");
    model_.on_pose(std::move(msg), received_us);
  } else if (channel == channels_.sensors) {
    imupose::sensor_frame_t msg;
    if (!decode(data, size, msg)) return skip(channel, "imupose.sensor_frame_t");
    model_.on_sensor_frame(std::move(msg), received_us);
  } else if (channel == channels_.status) {
    imupose::status_t msg;
    if (!decode(data, size, msg)) return skip(channel, "imupose.status_t");
    model_.on_status(std::move(msg), received_us);
  } else if (channel == channels_.skeleton) {
    imupose::skeleton_t msg;
    if (!decode(data, size, msg)) return skip(channel, "imupose.skeleton_t");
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
