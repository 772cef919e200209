// poseview's HTTP side in-process, on a loopback port the kernel picks: assets only, the token and
// Host rules, bounded bodies and streams, the snapshot endpoint and the coalesced event stream.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <functional>
#include <mutex>
#include <thread>

#include "support/chain_figure.hpp"
#include "support/e2e_util.hpp"
#include "support/viewer_messages.hpp"
#include "viewer/event_pacer.hpp"
#include "viewer/http_server.hpp"
#include "viewer/message_router.hpp"

// After Eigen: httplib pulls in <resolv.h>, whose `_res` macro breaks Eigen headers included later.
#include <httplib.h>

namespace {

using namespace imupose::viewer;
using namespace imupose::viewer::test;
using imupose::e2e::wait_for;

const std::string kToken = "0123456789abcdefXYZ";

class FixedClockSource final : public PoseSource {
 public:
  std::atomic<std::int64_t> now{1'000'000};
  [[nodiscard]] std::int64_t now_us() const override { return now; }
  [[nodiscard]] SourceInfo info() const override { return {}; }
  bool set_paused(bool, std::string& error) override {
    error = "live";
    return false;
  }
  bool seek(double, std::string& error) override {
    error = "live";
    return false;
  }
};

class Served {
 public:
  explicit Served(HttpOptions o = {}) {
    o.address = {"127.0.0.1", 0};
    server_ = std::make_unique<ViewerHttpServer>(o, model, source);
    port = server_->bind();
    thread_ = std::thread([this] { server_->run(); });
  }
  ~Served() {
    server_->stop();
    thread_.join();
  }
  template <typename Msg>
  void send(const std::string& channel, const Msg& m) {
    const std::vector<std::uint8_t> b = encoded(m);
    router.route(channel, b.data(), static_cast<int>(b.size()), source.now);
  }
  httplib::Client client() const { return httplib::Client("127.0.0.1", port); }

  ViewModel model;
  MessageRouter router{model, {}, [](const imupose::skeleton_t& s, std::string&) {
                         return std::make_shared<ChainFigure>(s.num_joints);
                       }};
  FixedClockSource source;
  int port = 0;

