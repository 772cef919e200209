// A source slot's reconnect policy on injected times: the backoff doubles from reconnect_min to
// reconnect_max while opening fails, restarts at reconnect_min after a loss, and each outage is
// logged once.
#include "server/source_slot.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <sstream>
#include <string>

#include "imupose/core/error.hpp"

namespace {

using namespace imupose;
using namespace imupose::server;

TimeoutConfig timeouts() {
  TimeoutConfig t;
  t.reconnect_min_us = 100;
  t.reconnect_max_us = 700;
  return t;
}

TEST(ReconnectBackoff, DoublesUpToTheMaximumAndRestartsAfterALoss) {
  ReconnectBackoff b(timeouts());
  EXPECT_EQ(b.after_failure(), 100);
  EXPECT_EQ(b.after_failure(), 200);
  EXPECT_EQ(b.after_failure(), 400);
  EXPECT_EQ(b.after_failure(), 700);
  EXPECT_EQ(b.after_failure(), 700);
  EXPECT_EQ(b.after_loss(), 100);
  EXPECT_EQ(b.after_failure(), 200);
  b.reset();
  EXPECT_EQ(b.after_failure(), 100);
}

/// Fails to open while `fail_opens` > 0; lose() makes an open source lost.
class ScriptedSource final : public sensors::SensorSource {
 public:
  int fail_opens = 0;
  int opens = 0;
  void lose() { state_ = sensors::SourceState::kLost; }

  [[nodiscard]] std::string name() const override { return "scripted"; }
  void open() override {
    ++opens;
    if (fail_opens > 0) {
      --fail_opens;
      throw DeviceError("no device");
    }
    state_ = sensors::SourceState::kOpen;
  }
  void close() noexcept override { state_ = sensors::SourceState::kClosed; }
  [[nodiscard]] sensors::SourceState state() const noexcept override { return state_; }
  [[nodiscard]] int fd() const noexcept override { return -1; }
  void read_available(std::vector<SiteSample>&) noexcept override {}
  [[nodiscard]] sensors::SourceCounters counters() const noexcept override { return {}; }

 private:
  sensors::SourceState state_ = sensors::SourceState::kClosed;
};

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST(SourceSlot, RetriesWithBackoffAndLogsEachOutageOnce) {
  std::ostringstream log_text;
  spdlog::logger log("test", std::make_shared<spdlog::sinks::ostream_sink_st>(log_text));
  auto owned = std::make_unique<ScriptedSource>();
  ScriptedSource& src = *owned;
  src.fail_opens = 3;
  SourceSlot slot(std::move(owned), {2}, timeouts());
  EXPECT_EQ(slot.name(), "scripted");
  EXPECT_EQ(slot.sites(), std::vector<int>{2});

  slot.try_open(1000, log);  // fails: retry after 100
  EXPECT_EQ(slot.next_retry(), 1100);
  slot.keep_connected(1099, log);  // not yet
  EXPECT_EQ(src.opens, 1);
  slot.keep_connected(1100, log);  // fails: retry after 200
  EXPECT_EQ(slot.next_retry(), 1300);
  slot.keep_connected(1300, log);  // fails: retry after 400
  EXPECT_EQ(slot.next_retry(), 1700);
  slot.keep_connected(1700, log);  // opens
  EXPECT_EQ(src.opens, 4);
  EXPECT_EQ(src.state(), sensors::SourceState::kOpen);
  EXPECT_EQ(count(log_text.str(), "sensor_unavailable"), 1u);
  EXPECT_EQ(count(log_text.str(), "sensor_connected sensor=scripted after_outage=1"), 1u);

  src.lose();
  slot.keep_connected(2000, log);  // closed, retried from reconnect_min
  EXPECT_EQ(src.state(), sensors::SourceState::kClosed);
  EXPECT_EQ(slot.next_retry(), 2100);
  slot.keep_connected(2100, log);
  EXPECT_EQ(src.state(), sensors::SourceState::kOpen);
  EXPECT_EQ(count(log_text.str(), "sensor_lost"), 1u);
  EXPECT_EQ(count(log_text.str(), "sensor_connected"), 2u);

  slot.close("shutdown", log);
  slot.close("shutdown", log);  // final counters once
  EXPECT_EQ(count(log_text.str(), "sensor_close sensor=scripted reason=shutdown"), 1u);
}

}  // namespace
