// Aligning a recorded sensor log with a mocap take whose clock differs (the sensors log on their own
// clock, not from the mocap's frame 0): the log is resampled onto the mocap frame grid and the time
// offset is the lag that maximises the normalised cross-correlation between a sensor signal from the
// log and the same signal computed from the mocap through a virtual sensor (virtual_sensor.hpp).
//
// Convention: mocap_time = log_time + offset. Times in seconds (a log's int64 microseconds / 1e6).
// Use signals that are continuous functions of the orientation: pitch, or the gravity components of
// sensor_features.hpp. A wrapped roll jumps by 2*pi and linear resampling across the jump is wrong.
#pragma once

#include "imupose/core/error.hpp"
#include "imupose/core/orientation.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace imupose {

/// Linear interpolation of samples (t, v) (t strictly increasing; v has one column per signal) at the
/// query times; rows outside [t.front(), t.back()] are NaN. Throws InvalidArgument for size mismatches
/// or non-increasing t.
[[nodiscard]] inline Eigen::MatrixXd resample_linear(const Eigen::Ref<const Eigen::VectorXd>& t,
                                                     const Eigen::Ref<const Eigen::MatrixXd>& v,
                                                     const Eigen::Ref<const Eigen::VectorXd>& t_query) {
  if (t.size() != v.rows())
    throw InvalidArgument("resample_linear: " + std::to_string(t.size()) + " times for " +
                          std::to_string(v.rows()) + " samples");
  for (Eigen::Index i = 1; i < t.size(); ++i)
    if (!(t(i) > t(i - 1)))
      throw InvalidArgument("resample_linear: sample times must increase strictly (index " +
                            std::to_string(i) + ")");
  Eigen::MatrixXd out(t_query.size(), v.cols());
  out.setConstant(std::numeric_limits<double>::quiet_NaN());
  if (t.size() == 0) return out;
  Eigen::Index j = 0;
  for (Eigen::Index q = 0; q < t_query.size(); ++q) {
    const double tq = t_query(q);
    if (!(tq >= t(0) && tq <= t(t.size() - 1))) continue;
    if (t.size() == 1) {
      out.row(q) = v.row(0);
      continue;
    }
    // Queries are usually increasing: continue from the last segment, restart if they go back.
    if (j > 0 && tq < t(j)) j = 0;
    while (j + 2 < t.size() && t(j + 1) < tq) ++j;
    const double w = (tq - t(j)) / (t(j + 1) - t(j));
    out.row(q) = (1.0 - w) * v.row(j) + w * v.row(j + 1);
  }
  return out;
}

