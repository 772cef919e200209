// The viewer's picture of the daemon: the newest pose, sensor frame, status and skeleton, kept as
// received (a copy per message, nothing computed on the LCM thread), and the snapshot a page or a
// script gets, computed on demand: joint positions through the figure model, their uncertainty, the
// activity weights, each site's state and the latencies. So the work per pose is a copy, and the
// forward kinematics run at most at the display rate, whatever the pose rate.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imupose/pose_t.hpp"
#include "imupose/sensor_frame_t.hpp"
#include "imupose/skeleton_t.hpp"
#include "imupose/status_t.hpp"
#include "viewer/change_signal.hpp"
#include "viewer/figure_model.hpp"
#include "viewer/site_state.hpp"

namespace imupose::viewer {

/// Where the messages come from, as the page shows it.
struct SourceInfo {
  std::string kind = "live";  ///< "live" (LCM subscription) or "log" (lcm-logger file)
  std::string name;           ///< LCM URL or log file
  bool paused = false;
  bool ended = false;     ///< a log played to its end
  double position_s = 0;  ///< log: time since its first event
  double duration_s = 0;
};

struct Snapshot {
  bool has_pose = false;
  std::int64_t seq = -1;
  std::int64_t utime = 0;
  double pose_age_s = 0;  ///< now − when the newest pose was received
  std::int32_t status = 0;
  std::int32_t latency_us = 0;  ///< the daemon's (pose_t.latency_us)
  double pose_rate_hz = 0;      ///< poses received per second over the last second
  std::string model_id;
  std::vector<std::string> point_names;
  std::vector<int> point_parents;
  std::vector<Eigen::Vector3d> points;
  std::vector<double> point_sigma_m;  ///< positional uncertainty per point (FigureModel)
  std::vector<std::string> activity_names;
  std::vector<double> activity_weights;
  int frame_class = -1;
  int window_class = -1;
  std::vector<std::string> site_names;
  std::vector<SiteState> site_states;
  std::vector<double> site_age_s;  ///< from the newest sensor frame; < 0: never sampled
  std::string problem;             ///< why no figure is drawn, if none is
  SourceInfo source;
};

class ViewModel {
 public:
  /// `stalled_after_us`: without a pose for this long the stream counts as stopped (site_state.hpp).
  explicit ViewModel(std::int64_t stalled_after_us = 500000) : stalled_after_us_(stalled_after_us) {}

  /// Installs the figure for the current skeleton (null: none can be drawn; `problem` says why).
  void set_figure(std::shared_ptr<const FigureModel> figure, std::string problem = {});
  void on_skeleton(const imupose::skeleton_t& msg);
  void on_pose(imupose::pose_t msg, std::int64_t received_us);
  void on_sensor_frame(imupose::sensor_frame_t msg, std::int64_t received_us);
  void on_status(imupose::status_t msg, std::int64_t received_us);
  /// Forgets poses, frames and status (a seek in a log: they belong to another time).
  void clear_stream();

  /// Bumped on every change; page streams wait on it.
  ChangeSignal& changes() { return changes_; }

  /// The view at `now_us` (the receive times' clock).
  [[nodiscard]] Snapshot snapshot(std::int64_t now_us) const;

 private:
  mutable std::mutex mutex_;
  ChangeSignal changes_;
  std::int64_t stalled_after_us_;
  std::shared_ptr<const FigureModel> figure_;
  std::string figure_problem_ = "no skeleton received yet";
  std::optional<imupose::skeleton_t> skeleton_;
  std::optional<imupose::pose_t> pose_;
  std::int64_t pose_received_us_ = 0;
  std::optional<imupose::sensor_frame_t> frame_;
  std::int64_t frame_received_us_ = 0;
  std::optional<imupose::status_t> status_;
  std::int64_t status_received_us_ = 0;
  std::vector<std::int64_t> recent_pose_times_;  ///< ring of receive times for the rate
  std::size_t recent_next_ = 0;
};

}  // namespace imupose::viewer
