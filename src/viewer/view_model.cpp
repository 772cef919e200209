#include "viewer/view_model.hpp"

#include <algorithm>
#include <utility>

namespace imupose::viewer {

namespace {
constexpr std::size_t kRateRing = 512;  // more poses than any daemon publishes in a second
}

void ViewModel::set_figure(std::shared_ptr<const FigureModel> figure, std::string problem) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    figure_ = std::move(figure);
    figure_problem_ = figure_ ? std::string() : std::move(problem);
  }
  changes_.bump();
}

void ViewModel::on_skeleton(const imupose::skeleton_t& msg) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    skeleton_ = msg;
  }
  changes_.bump();
}

void ViewModel::on_pose(imupose::pose_t msg, std::int64_t received_us) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pose_ = std::move(msg);
    pose_received_us_ = received_us;
    if (recent_pose_times_.size() < kRateRing) {
      recent_pose_times_.push_back(received_us);
    } else {
      recent_pose_times_[recent_next_] = received_us;
      recent_next_ = (recent_next_ + 1) % kRateRing;
    }
  }
  changes_.bump();
}

void ViewModel::on_sensor_frame(imupose::sensor_frame_t msg, std::int64_t received_us) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    frame_ = std::move(msg);
    frame_received_us_ = received_us;
  }
  // No bump: poseserver publishes a frame right before the pose made from it, whose bump shows both.
}

void ViewModel::on_status(imupose::status_t msg, std::int64_t received_us) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    status_ = std::move(msg);
    status_received_us_ = received_us;
  }
  changes_.bump();
}

void ViewModel::clear_stream() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pose_.reset();
    frame_.reset();
    status_.reset();
    pose_received_us_ = 0;
    status_received_us_ = 0;
    recent_pose_times_.clear();
    recent_next_ = 0;
  }
  changes_.bump();
}

Snapshot ViewModel::snapshot(std::int64_t now_us) const {
  std::lock_guard<std::mutex> lock(mutex_);
  Snapshot s;
  if (skeleton_) {
    s.model_id = skeleton_->model_id;
    s.activity_names = skeleton_->activity_names;
    s.site_names = skeleton_->site_names;
  } else if (frame_) {
    s.site_names = frame_->site_names;
  }
  s.problem = figure_problem_;
  if (figure_) {
    s.point_names = figure_->point_names();
    s.point_parents = figure_->point_parents();
  }
  if (pose_) {
    const imupose::pose_t& p = *pose_;
    s.has_pose = true;
    s.seq = p.seq;
    s.utime = p.utime;
    s.pose_age_s = static_cast<double>(now_us - pose_received_us_) * 1e-6;
    s.status = p.status;
    s.latency_us = p.latency_us;
    s.activity_weights = p.activity_weights;
    s.frame_class = p.frame_class;
    s.window_class = p.window_class;
    s.pose_rate_hz = static_cast<double>(
        std::count_if(recent_pose_times_.begin(), recent_pose_times_.end(),
                      [&](std::int64_t t) { return t > now_us - 1000000 && t <= now_us; }));
    if (figure_ && static_cast<int>(p.joint_angles.size()) == figure_->num_angles()) {
      figure_->compute(p.joint_angles, s.points);
      s.point_sigma_m = point_position_sigma(*figure_, s.points, p.variance);
    } else if (figure_) {
      s.problem = "pose has " + std::to_string(p.joint_angles.size()) +
                  " joint angles; the skeleton expects " + std::to_string(figure_->num_angles());
    }
  }

  SiteEvidence e;
  e.num_sites = static_cast<int>(s.site_names.size());
  if (pose_) {
    e.pose_degraded_mask = pose_->degraded_sites;
    e.pose_received_us = pose_received_us_;
  }
  s.site_age_s.assign(s.site_names.size(), -1.0);
  if (frame_ && frame_->site_names == s.site_names) {
    e.sample_utime = frame_->sample_utime;
    for (std::size_t k = 0; k < s.site_names.size(); ++k) {
      if (frame_->sample_utime[k] != 0)
        s.site_age_s[k] = static_cast<double>(frame_->age_us[k] + (now_us - frame_received_us_)) * 1e-6;
    }
  }
  if (status_) {
    e.status_received_us = status_received_us_;
    e.status_state.assign(s.site_names.size(), -1);
    const auto& named = status_->body_sites;
    for (std::size_t k = 0; k < s.site_names.size(); ++k) {
      const auto it = std::find(named.begin(), named.end(), s.site_names[k]);
      const auto i = static_cast<std::size_t>(it - named.begin());
      if (it != named.end() && i < status_->site_state.size()) e.status_state[k] = status_->site_state[i];
    }
  }
  s.site_states = site_states(e, now_us, stalled_after_us_);
  return s;
}

}  // namespace imupose::viewer