/// Orientation resampling for yaw/pitch/roll tracks (frames x 3, radians): slerp between the two
/// neighbouring samples' quaternions, so wrap-around and the pitch singularity need no special care.
/// Rows outside the sample range are NaN. Same preconditions as resample_linear.
[[nodiscard]] inline Eigen::MatrixX3d resample_ypr(const Eigen::Ref<const Eigen::VectorXd>& t,
                                                   const Eigen::Ref<const Eigen::MatrixX3d>& ypr,
                                                   const Eigen::Ref<const Eigen::VectorXd>& t_query) {
  // Reuse resample_linear's checks and segment search on the sample index, then slerp.
  Eigen::MatrixXd index(t.size(), 1);
  for (Eigen::Index i = 0; i < t.size(); ++i) index(i, 0) = static_cast<double>(i);
  if (ypr.rows() != t.size())
    throw InvalidArgument("resample_ypr: " + std::to_string(t.size()) + " times for " +
                          std::to_string(ypr.rows()) + " samples");
  const Eigen::MatrixXd pos = resample_linear(t, index, t_query);
  Eigen::MatrixX3d out(t_query.size(), 3);
  for (Eigen::Index q = 0; q < t_query.size(); ++q) {
    const double p = pos(q, 0);
    if (!std::isfinite(p)) {
      out.row(q).setConstant(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    const Eigen::Index i = std::min<Eigen::Index>(static_cast<Eigen::Index>(std::floor(p)), t.size() - 1);
    const double w = p - static_cast<double>(i);
    const Eigen::Quaterniond a = ypr_to_quaternion(ypr.row(i).transpose());
    const Eigen::Quaterniond b = i + 1 < t.size() ? ypr_to_quaternion(ypr.row(i + 1).transpose()) : a;
    out.row(q) = quaternion_to_ypr(a.slerp(w, b)).transpose();
  }
  return out;
}

struct TimeAlignmentOptions {
  double max_offset_s = 10.0;         ///< search |offset - (reference_t0 - log_t0)| up to this [s]
  double min_overlap_fraction = 0.5;  ///< of the shorter signal, for a lag to be considered
};

struct TimeOffsetEstimate {
  double offset_s = 0.0;     ///< mocap_time = log_time + offset_s (sub-frame, parabolic refinement)
  double correlation = 0.0;  ///< normalised cross-correlation at the integer peak, in [-1, 1]
  int lag_frames = 0;        ///< integer peak lag on the frame grid
  int overlap_frames = 0;    ///< frames compared at the peak
  int lags_searched = 0;
};

/// Estimates the offset between a log signal (times log_t [s], values log_v: samples x channels) and
/// the same signal from the mocap (reference: frames x channels, frame k at reference_t0 + k/frame_rate).
/// The log is linearly resampled onto the frame grid starting at its first sample; for each lag the
/// normalised cross-correlation over the overlap (channels pooled: sum of covariances over the root of
/// the summed variances) is computed; the best integer lag is refined by a parabola through its
/// neighbours. Throws InvalidArgument for bad sizes/rate or when no lag has enough overlap or variance.
[[nodiscard]] inline TimeOffsetEstimate estimate_time_offset(
    const Eigen::Ref<const Eigen::MatrixXd>& reference, double frame_rate, double reference_t0,
    const Eigen::Ref<const Eigen::VectorXd>& log_t, const Eigen::Ref<const Eigen::MatrixXd>& log_v,
    const TimeAlignmentOptions& options = {}) {
  if (!(frame_rate > 0.0) || !std::isfinite(frame_rate))
    throw InvalidArgument("estimate_time_offset: frame rate must be > 0");
  if (reference.cols() != log_v.cols() || reference.cols() == 0)
    throw InvalidArgument("estimate_time_offset: reference has " + std::to_string(reference.cols()) +
                          " channels, log " + std::to_string(log_v.cols()));
  if (log_t.size() < 2 || reference.rows() < 2)
    throw InvalidArgument("estimate_time_offset: need at least 2 log samples and 2 reference frames");
  const double dt = 1.0 / frame_rate;
  const double log_t0 = log_t(0);
  const auto grid_n =
      static_cast<Eigen::Index>(std::floor((log_t(log_t.size() - 1) - log_t0) * frame_rate)) + 1;
  Eigen::VectorXd grid(grid_n);
  for (Eigen::Index j = 0; j < grid_n; ++j) grid(j) = log_t0 + static_cast<double>(j) * dt;
  const Eigen::MatrixXd u = resample_linear(log_t, log_v, grid);

  const Eigen::Index n_ref = reference.rows();
  const double shorter = static_cast<double>(std::min(n_ref, grid_n));
  const auto min_overlap =
      std::max<Eigen::Index>(3, static_cast<Eigen::Index>(std::ceil(options.min_overlap_fraction * shorter)));
  // offset = reference_t0 - log_t0 + L*dt: search L around the offset implied by the two clocks' starts.
  const int max_lag = static_cast<int>(std::ceil(options.max_offset_s * frame_rate));

  // r[k] pairs with u[k - L].
  auto correlation_at = [&](int lag, Eigen::Index& overlap) {
    const Eigen::Index k0 = std::max<Eigen::Index>(0, lag);
    const Eigen::Index k1 = std::min<Eigen::Index>(n_ref, grid_n + lag);  // exclusive
    overlap = std::max<Eigen::Index>(0, k1 - k0);
    if (overlap < min_overlap) return std::numeric_limits<double>::quiet_NaN();
    const auto r = reference.middleRows(k0, overlap);
    const auto s = u.middleRows(k0 - lag, overlap);
    const Eigen::RowVectorXd mr = r.colwise().mean(), ms = s.colwise().mean();
    const double cov = ((r.rowwise() - mr).array() * (s.rowwise() - ms).array()).sum();
    const double vr = (r.rowwise() - mr).squaredNorm(), vs = (s.rowwise() - ms).squaredNorm();
    if (!(vr > 0.0) || !(vs > 0.0)) return std::numeric_limits<double>::quiet_NaN();
    return cov / std::sqrt(vr * vs);
  };

  TimeOffsetEstimate best;
  double best_c = -std::numeric_limits<double>::infinity();
  Eigen::Index best_overlap = 0;
  int searched = 0;
  for (int lag = -max_lag; lag <= max_lag; ++lag) {
    Eigen::Index overlap = 0;
    const double c = correlation_at(lag, overlap);
    if (!std::isfinite(c)) continue;
    ++searched;
    if (c > best_c) {
      best_c = c;
      best.lag_frames = lag;
      best_overlap = overlap;
    }
  }
  if (searched == 0)
    throw InvalidArgument(
        "estimate_time_offset: no lag within the search range has enough overlap and variance (reference " +
        std::to_string(n_ref) + " frames, log " + std::to_string(grid_n) + " frames on the grid)");
  double frac = 0.0;
  Eigen::Index dummy = 0;
  const double cm = correlation_at(best.lag_frames - 1, dummy);
  const double cp = correlation_at(best.lag_frames + 1, dummy);
  if (std::isfinite(cm) && std::isfinite(cp)) {
    const double denom = cm - 2.0 * best_c + cp;
    if (denom < 0.0) frac = std::clamp(0.5 * (cm - cp) / denom, -0.5, 0.5);
  }
  best.correlation = best_c;
  best.overlap_frames = static_cast<int>(best_overlap);
  best.lags_searched = searched;
  best.offset_s = reference_t0 - log_t0 + (static_cast<double>(best.lag_frames) + frac) * dt;
  return best;
}

}  // namespace imupose
