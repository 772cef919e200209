// The display clock of one page stream: at most one event per period on average, whatever the rate of
// changes. Events sit on a grid of one period, and an event may go up to a quarter period before its
// grid point: a stream that follows a source's batches (one per display period, handed over with the
// jitter of a busy machine's wake-ups) then sends one event per batch after a single wake-up, instead
// of often finding itself a little early and sleeping once more. The grid restarts after an idle gap,
// so a quiet stream never saves up a burst.
#pragma once

#include <algorithm>
#include <chrono>

namespace imupose::viewer {

class EventPacer {
 public:
  using Clock = std::chrono::steady_clock;

  explicit EventPacer(Clock::duration period) : period_(period), slack_(period / 4) {}

  /// The earliest time the next event may go out (the first: at once).
  [[nodiscard]] Clock::time_point earliest() const { return next_ - slack_; }

  /// Records an event sent at `now`; the next grid point is one period after this one (or after now,
  /// when this event was late).
  void sent(Clock::time_point now) { next_ = std::max(next_, now) + period_; }

  [[nodiscard]] Clock::duration period() const { return period_; }

 private:
  Clock::duration period_;
  Clock::duration slack_;
  Clock::time_point next_{};
};

}  // namespace imupose::viewer
