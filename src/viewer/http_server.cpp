#include "viewer/http_server.hpp"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <chrono>

#include "imupose/core/error.hpp"
#include "viewer/event_pacer.hpp"
#include "viewer/snapshot_json.hpp"
#include "viewer/web_assets.hpp"

namespace imupose::viewer {

namespace {

constexpr std::chrono::milliseconds kHeartbeat{1000};

RequestCredentials credentials_of(const httplib::Request& req) {
  RequestCredentials c;
  if (req.has_param("token")) c.query_token = req.get_param_value("token");
  c.authorization = req.get_header_value("Authorization");
  c.cookie = req.get_header_value("Cookie");
  c.host = req.get_header_value("Host");
  return c;
}

void refuse(httplib::Response& res, int status, const std::string& why) {
  res.status = status;
  res.set_content(why + "\n", "text/plain; charset=utf-8");
}

}  // namespace

ViewerHttpServer::ViewerHttpServer(HttpOptions options, ViewModel& model, PoseSource& source)
    : options_(std::move(options)),
      model_(model),
      source_(source),
      policy_(options_.token, options_.address),
      http_(std::make_unique<httplib::Server>()) {
  // One pool thread per stream it may hold, and a few for everything else.
  const auto threads = static_cast<std::size_t>(options_.max_streams) + 4;
  http_->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  http_->set_payload_max_length(options_.max_body_bytes);
  http_->set_read_timeout(5, 0);
  http_->set_write_timeout(5, 0);
  http_->set_keep_alive_timeout(2);
  install_routes();
}

ViewerHttpServer::~ViewerHttpServer() {
  stop();
}

std::string ViewerHttpServer::snapshot_now() const {
  Snapshot s = model_.snapshot(source_.now_us());
  s.source = source_.info();
  return snapshot_json(s);
}

void ViewerHttpServer::install_routes() {
  http_->set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    switch (policy_.check(credentials_of(req))) {
      case AccessVerdict::kAllowed:
        break;
      case AccessVerdict::kNoCredentials:
        refuse(res, 401, "poseview: this viewer needs its token (?token=...)");
        return httplib::Server::HandlerResponse::Handled;
      case AccessVerdict::kWrongToken:
        refuse(res, 403, "poseview: wrong token");
        return httplib::Server::HandlerResponse::Handled;
      case AccessVerdict::kForeignHost:
        refuse(res, 403, "poseview: Host must be a loopback address or localhost");
        return httplib::Server::HandlerResponse::Handled;
    }
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Content-Security-Policy", "default-src 'self'; frame-ancestors 'none'");
    return httplib::Server::HandlerResponse::Unhandled;
  });

  http_->Get("/api/pose.json", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(snapshot_now(), "application/json");
  });

  http_->Get("/api/events", [this](const httplib::Request&, httplib::Response& res) {
    if (streams_.fetch_add(1) >= options_.max_streams) {
      streams_.fetch_sub(1);
      return refuse(res, 503, "poseview: too many open streams");
    }
    const auto period = std::chrono::duration_cast<EventPacer::Clock::duration>(
        std::chrono::duration<double>(1.0 / options_.max_rate_hz));
    struct StreamState {
      explicit StreamState(EventPacer::Clock::duration p) : pacer(p) {}
      EventPacer pacer;
      bool sent_any = false;
      std::uint64_t sent_version = 0;
      std::string event;  ///< reused: one buffer per stream, one write per event
    };
    auto state = std::make_shared<StreamState>(period);
    res.set_header("X-Accel-Buffering", "no");
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, state](std::size_t, httplib::DataSink& sink) {
          ChangeSignal& changes = model_.changes();
          // Wait for a change first, then for the display period: whatever arrived meanwhile goes out
          // in one event (coalesced: the newest wins), and a stream fed in batches wakes once per event.
          if (state->sent_any) changes.wait_newer(state->sent_version, kHeartbeat);
          const auto earliest = state->pacer.earliest();
          if (EventPacer::Clock::now() < earliest && !changes.sleep_until(earliest)) {
            sink.done();
            return true;
          }
          if (changes.is_shut_down()) {
            sink.done();
            return true;
          }
          state->sent_version = changes.version();
          state->sent_any = true;
          state->pacer.sent(EventPacer::Clock::now());
          state->event.assign("data: ");
          state->event += snapshot_now();
          state->event += "\n\n";
          return sink.write(state->event.data(), state->event.size());
        },
        [this](bool) { streams_.fetch_sub(1); });
  });

  http_->Post("/api/player", [this](const httplib::Request& req, httplib::Response& res) {
    // A JSON body needs a CORS preflight from another origin, which this server never answers.
    if (req.get_header_value("Content-Type").rfind("application/json", 0) != 0)
      return refuse(res, 415, "poseview: /api/player takes application/json");
    const nlohmann::json body = nlohmann::json::parse(req.body, nullptr, false);
    if (!body.is_object()) return refuse(res, 400, "poseview: body must be a JSON object");
    std::string error;
    bool ok = true;
    if (body.contains("paused") && body.at("paused").is_boolean())
      ok = source_.set_paused(body.at("paused").get<bool>(), error);
    else if (body.contains("seek_s") && body.at("seek_s").is_number())
      ok = source_.seek(body.at("seek_s").get<double>(), error);
    else
      return refuse(res, 400, "poseview: expected {\"paused\": true|false} or {\"seek_s\": seconds}");
    if (!ok) return refuse(res, 409, "poseview: " + error);
    res.set_content(snapshot_now(), "application/json");
  });

  // Exactly the committed assets: a path is looked up, never mapped onto the file system.
  http_->Get(R"(/([A-Za-z0-9_.\-]*))", [this](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.matches[1].str().empty() ? "index.html" : req.matches[1].str();
    const EmbeddedFile* f = find_web_asset(name);
    if (f == nullptr) return refuse(res, 404, "poseview: no such page asset");
    if (policy_.has_token() && req.has_param("token")) res.set_header("Set-Cookie", policy_.token_cookie());
    res.set_content(f->body.data(), f->body.size(), std::string(f->content_type));
  });
}

int ViewerHttpServer::bind() {
  const std::string& host = options_.address.host;
  const int port = options_.address.port;
  int bound = port;
  if (port == 0) {
    bound = http_->bind_to_any_port(host);
  } else if (!http_->bind_to_port(host, port)) {
    bound = -1;
  }
  if (bound < 0)
    throw DeviceError("poseview: cannot listen on " + host + ":" + std::to_string(port) +
                      " (address in use or not local)");
  return bound;
}

void ViewerHttpServer::run() {
  http_->listen_after_bind();
}

void ViewerHttpServer::stop() {
  model_.changes().shut_down();
  if (http_) http_->stop();
}

}  // namespace imupose::viewer
