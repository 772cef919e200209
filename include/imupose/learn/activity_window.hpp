// The activity window of the paper's Eq. 7: a histogram of the SVM's frame classes over the last w
// frames, whose normalised counts lambda_n / w weight the activity GPs (y = sum_n lambda_n/w * y_n).
//
// Window length: in frames (default w = 15, as in the paper) or in seconds (timestamps in µs): 15 frames
// are 83 ms at 180 Hz but 250 ms at 60 Hz, so a model used with sensors of different rates should fix
// the window in time. A frame at time t is inside the window of the newest frame t_now when
// t > t_now - seconds (a half-open interval; the newest frame is always inside).
//
// Start of a stream (fewer than w frames seen, or fewer frames than the time span would hold): the
// weights are normalised over the frames seen, lambda_n / (frames in window), so they always sum to 1
// and the first frame's class gets weight 1. This is the natural causal choice (no invented history);
// it makes the window react fully at the start and reach the paper's lambda_n / w once w frames arrived.
//
// Optional probability-weighted accumulation (off by default): each frame contributes its class
// probability vector (Platt, SvmModel::probabilities) instead of a one-hot vote; weights are the window
// mean of these vectors. Updates are O(1) in the window length (O(N) for probability vectors), and
// allocation-free after construction.
//
// WindowSettings is what the model file stores (section kind 4, models/README.md; its codec is
// model/detail/model_file_sections.hpp); it also selects the frame-wise and HMM alternatives
// (hmm_filter.hpp) that the Estimator implements.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "imupose/core/error.hpp"

namespace imupose {

/// How the Estimator turns per-frame classifications into activity weights.
enum class WindowMode : std::uint8_t {
  kFrame = 0,      ///< the current frame's class alone (weight 1), or its probabilities
  kHistogram = 1,  ///< the paper's Eq. 7 window (ActivityWindow)
  kHmm = 2,        ///< causal HMM forward filter (HmmFilter)
};

inline const char* to_string(WindowMode m) noexcept {
  switch (m) {
    case WindowMode::kFrame:
      return "frame";
    case WindowMode::kHistogram:
      return "histogram";
    case WindowMode::kHmm:
      return "hmm";
  }
  return "?";
}

/// Parses "frame" / "histogram" / "hmm"; throws InvalidArgument otherwise.
inline WindowMode parse_window_mode(const std::string& s) {
  if (s == "frame") return WindowMode::kFrame;
  if (s == "histogram") return WindowMode::kHistogram;
  if (s == "hmm") return WindowMode::kHmm;
  throw InvalidArgument("window mode '" + s + "': expected frame, histogram or hmm");
}

struct WindowSettings {
  WindowMode mode = WindowMode::kHistogram;
  int frames = 15;                    ///< histogram length w in frames (used when seconds == 0)
  double seconds = 0.0;               ///< > 0: histogram covers this time span instead of a frame count
  double max_rate_hz = 1000.0;        ///< bounds the ring buffer of a time window (seconds * rate)
  bool probability_weighted = false;  ///< accumulate Platt probabilities instead of votes
  double hmm_stay = 0.98;             ///< HMM: P(same activity at the next frame)
  double hmm_emission_floor = 1e-3;   ///< HMM: emission probabilities are floored (overconfident SVMs)
  double hmm_hard_confidence = 0.9;   ///< HMM without Platt: emission of the SVM class, rest shared
  /// Weights below this are set to 0 (and the rest renormalised) so the Estimator skips those GPs;
  /// 1/w of a 15-frame histogram is 0.067, so the default only prunes HMM/probability tails.
  double prune_below = 0.01;

  /// Throws InvalidArgument naming the bad field.
  void validate() const {
    if (mode != WindowMode::kFrame && mode != WindowMode::kHistogram && mode != WindowMode::kHmm)
      throw InvalidArgument("WindowSettings: unknown mode " + std::to_string(static_cast<int>(mode)));
    if (frames < 1 || frames > 1000000)
      throw InvalidArgument("WindowSettings: frames = " + std::to_string(frames) + ", expected 1..1000000");
    if (!(std::isfinite(seconds) && seconds >= 0 && seconds <= 3600))
      throw InvalidArgument("WindowSettings: seconds must be in [0, 3600]");
    if (!(std::isfinite(max_rate_hz) && max_rate_hz > 0 && seconds * max_rate_hz <= 1e6))
      throw InvalidArgument("WindowSettings: max_rate_hz must be > 0 with seconds * max_rate_hz <= 1e6");
    if (!(hmm_stay > 0 && hmm_stay < 1)) throw InvalidArgument("WindowSettings: hmm_stay must be in (0, 1)");
    if (!(hmm_emission_floor > 0 && hmm_emission_floor < 1))
      throw InvalidArgument("WindowSettings: hmm_emission_floor must be in (0, 1)");
    if (!(hmm_hard_confidence > 0 && hmm_hard_confidence < 1))
      throw InvalidArgument("WindowSettings: hmm_hard_confidence must be in (0, 1)");
    if (!(prune_below >= 0 && prune_below < 1))
      throw InvalidArgument("WindowSettings: prune_below must be in [0, 1)");
  }

