#include "server/source_slot.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "imupose/core/error.hpp"
#include "server/log_text.hpp"

namespace imupose::server {

SourceSlot::SourceSlot(std::unique_ptr<sensors::SensorSource> source, std::vector<int> sites,
                       const TimeoutConfig& timeouts)
    : source_(std::move(source)), name_(source_->name()), sites_(std::move(sites)), backoff_(timeouts) {}

void SourceSlot::try_open(std::int64_t now, spdlog::logger& log) {
  try {
    source_->open();
    if (ever_open_ || failing_logged_) {
      log.info("sensor_connected sensor={} after_outage=1", name_);
    } else {
      log.info("sensor_open sensor={}", name_);
    }
    ever_open_ = true;
    failing_logged_ = false;
    reconnecting_ = false;
    backoff_.reset();
  } catch (const Error& e) {
    if (!failing_logged_) {
      log.warn("sensor_unavailable sensor={} reason=\"{}\" retry=backoff", name_, one_line(e.what()));
      failing_logged_ = true;
    }
    reconnecting_ = true;
    next_retry_ = now + backoff_.after_failure();
  }
}

void SourceSlot::keep_connected(std::int64_t now, spdlog::logger& log) {
  const sensors::SourceState state = source_->state();
  if (state == sensors::SourceState::kLost) {
    const std::int64_t delay_us = backoff_.after_loss();
    if (!failing_logged_) {
      log.warn("sensor_lost sensor={} read_errors={} retry_in_ms={}", name_, source_->counters().read_errors,
               delay_us / 1000);
      failing_logged_ = true;
    }
    source_->close();
    reconnecting_ = true;
    next_retry_ = now + delay_us;
  } else if (state == sensors::SourceState::kClosed && now >= next_retry_) {
    try_open(now, log);
  }
}

void SourceSlot::close(const char* why, spdlog::logger& log) {
  if (source_->state() == sensors::SourceState::kClosed && closed_logged_) return;
  closed_logged_ = true;
  const sensors::SourceCounters c = source_->counters();
  log.info(
      "sensor_close sensor={} reason={} bytes={} packets={} corrupt={} skipped_bytes={} read_errors={} "
      "reconnects={}",
      name_, why, c.bytes, c.packets, c.corrupt_packets, c.skipped_bytes, c.read_errors, c.reconnects);
  source_->close();
  reconnecting_ = false;
}

std::int8_t SourceSlot::status_state() const noexcept {
  if (source_->finished()) return 0;
  if (source_->state() == sensors::SourceState::kOpen) return 1;
  return reconnecting_ || source_->state() == sensors::SourceState::kLost ? 2 : 0;
}

bool SourceSlot::note_finished(spdlog::logger& log) {
  if (!source_->finished()) return false;
  if (!finished_logged_) {
    log.info("replay_finished sensor={} packets={}", name_, source_->counters().packets);
    finished_logged_ = true;
  }
  return true;
}

double SourceSlot::packet_rate_hz(double dt_s) noexcept {
  const std::uint64_t packets = source_->counters().packets;
  const double rate = static_cast<double>(packets - std::min(packets, packets_at_rate_)) / dt_s;
  packets_at_rate_ = packets;
  return rate;
}

}  // namespace imupose::server
