#include "viewer/cli.hpp"

#include <signal.h>

#include <CLI/CLI.hpp>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include "imupose/core/error.hpp"
#include "viewer/http_server.hpp"
#include "viewer/lcm_follower.hpp"
#include "viewer/log_player.hpp"

namespace imupose::viewer {

namespace {

std::string read_token_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidArgument("--token-file " + path + ": cannot read");
  std::string line;
  std::getline(in, line);
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  return line;
}

}  // namespace

int poseview_main(int argc, char** argv, const FigureFactory& figures) {
  CLI::App app{
      "poseview: a live browser view of poseserver's poses (3D stick figure, uncertainty, activity, sensor "
      "sites, latency), from LCM or from an lcm-logger recording. Serves one page over HTTP; see "
      "docs/poseview.md."};
  std::string listen = "127.0.0.1:8080";
  std::string token;
  std::string token_file;
  std::string lcm_url;
  std::string log_path;
  double speed = 1.0;
  bool loop = false;
  bool paused = false;
  double rate_hz = 60;
  int max_streams = 8;
  double stalled_ms = 500;
  ViewerChannels ch;
  app.add_option(
         "--listen", listen,
         "ADDR:PORT to serve on; a non-loopback address (e.g. 0.0.0.0:8080 for the wearable's network) "
         "requires --token or --token-file")
      ->capture_default_str();
  app.add_option("--token", token,
                 "access token (16..256 of A-Z a-z 0-9 . _ ~ + / = -); visible in ps: prefer --token-file");
  app.add_option("--token-file", token_file, "read the access token from the first line of this file");
  app.set_version_flag("--version", std::string("poseview ") + IMUPOSE_VERSION);
  app.add_option("--lcm-url", lcm_url,
                 "LCM provider URL to subscribe on (default: LCM_DEFAULT_URL or LCM's default)");
  app.add_option("--lcm-log", log_path,
                 "play this lcm-logger file instead of subscribing (no network needed)");
  app.add_option("--speed", speed, "log playback speed, > 0 (1 = as recorded)")->capture_default_str();
  app.add_flag("--loop", loop, "log: start again at the end (default: pause on the last frame)");
  app.add_flag("--paused", paused, "log: start paused on the first pose");
  app.add_option("--rate", rate_hz, "page updates per second at most, 1..60")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 60.0));
  app.add_option("--max-streams", max_streams, "concurrent page streams, 1..64")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--stalled-ms", stalled_ms,
                 "no pose for this long = the stream stopped (with no status either, every site is shown "
                 "missing), 50..60000")
      ->capture_default_str()
      ->check(CLI::Range(50.0, 60000.0));
  app.add_option("--pose-channel", ch.pose, "imupose.pose_t channel")->capture_default_str();
  app.add_option("--sensor-channel", ch.sensors, "imupose.sensor_frame_t channel")->capture_default_str();
  app.add_option("--status-channel", ch.status, "imupose.status_t channel")->capture_default_str();
  app.add_option("--skeleton-channel", ch.skeleton, "skeleton channel")->capture_default_str();
  app.get_option("--token")->excludes(app.get_option("--token-file"));
  app.get_option("--lcm-url")->excludes(app.get_option("--lcm-log"));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  HttpOptions http;
  http.max_rate_hz = rate_hz;
  http.max_streams = max_streams;
  try {
    http.address = parse_listen_address(listen);
    if (!token_file.empty()) token = read_token_file(token_file);
    if (!token.empty()) {
      if (const std::string why = token_problem(token); !why.empty())
        throw InvalidArgument("--token: " + why);
    } else if (!is_loopback(http.address.host)) {
      throw InvalidArgument(
          "--listen " + listen +
          " is not a loopback address: anyone on that network could watch; give --token-file");
    }
    http.token = token;
    if (!(speed > 0)) throw InvalidArgument("--speed must be > 0");
  } catch (const InvalidArgument& e) {
    std::cerr << "poseview: " << e.what() << "\n";
    return 2;
  }

  // The stop signals are taken by a thread of ours, so no other thread (LCM, HTTP pool) sees them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  sigset_t previous;
  pthread_sigmask(SIG_BLOCK, &stop_signals, &previous);
  struct RestoreMask {
    sigset_t mask;
    ~RestoreMask() { pthread_sigmask(SIG_SETMASK, &mask, nullptr); }
  } restore{previous};

  try {
    ViewModel model(static_cast<std::int64_t>(stalled_ms * 1000));
    MessageRouter router(model, ch, figures);
    std::unique_ptr<PoseSource> source;
    if (!log_path.empty()) {
      LogPlayerOptions o;
      o.speed = speed;
      o.loop = loop;
      o.start_paused = paused;
      source = std::make_unique<LogPlayer>(log_path, model, router, o);
    } else {
      source = std::make_unique<LcmFollower>(lcm_url, router, model.changes());
    }
    ViewerHttpServer server(http, model, *source);
    const int port = server.bind();
    const std::string& host = http.address.host;
    const std::string url = "http://" + (host.find(':') != std::string::npos ? "[" + host + "]" : host) +
                            ":" + std::to_string(port) + "/" + (http.token.empty() ? "" : "?token=...");
    const std::string from = log_path.empty()
                                 ? "LCM " + (lcm_url.empty() ? std::string("default URL") : lcm_url)
                                 : "log " + log_path;
    std::fprintf(stderr, "poseview: serving %s (%s)\n", url.c_str(), from.c_str());
    // Waits for a stop signal in short slices, so it also ends when the server stops on its own.
    std::atomic<bool> served{false};
    std::thread waiter([&] {
      const timespec slice{0, 200'000'000};
      while (!served) {
        if (sigtimedwait(&stop_signals, nullptr, &slice) > 0) {
          server.stop();
          return;
        }
      }
    });
    server.run();
    served = true;
    waiter.join();
    return 0;
  } catch (const FormatError& e) {
    std::cerr << "poseview: " << e.what() << "\n";
    return 2;
  } catch (const InvalidArgument& e) {
    std::cerr << "poseview: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "poseview: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace imupose::viewer
