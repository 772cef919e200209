// poseview's HTTP side (cpp-httplib): the page's committed assets, /api/pose.json (one snapshot),
// /api/events (Server-Sent Events: a snapshot whenever something changed, at most `max_rate_hz`
// times a second and at least once a second), /api/player (pause / seek a log). Every request passes
// the access policy first; bodies, header sizes and the number of streams are bounded.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <string>

#include "viewer/access_policy.hpp"
#include "viewer/pose_source.hpp"
#include "viewer/view_model.hpp"

namespace httplib {
class Server;
}

namespace imupose::viewer {

struct HttpOptions {
  ListenAddress address{"127.0.0.1", 8080};
  std::string token;        ///< empty: none (loopback only)
  double max_rate_hz = 60;  ///< snapshots per second per stream, 1..60
  int max_streams = 8;      ///< concurrent /api/events streams
  std::size_t max_body_bytes = 1024;
};

class ViewerHttpServer {
 public:
  ViewerHttpServer(HttpOptions options, ViewModel& model, PoseSource& source);
  ~ViewerHttpServer();
  ViewerHttpServer(const ViewerHttpServer&) = delete;
  ViewerHttpServer& operator=(const ViewerHttpServer&) = delete;

  /// Binds the listening socket; returns the port (the chosen one for port 0). Throws DeviceError.
  int bind();
  /// Serves until stop() (from any thread).
  void run();
  void stop();

  /// The snapshot the page and /api/pose.json get now.
  [[nodiscard]] std::string snapshot_now() const;

 private:
  void install_routes();

  HttpOptions options_;
  ViewModel& model_;
  PoseSource& source_;
  AccessPolicy policy_;
  std::unique_ptr<httplib::Server> http_;
  std::atomic<int> streams_{0};
};

}  // namespace imupose::viewer