 private:
  std::unique_ptr<ViewerHttpServer> server_;
  std::thread thread_;
};

int status_of(const httplib::Result& r) {
  return r ? r->status : -1;
}

/// Reads /api/events and hands each event's snapshot to `on_event` until it returns false.
void read_events(const Served& s, const std::function<bool(const nlohmann::json&)>& on_event) {
  auto c = s.client();
  std::string buffer;
  bool more = true;
  c.Get("/api/events", [&](const char* data, std::size_t n) {
    buffer.append(data, n);
    for (std::size_t end; more && (end = buffer.find("\n\n")) != std::string::npos;) {
      const std::string event = buffer.substr(0, end);
      buffer.erase(0, end + 2);
      if (event.rfind("data: ", 0) == 0) more = on_event(nlohmann::json::parse(event.substr(6)));
    }
    return more;
  });
}

TEST(ViewerHttp, ServesThePageAndOnlyItsAssets) {
  Served s;
  auto c = s.client();
  const auto page = c.Get("/");
  ASSERT_EQ(status_of(page), 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(page->body.find("<script src=\"poseview.js\">"), std::string::npos);
  EXPECT_EQ(status_of(c.Get("/poseview.js")), 200);
  EXPECT_EQ(status_of(c.Get("/poseview.css")), 200);
  for (const char* outside : {"/../CMakeLists.txt", "/%2e%2e/%2e%2e/etc/passwd", "/etc/passwd",
                              "/index.html/", "/web/index.html", "/CMakeLists.txt", "/..", "/api/nothing"}) {
    EXPECT_EQ(status_of(c.Get(outside)), 404) << outside;
  }
}

TEST(ViewerHttp, SnapshotEndpoint) {
  Served s;
  s.send("IMUPOSE_SKELETON", skeleton_message(2));
  s.send("IMUPOSE_POSE", pose_message(5, {0.0, 0.0}));
  const auto r = s.client().Get("/api/pose.json");
  ASSERT_EQ(status_of(r), 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  EXPECT_EQ(r->get_header_value("Cache-Control"), "no-store");
  const nlohmann::json j = nlohmann::json::parse(r->body);
  EXPECT_EQ(j["seq"], 5);
  EXPECT_EQ(j["points"].size(), 3u);
  EXPECT_EQ(j["points"][2]["p"][0], 2.0);
  EXPECT_EQ(j["source"]["kind"], "live");
}

TEST(ViewerHttp, WithoutTokenOnlyLoopbackHostNames) {
  Served s;
  auto c = s.client();
  EXPECT_EQ(status_of(c.Get("/api/pose.json", {{"Host", "localhost"}})), 200);
  EXPECT_EQ(status_of(c.Get("/api/pose.json", {{"Host", "attacker.example:8080"}})), 403);
}

TEST(ViewerHttp, TokenRequiredAndChecked) {
  HttpOptions o;
  o.token = kToken;
  Served s(o);
  auto c = s.client();
  EXPECT_EQ(status_of(c.Get("/api/pose.json")), 401);
  EXPECT_EQ(status_of(c.Get("/")), 401);
  EXPECT_EQ(status_of(c.Get("/poseview.js")), 401);
  EXPECT_EQ(status_of(c.Get("/api/pose.json?token=0123456789abcdefXYz")), 403);
  EXPECT_EQ(status_of(c.Get("/api/pose.json", {{"Authorization", "Bearer wrong-token-wrong-token"}})), 403);
  EXPECT_EQ(status_of(c.Get("/api/pose.json?token=" + kToken)), 200);
  const auto page = c.Get("/?token=" + kToken);
  ASSERT_EQ(status_of(page), 200);
  const std::string cookie = page->get_header_value("Set-Cookie");
  EXPECT_EQ(cookie, "poseview_token=" + kToken + "; Path=/; HttpOnly; SameSite=Strict");
  EXPECT_EQ(status_of(c.Get("/api/pose.json", {{"Cookie", "poseview_token=" + kToken}})), 200);
  EXPECT_EQ(status_of(c.Get("/api/pose.json", {{"Authorization", "Bearer " + kToken}})), 200);
}

TEST(ViewerHttp, PlayerRequestsAreBoundedAndTyped) {
  Served s;
  auto c = s.client();
  EXPECT_EQ(status_of(c.Post("/api/player", "paused=1", "application/x-www-form-urlencoded")), 415);
  EXPECT_EQ(status_of(c.Post("/api/player", "[1]", "application/json")), 400);
  EXPECT_EQ(status_of(c.Post("/api/player", "{\"volume\": 3}", "application/json")), 400);
  EXPECT_EQ(status_of(c.Post("/api/player", "{\"paused\": true}", "application/json")), 409);  // live
  const std::string big = "{\"seek_s\": 1, \"pad\": \"" + std::string(4096, 'x') + "\"}";
  EXPECT_EQ(status_of(c.Post("/api/player", big, "application/json")), 413);
}

TEST(ViewerHttp, EventStreamCoalescesToTheNewestPose) {
  HttpOptions o;
  o.max_rate_hz = 20;
  Served s(o);
  s.send("IMUPOSE_SKELETON", skeleton_message(2));
  std::atomic<int> events{0};
  std::atomic<std::int64_t> last_seq{-2};
  std::atomic<bool> got_last{false};
  std::thread reader([&] {
    read_events(s, [&](const nlohmann::json& j) {
      ++events;
      last_seq = j["seq"].get<std::int64_t>();
      if (last_seq == 299) got_last = true;
      return !got_last;
    });
  });
  ASSERT_TRUE(wait_for([&] { return events > 0; }, 20));
  for (int k = 0; k < 300; ++k) {
    s.send("IMUPOSE_POSE", pose_message(k, {0.0, 0.0}));
    if (k % 30 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const bool arrived = wait_for([&] { return got_last.load(); }, 20);
  reader.join();
  ASSERT_TRUE(arrived);
  EXPECT_EQ(last_seq, 299);
  EXPECT_LT(events, 300);  // one event per display period, not one per pose
}

// What a batch of the live source hands over (ChangeSignal::Batch) makes exactly one event, which shows
// the batch's newest pose: N messages within one display period, one event.
TEST(ViewerHttp, OneBatchOfPosesIsOneEvent) {
  Served s;
  s.send("IMUPOSE_SKELETON", skeleton_message(2));
  s.send("IMUPOSE_POSE", pose_message(0, {0.0, 0.0}));
  std::mutex mutex;
  std::vector<std::int64_t> seqs;
  std::atomic<bool> got_last{false};
  std::thread reader([&] {
    read_events(s, [&](const nlohmann::json& j) {
      const auto seq = j["seq"].get<std::int64_t>();
      std::lock_guard<std::mutex> lock(mutex);
      seqs.push_back(seq);
      if (seq == 50) got_last = true;
      return !got_last;
    });
  });
  ASSERT_TRUE(wait_for(
      [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return !seqs.empty();
      },
      20));
  {
    const ChangeSignal::Batch batch(s.model.changes());
    for (int k = 1; k <= 50; ++k) s.send("IMUPOSE_POSE", pose_message(k, {0.0, 0.0}));
  }
  const bool arrived = wait_for([&] { return got_last.load(); }, 20);
  reader.join();
  ASSERT_TRUE(arrived);
  std::lock_guard<std::mutex> lock(mutex);
  // before the batch only pose 0 (heartbeats may repeat it), then one event for the whole batch
  ASSERT_GE(seqs.size(), 2u);
  EXPECT_EQ(seqs.back(), 50);
  for (std::size_t k = 0; k + 1 < seqs.size(); ++k) EXPECT_EQ(seqs[k], 0) << "event " << k;
}

TEST(EventPacer, OnePeriodApartOnAverageWithAQuarterPeriodOfSlack) {
  using namespace std::chrono_literals;
  EventPacer p(16ms);
  const EventPacer::Clock::time_point t0{std::chrono::hours(1)};
  EXPECT_LE(p.earliest(), t0);  // the first event at once
  p.sent(t0);
  EXPECT_EQ(p.earliest(), t0 + 12ms);
  p.sent(t0 + 13ms);  // early, within the slack: the grid keeps its phase
  EXPECT_EQ(p.earliest(), t0 + 28ms);
  p.sent(t0 + 28ms);
  EXPECT_EQ(p.earliest(), t0 + 44ms);
  p.sent(t0 + 500ms);  // after an idle gap the grid restarts: no saved-up burst
  EXPECT_EQ(p.earliest(), t0 + 512ms);
}

TEST(ViewerHttp, StreamsAreLimited) {
  HttpOptions o;
  o.max_streams = 1;
  Served s(o);
  std::atomic<bool> open{false};
  std::atomic<bool> done{false};
  std::thread first([&] {
    auto c = s.client();
    c.Get("/api/events", [&](const char*, std::size_t) {
      open = true;
      return !done;
    });
  });
  ASSERT_TRUE(wait_for([&] { return open.load(); }, 20));
  EXPECT_EQ(status_of(s.client().Get("/api/events")), 503);
  done = true;
  s.send("IMUPOSE_POSE", pose_message(1, {0.0, 0.0}));  // wakes the stream, whose reader then hangs up
  first.join();
  // its slot is free again
  ASSERT_TRUE(wait_for(
      [&] {
        std::atomic<bool> got{false};
        auto c = s.client();
        c.Get("/api/events", [&](const char*, std::size_t) {
          got = true;
          return false;
        });
        return got.load();
      },
      20));
}

}  // namespace