  /// Ring-buffer entries the histogram needs.
  [[nodiscard]] std::size_t capacity() const noexcept {
    return seconds > 0 ? static_cast<std::size_t>(std::ceil(seconds * max_rate_hz)) + 1
                       : static_cast<std::size_t>(frames);
  }
};

/// Histogram of frame classes over a sliding window (frames or seconds).
class ActivityWindow {
 public:
  /// `num_classes` >= 1; settings validated (InvalidArgument). Allocates everything here.
  ActivityWindow(Eigen::Index num_classes, const WindowSettings& settings)
      : n_(num_classes), settings_(settings) {
    if (num_classes < 1) throw InvalidArgument("ActivityWindow: needs >= 1 class");
    settings_.validate();
    capacity_ = settings_.capacity();
    cls_.assign(capacity_, 0);
    time_.assign(capacity_, 0);
    if (settings_.probability_weighted) prob_.resize(n_, static_cast<Eigen::Index>(capacity_));
    sum_ = Eigen::VectorXd::Zero(n_);
    weights_ = Eigen::VectorXd::Zero(n_);
  }

  /// Adds one frame voting for `cls` (in [0, N); out-of-range votes are ignored and counted) at time
  /// `utime_us` (used only by a time window; timestamps going backwards are treated as no time passing).
  void update(Eigen::Index cls, std::int64_t utime_us = 0) noexcept {
    if (cls < 0 || cls >= n_) {
      ++rejected_;
      return;
    }
    const std::size_t slot = push(utime_us);
    cls_[slot] = cls;
    if (settings_.probability_weighted) {
      prob_.col(static_cast<Eigen::Index>(slot)).setZero();
      prob_(cls, static_cast<Eigen::Index>(slot)) = 1.0;
    }
    sum_(cls) += 1.0;
    finish(cls);
  }

  /// Adds one frame with class probabilities `p` (size N, summing to 1). Without probability-weighted
  /// accumulation this votes for argmax p.
  void update_probabilities(const Eigen::Ref<const Eigen::VectorXd>& p, std::int64_t utime_us = 0) noexcept {
    Eigen::Index best = 0;
    for (Eigen::Index k = 1; k < n_; ++k)
      if (p(k) > p(best)) best = k;
    if (!settings_.probability_weighted) {
      update(best, utime_us);
      return;
    }
    const std::size_t slot = push(utime_us);
    cls_[slot] = best;
    prob_.col(static_cast<Eigen::Index>(slot)) = p;
    sum_ += p;
    finish(best);
  }

  /// lambda_n / (frames in window), n = 0..N-1; zeros before the first frame.
  [[nodiscard]] const Eigen::VectorXd& weights() const noexcept { return weights_; }
  /// Class with the largest weight; a tie is resolved for the newest frame's class if it is among the
  /// tied, else for the lowest index. -1 before the first frame.
  [[nodiscard]] Eigen::Index argmax() const noexcept { return argmax_; }
  [[nodiscard]] std::size_t frames_in_window() const noexcept { return size_; }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  /// Time-window frames dropped early because the ring (seconds * max_rate_hz) was full.
  [[nodiscard]] std::uint64_t overflowed() const noexcept { return overflowed_; }
  [[nodiscard]] std::uint64_t rejected() const noexcept { return rejected_; }
  [[nodiscard]] const WindowSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] Eigen::Index num_classes() const noexcept { return n_; }

  void reset() noexcept {
    head_ = size_ = 0;
    sum_.setZero();
    weights_.setZero();
    argmax_ = -1;
    have_time_ = false;
    since_resum_ = 0;
  }

 private:
  // Appends a slot for the newest frame, expiring what leaves the window; returns the slot.
  std::size_t push(std::int64_t utime_us) noexcept {
    if (settings_.seconds > 0) {
      if (!have_time_ || utime_us > now_) now_ = utime_us;
      have_time_ = true;
      const double span_us = settings_.seconds * 1e6;
      while (size_ > 0 && static_cast<double>(now_ - time_[head_]) >= span_us) pop();
      if (size_ == capacity_) {
        pop();
        ++overflowed_;
      }
    } else if (size_ == capacity_) {
      pop();
    }
    const std::size_t slot = (head_ + size_) % capacity_;
    time_[slot] = settings_.seconds > 0 ? now_ : utime_us;  // a late timestamp counts as "now"
    ++size_;
    return slot;
  }

  void pop() noexcept {
    if (settings_.probability_weighted)
      sum_ -= prob_.col(static_cast<Eigen::Index>(head_));
    else
      sum_(cls_[head_]) -= 1.0;
    head_ = (head_ + 1) % capacity_;
    --size_;
  }

  void finish(Eigen::Index newest) noexcept {
    // Incremental sums of probabilities drift by rounding; re-add them exactly every capacity frames
    // (amortised O(N) per frame). Vote counts are small integers in double: exact, never drift.
    if (settings_.probability_weighted && ++since_resum_ >= capacity_) {
      since_resum_ = 0;
      sum_.setZero();
      for (std::size_t i = 0; i < size_; ++i)
        sum_ += prob_.col(static_cast<Eigen::Index>((head_ + i) % capacity_));
    }
    weights_ = sum_ / static_cast<double>(size_);
    Eigen::Index best = newest;
    for (Eigen::Index k = 0; k < n_; ++k)
      if (weights_(k) > weights_(best)) best = k;
    argmax_ = best;
  }

  Eigen::Index n_;
  WindowSettings settings_;
  std::size_t capacity_ = 0;
  std::vector<Eigen::Index> cls_;
  std::vector<std::int64_t> time_;
  Eigen::MatrixXd prob_;  // N x capacity, probability-weighted mode only
  Eigen::VectorXd sum_;
  Eigen::VectorXd weights_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  std::size_t since_resum_ = 0;
  std::int64_t now_ = 0;
  bool have_time_ = false;
  Eigen::Index argmax_ = -1;
  std::uint64_t overflowed_ = 0;
  std::uint64_t rejected_ = 0;
};

}  // namespace imupose
