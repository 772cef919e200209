// Motion clean-up: drop synthetic reference-pose / degenerate leading frames, select a frame range,
// resample to another frame rate.
//
// Leading non-motion frames. Exporters often put a rest/reference pose or an all-zero frame before
// the captured motion (the CMU cgspeed BVH files have a reference pose in frame 0 and some an all-zero
// frame 1). Such frames are recognised generally, not by file name: a captured frame practically never
// holds an exact 0 in a channel that moves during the take, whereas a synthetic pose is mostly exact
// zeros with a few round values. So a leading frame is dropped while at least `zero_fraction` of the
// "active" channels (those non-zero in some later frame) are exactly zero in it. This covers the
// all-zero degenerate frame (fraction 1) and a reference pose (CMU frame 0: 89 of 96 values zero).
//
// Resampling: joint rotations are interpolated on the sphere (slerp of the joint's local rotation
// built from its three rotation channels, then decomposed back into the same channel order, choosing
// the Euler solution closest to the linear interpolation of the neighbours, so no +-360 jumps appear);
// positions and joints with fewer/repeated rotation axes are interpolated linearly.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "imupose/motion/bvh.hpp"

namespace imupose {

struct LeadingFrameOptions {
  /// A leading frame is non-motion when at least this fraction of the active channels is exactly 0.
  double zero_fraction = 0.5;
  /// Never drop more than this many leading frames (and never the last frame).
  int max_frames = 10;
};

/// Fraction of the channels that are active in frames f+1.. (not all exactly zero there) and exactly
/// zero in frame f. 0 when no channel is active after f.
inline double zero_fraction_of_active_channels(const Motion& m, int f) {
  if (f < 0 || f >= m.num_frames())
    throw InvalidArgument("zero_fraction_of_active_channels: frame out of range");
  int active = 0;
  int zero = 0;
  for (Eigen::Index c = 0; c < m.frames.cols(); ++c) {
    bool is_active = false;
    for (Eigen::Index r = f + 1; r < m.frames.rows() && !is_active; ++r) is_active = m.frames(r, c) != 0.0;
    if (!is_active) continue;
    ++active;
    if (m.frames(f, c) == 0.0) ++zero;
  }
  return active == 0 ? 0.0 : static_cast<double>(zero) / active;
}

/// Number of leading frames that are synthetic reference poses or degenerate (see file comment).
inline int count_leading_non_motion_frames(const Motion& m, const LeadingFrameOptions& options = {}) {
  int n = 0;
  while (n < options.max_frames && n + 1 < m.num_frames() &&
         zero_fraction_of_active_channels(m, n) >= options.zero_fraction) {
    ++n;
  }
  return n;
}

/// Frames [first, first + count) of a motion (count < 0: to the end).
inline Motion select_frames(const Motion& m, int first, int count = -1) {
  if (count < 0) count = m.num_frames() - first;
  if (first < 0 || count < 0 || first + count > m.num_frames()) {
    throw InvalidArgument("select_frames(" + m.source + "): range [" + std::to_string(first) + ", " +
                          std::to_string(first + count) + ") outside the " + std::to_string(m.num_frames()) +
                          " frames");
  }
  Motion out;
  out.skeleton = m.skeleton;
  out.frames = m.frames.middleRows(first, count);
  out.frame_time = m.frame_time;
  out.length_scale = m.length_scale;
  out.source = m.source;
  return out;
}

/// Drops the leading non-motion frames; returns how many were dropped through `dropped` if given.
inline Motion drop_leading_non_motion_frames(const Motion& m, const LeadingFrameOptions& options = {},
                                             int* dropped = nullptr) {
  const int n = count_leading_non_motion_frames(m, options);
  if (dropped) *dropped = n;
  return select_frames(m, n);
}

namespace detail {
/// Rotation-channel columns of a joint, and whether they form a Tait-Bryan/proper Euler triple.
struct JointRotationColumns {
  std::vector<int> columns;
  EulerOrder order;
  bool slerp = false;
};

inline std::vector<JointRotationColumns> rotation_columns(const Skeleton& s) {
  std::vector<JointRotationColumns> out;
  for (const Joint& j : s.joints()) {
    JointRotationColumns r;
    for (int c = 0; c < j.num_channels(); ++c) {
      const ChannelType t = j.channels[static_cast<std::size_t>(c)];
      if (is_rotation(t)) r.columns.push_back(j.first_channel + c);
    }
    if (r.columns.size() == 3) {
      std::array<int, 3> axes{};
      int k = 0;
      for (int c = 0; c < j.num_channels(); ++c) {
        const ChannelType t = j.channels[static_cast<std::size_t>(c)];
        if (is_rotation(t)) axes[static_cast<std::size_t>(k++)] = channel_axis(t);
      }
      r.order = EulerOrder{axes};
      r.slerp = r.order.valid();
    }
    out.push_back(std::move(r));
  }
  return out;
}
}  // namespace detail

/// Resamples a motion to `rate_hz` frames per second over its duration (the output frame k is at
/// time k / rate_hz, for every such time within [0, (n-1) * frame_time]).
inline Motion resample(const Motion& m, double rate_hz) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    throw InvalidArgument("resample(" + m.source + "): rate must be > 0 Hz, got " + std::to_string(rate_hz));
  }
  if (m.num_frames() == 0 || !(m.frame_time > 0.0)) {
    throw InvalidArgument("resample(" + m.source + "): needs at least one frame and a positive frame time");
  }
  const double dt_out = 1.0 / rate_hz;
  const double span = (m.num_frames() - 1) * m.frame_time;
  // BVH frame times are rounded (0.0333333 for 1/30 s): tolerate 1e-4 of an output frame so that
  // 18 frames of 1/30 s give 36 intervals of 1/60 s, not 35; the last sample is clamped to the end.
  const auto n_out = static_cast<Eigen::Index>(std::floor(span / dt_out + 1e-4)) + 1;
  const auto cols = m.frames.cols();
  Motion out;
  out.skeleton = m.skeleton;
  out.frame_time = dt_out;
  out.length_scale = m.length_scale;
  out.source = m.source;
  out.frames.resize(n_out, cols);
  const std::vector<detail::JointRotationColumns> rot = detail::rotation_columns(m.skeleton);
  std::vector<char> slerped(static_cast<std::size_t>(cols), 0);
  for (const auto& r : rot) {
    if (r.slerp) {
      for (int c : r.columns) slerped[static_cast<std::size_t>(c)] = 1;
    }
  }
  for (Eigen::Index k = 0; k < n_out; ++k) {
    const double s = (static_cast<double>(k) * dt_out) / m.frame_time;
    auto i0 = static_cast<Eigen::Index>(std::floor(s));
    i0 = std::clamp<Eigen::Index>(i0, 0, m.num_frames() - 1);
    const Eigen::Index i1 = std::min<Eigen::Index>(i0 + 1, m.num_frames() - 1);
    const double w = std::clamp(s - static_cast<double>(i0), 0.0, 1.0);
    for (Eigen::Index c = 0; c < cols; ++c) {
      if (!slerped[static_cast<std::size_t>(c)])
        out.frames(k, c) = (1.0 - w) * m.frames(i0, c) + w * m.frames(i1, c);
    }
    for (const auto& r : rot) {
      if (!r.slerp) continue;
      Eigen::Vector3d a0;
      Eigen::Vector3d a1;
      for (int n = 0; n < 3; ++n) {
        a0[n] = m.frames(i0, r.columns[static_cast<std::size_t>(n)]);
        a1[n] = unwrap_near(m.frames(i1, r.columns[static_cast<std::size_t>(n)]), a0[n]);
      }
      if (w == 0.0) {
        for (int n = 0; n < 3; ++n) out.frames(k, r.columns[static_cast<std::size_t>(n)]) = a0[n];
        continue;
      }
      const Eigen::Quaterniond q =
          euler_to_quaternion(a0, r.order).slerp(w, euler_to_quaternion(a1, r.order));
      // The Euler triple nearest the linear blend keeps the channel trajectories continuous.
      const Eigen::Vector3d near = (1.0 - w) * a0 + w * a1;
      const Eigen::Vector3d a = euler_closest_to(q, r.order, near);
      for (int n = 0; n < 3; ++n) out.frames(k, r.columns[static_cast<std::size_t>(n)]) = a[n];
    }
  }
  return out;
}

}  // namespace imupose
