#include "server/frame_assembler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "imupose/core/error.hpp"

namespace imupose::server {

FrameAssembler::FrameAssembler(const Settings& s) : settings_(s) {
  if (s.sites <= 0 || s.sites > 31)
    throw InvalidArgument("FrameAssembler: sites must be 1..31, got " + std::to_string(s.sites));
  if (s.degraded_us <= 0 || s.hold_us < s.degraded_us)
    throw InvalidArgument("FrameAssembler: need 0 < degraded_us <= hold_us");
  ypr_ = Eigen::Matrix3Xd::Zero(3, s.sites);
  utime_.assign(static_cast<std::size_t>(s.sites), 0);
  arrival_.assign(static_cast<std::size_t>(s.sites), 0);
  fresh_.assign(static_cast<std::size_t>(s.sites), 0);
}

void FrameAssembler::add(const SiteSample& s, std::int64_t arrival_us) noexcept {
  if (s.site < 0 || s.site >= settings_.sites) return;
  const auto i = static_cast<std::size_t>(s.site);
  if (utime_[i] != 0 && s.utime < utime_[i]) return;  // out of order: keep the newer one
  if (!s.ypr.allFinite()) return;
  ypr_.col(s.site) = s.ypr;
  utime_[i] = s.utime;
  arrival_[i] = arrival_us;
  fresh_[i] = 1;
}

AssembledFrame FrameAssembler::make_frame() const {
  AssembledFrame f;
  f.ypr = Eigen::Matrix3Xd::Zero(3, settings_.sites);
  f.sample_utime.assign(static_cast<std::size_t>(settings_.sites), 0);
  f.age_us.assign(static_cast<std::size_t>(settings_.sites), -1);
  return f;
}

bool FrameAssembler::assemble(std::int64_t frame_time, AssembledFrame& out) noexcept {
  out.frame_time = frame_time;
  out.newest_utime = 0;
  out.newest_arrival = 0;
  out.degraded_mask = out.missing_mask = out.held_mask = 0;
  for (int s = 0; s < settings_.sites; ++s) {
    const auto i = static_cast<std::size_t>(s);
    const std::uint32_t bit = 1u << s;
    out.sample_utime[i] = utime_[i];
    out.ypr.col(s) = ypr_.col(s);
    if (utime_[i] == 0) {
      out.age_us[i] = -1;
      out.degraded_mask |= bit;
      out.missing_mask |= bit;
      continue;
    }
    // A sample stamped slightly after the frame time (another clock) has age 0, not negative.
    const std::int64_t age = std::max<std::int64_t>(0, frame_time - utime_[i]);
    out.age_us[i] =
        static_cast<std::int32_t>(std::min<std::int64_t>(age, std::numeric_limits<std::int32_t>::max()));
    if (age > settings_.degraded_us) out.degraded_mask |= bit;
    if (age > settings_.hold_us) out.missing_mask |= bit;
    if (fresh_[i] == 0) out.held_mask |= bit;
    fresh_[i] = 0;
    if (utime_[i] > out.newest_utime) out.newest_utime = utime_[i];
    if (arrival_[i] > out.newest_arrival) out.newest_arrival = arrival_[i];
  }
  return out.usable();
}

void FrameAssembler::clear() noexcept {
  ypr_.setZero();
  std::fill(utime_.begin(), utime_.end(), 0);
  std::fill(arrival_.begin(), arrival_.end(), 0);
  std::fill(fresh_.begin(), fresh_.end(), 0);
}

std::int64_t FrameAssembler::sample_utime(int site) const noexcept {
  if (site < 0 || site >= settings_.sites) return 0;
  return utime_[static_cast<std::size_t>(site)];
}

std::int64_t FrameAssembler::arrival_us(int site) const noexcept {
  if (site < 0 || site >= settings_.sites) return 0;
  return arrival_[static_cast<std::size_t>(site)];
}

RateTimer::RateTimer(double rate_hz, std::int64_t t0) noexcept
    : period_us_(std::max<std::int64_t>(1, std::llround(1e6 / rate_hz))), next_(t0 + period_us_) {}

bool RateTimer::due(std::int64_t now) noexcept {
  if (now < next_) return false;
  const std::int64_t behind = (now - next_) / period_us_;
  skipped_ += static_cast<std::uint64_t>(behind);
  next_ += (behind + 1) * period_us_;
  return true;
}

std::int64_t RateTimer::until_next(std::int64_t now) const noexcept {
  return std::max<std::int64_t>(0, next_ - now);
}

}  // namespace imupose::server
