#include "server/lcm_link.hpp"

#include <algorithm>
#include <climits>

#include "imupose/core/error.hpp"
#include "server/body_message.hpp"

namespace imupose::server {

LcmLink::LcmLink(std::shared_ptr<lcm::LCM> lcm, const ServerConfig& config, const ModelInfo& model,
                 const PoseOutput& pose_template)
    : lcm_(lcm ? std::move(lcm) : std::make_shared<lcm::LCM>(config.lcm.url)),
      channels_(config.lcm),
      sites_(config.sites) {
  if (!lcm_->good())
    throw DeviceError(config.path + ": lcm.url: cannot create LCM instance for '" + config.lcm.url + "'");
  const auto n = sites_.size();
  pose_.num_joints = static_cast<std::int32_t>(model.joint_names.size());
  pose_.joint_angles.assign(model.joint_names.size(), 0.0);
  pose_.num_variance = config.output.variance ? static_cast<std::int32_t>(pose_template.variance.size()) : 0;
  pose_.variance.assign(static_cast<std::size_t>(pose_.num_variance), 0.0);
  pose_.num_activities = static_cast<std::int32_t>(model.activity_names.size());
  pose_.activity_weights.assign(model.activity_names.size(), 0.0);
  sensor_frame_.num_sites = static_cast<std::int32_t>(n);
  sensor_frame_.site_names = sites_;
  sensor_frame_.yaw.assign(n, 0.0);
  sensor_frame_.pitch.assign(n, 0.0);
  sensor_frame_.roll.assign(n, 0.0);
  sensor_frame_.sample_utime.assign(n, 0);
  sensor_frame_.age_us.assign(n, 0);
  // The skeleton is the runtime's model and sites: built once, so its 1 Hz repeat only stamps the time.
  skeleton_.model_id = model.id;
  skeleton_.num_joints = static_cast<std::int32_t>(model.joint_names.size());
  skeleton_.joint_names = model.joint_names;
  skeleton_.joint_units.assign(model.joint_names.size(), "rad");
  skeleton_.num_activities = static_cast<std::int32_t>(model.activity_names.size());
  skeleton_.activity_names = model.activity_names;
  skeleton_.num_sites = static_cast<std::int32_t>(n);
  skeleton_.site_names = sites_;
  skeleton_.representation = std::string(representation_name(model.representation));
  set_body(skeleton_, model.body);
  buf_.resize(static_cast<std::size_t>(std::max(pose_.getEncodedSize(), sensor_frame_.getEncodedSize())) +
              256);
}

LcmLink::~LcmLink() {
  // A shared (injected) LCM instance outlives us: do not leave a handler pointing at a dead link.
  if (calibrate_sub_ != nullptr) lcm_->unsubscribe(calibrate_sub_);
}

void LcmLink::subscribe_calibrate(CalibrateHandler handler) {
  on_calibrate_ = std::move(handler);
  if (!channels_.calibrate_channel.empty() && calibrate_sub_ == nullptr)
    calibrate_sub_ = lcm_->subscribe(channels_.calibrate_channel, &LcmLink::on_calibrate, this);
}

int LcmLink::fd() const {
  return lcm_->getFileno();
}

void LcmLink::handle_pending() {
  lcm_->handleTimeout(0);
}

void LcmLink::on_calibrate(const lcm::ReceiveBuffer*, const std::string&, const imupose::calibrate_t* msg) {
  if (on_calibrate_) on_calibrate_(msg->duration_s);
}

void LcmLink::publish_buffer(const std::string& channel, int len) noexcept {
  if (len > 0) lcm_->publish(channel, buf_.data(), static_cast<unsigned>(len));
}

template <typename Msg>
void LcmLink::publish_message(const std::string& channel, const Msg& msg) {
  if (channel.empty()) return;
  const int need = msg.getEncodedSize();
  if (need > static_cast<int>(buf_.size()))
    buf_.resize(static_cast<std::size_t>(need));  // a 1 Hz message larger than any before: once
  publish_buffer(channel, msg.encode(buf_.data(), 0, need));
}

void LcmLink::publish_sensor_frame(const AssembledFrame& frame, std::int64_t seq) noexcept {
  if (channels_.sensor_channel.empty()) return;
  auto& f = sensor_frame_;
  f.utime = frame.newest_utime;
  f.seq = seq;
  for (std::size_t s = 0; s < static_cast<std::size_t>(f.num_sites); ++s) {
    f.yaw[s] = frame.ypr(0, static_cast<Eigen::Index>(s));
    f.pitch[s] = frame.ypr(1, static_cast<Eigen::Index>(s));
    f.roll[s] = frame.ypr(2, static_cast<Eigen::Index>(s));
    f.sample_utime[s] = frame.sample_utime[s];
    f.age_us[s] = frame.age_us[s];
  }
  f.degraded_sites = static_cast<std::int32_t>(frame.degraded_mask);
  publish_buffer(channels_.sensor_channel, f.encode(buf_.data(), 0, static_cast<int>(buf_.size())));
}

void LcmLink::publish_pose(const AssembledFrame& frame, const PoseOutput& out, std::int64_t seq,
                           std::int32_t status, std::int64_t latency_us) noexcept {
  auto& p = pose_;
  p.utime = frame.newest_utime;
  p.seq = seq;
  for (Eigen::Index i = 0; i < out.mean.size() && i < p.num_joints; ++i)
    p.joint_angles[static_cast<std::size_t>(i)] = out.mean(i);
  for (Eigen::Index i = 0; i < out.variance.size() && i < p.num_variance; ++i)
    p.variance[static_cast<std::size_t>(i)] = out.variance(i);
  for (Eigen::Index i = 0; i < out.activity_weights.size() && i < p.num_activities; ++i)
    p.activity_weights[static_cast<std::size_t>(i)] = out.activity_weights(i);
  p.frame_class = static_cast<std::int16_t>(out.frame_class);
  p.window_class = static_cast<std::int16_t>(out.window_class);
  p.degraded_sites = static_cast<std::int32_t>(frame.degraded_mask);
  p.status = status;
  p.latency_us = static_cast<std::int32_t>(std::clamp<std::int64_t>(latency_us, 0, INT32_MAX));
  publish_buffer(channels_.pose_channel, p.encode(buf_.data(), 0, static_cast<int>(buf_.size())));
}

void LcmLink::publish_skeleton(std::int64_t now) {
  skeleton_.utime = now;
  publish_message(channels_.skeleton_channel, skeleton_);
}

void LcmLink::publish_status(const imupose::status_t& status) {
  publish_message(channels_.status_channel, status);
}

}  // namespace imupose::server
