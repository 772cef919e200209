// posesub: prints live imupose poses (and optionally the sensor frames and status) from LCM.
//
// Text mode (default) is for people; --csv prints one line per message with full double precision
// (%.17g, exact round trip), which the end-to-end tests parse:
//   pose,<seq>,<utime>,<status>,<degraded_sites>,<frame_class>,<window_class>,<latency_us>,<variance0>,<n>,<angle_0..n-1>
//   frame,<seq>,<utime>,<degraded_sites>,<n_sites>,<yaw,pitch,roll per site>,<age_us per site>
//   status,<utime>,<frames_published>,<frames_degraded>,<calibrating>,<n>,<name,state,packets,corrupt,skipped,read_errors,reconnects
//   per sensor>
#include <poll.h>
#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include "imupose/pose_t.hpp"
#include "imupose/sensor_frame_t.hpp"
#include "imupose/skeleton_t.hpp"
#include "imupose/status_t.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <string>
#include <vector>

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

struct Printer {
  bool csv = false;
  bool degrees = true;
  long count = 0;
  std::vector<std::string> joints;
  std::vector<std::string> activities;

  void pose(const lcm::ReceiveBuffer*, const std::string&, const imupose::pose_t* p) {
    ++count;
    if (csv) {
      std::printf("pose,%lld,%lld,%d,%d,%d,%d,%d,%.17g,%d", static_cast<long long>(p->seq),
                  static_cast<long long>(p->utime), p->status, p->degraded_sites, p->frame_class,
                  p->window_class, p->latency_us, p->num_variance > 0 ? p->variance[0] : 0.0, p->num_joints);
      for (double a : p->joint_angles) std::printf(",%.17g", a);
      std::printf("\n");
    } else {
      std::string act = p->window_class >= 0 && static_cast<std::size_t>(p->window_class) < activities.size()
                            ? activities[static_cast<std::size_t>(p->window_class)]
                            : std::to_string(p->window_class);
      std::printf("seq %lld  activity %s  latency %d us%s%s  ", static_cast<long long>(p->seq), act.c_str(),
                  p->latency_us, (p->status & imupose::pose_t::STATUS_DEGRADED) ? "  DEGRADED" : "",
                  (p->status & imupose::pose_t::STATUS_CALIBRATING) ? "  CALIBRATING" : "");
      const int shown = std::min(p->num_joints, 6);
      for (int j = 0; j < shown; ++j) {
        const std::string name = static_cast<std::size_t>(j) < joints.size()
                                     ? joints[static_cast<std::size_t>(j)]
                                     : "j" + std::to_string(j);
        std::printf(" %s=%.1f%s", name.c_str(),
                    degrees ? p->joint_angles[static_cast<std::size_t>(j)] * 180.0 / M_PI
                            : p->joint_angles[static_cast<std::size_t>(j)],
                    degrees ? "deg" : "rad");
      }
      if (p->num_joints > shown) std::printf(" ... (%d joints)", p->num_joints);
      std::printf("\n");
    }
    std::fflush(stdout);
  }
  void frame(const lcm::ReceiveBuffer*, const std::string&, const imupose::sensor_frame_t* f) {
    std::printf("frame,%lld,%lld,%d,%d", static_cast<long long>(f->seq), static_cast<long long>(f->utime),
                f->degraded_sites, f->num_sites);
    for (int s = 0; s < f->num_sites; ++s)
      std::printf(",%.17g,%.17g,%.17g", f->yaw[static_cast<std::size_t>(s)],
                  f->pitch[static_cast<std::size_t>(s)], f->roll[static_cast<std::size_t>(s)]);
    for (int s = 0; s < f->num_sites; ++s) std::printf(",%d", f->age_us[static_cast<std::size_t>(s)]);
    std::printf("\n");
    std::fflush(stdout);
  }
  void skeleton(const lcm::ReceiveBuffer*, const std::string&, const imupose::skeleton_t* s) {
    if (joints.empty() && !csv)
      std::printf("model %s: %d joints, %d activities, sites:%s\n", s->model_id.c_str(), s->num_joints,
                  s->num_activities,
                  [&] {
                    std::string x;
                    for (const auto& n : s->site_names) x += " " + n;
                    return x;
                  }()
                      .c_str());
    joints = s->joint_names;
    activities = s->activity_names;
  }
  void status(const lcm::ReceiveBuffer*, const std::string&, const imupose::status_t* s) {
    if (csv) {
      std::printf("status,%lld,%lld,%lld,%d,%d", static_cast<long long>(s->utime),
                  static_cast<long long>(s->frames_published), static_cast<long long>(s->frames_degraded),
                  s->calibrating, s->num_sensors);
      for (int i = 0; i < s->num_sensors; ++i) {
        const auto k = static_cast<std::size_t>(i);
        std::printf(",%s,%d,%lld,%lld,%lld,%lld,%lld", s->sensor_names[k].c_str(), s->sensor_state[k],
                    static_cast<long long>(s->packets[k]), static_cast<long long>(s->corrupt_packets[k]),
                    static_cast<long long>(s->skipped_bytes[k]), static_cast<long long>(s->read_errors[k]),
                    static_cast<long long>(s->reconnects[k]));
      }
      std::printf("\n");
      std::fflush(stdout);
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"posesub: print live imupose poses from LCM (imupose.pose_t)"};
  std::string url;
  std::string pose_channel = "IMUPOSE_POSE";
  std::string sensor_channel = "IMUPOSE_SENSORS";
  std::string status_channel = "IMUPOSE_STATUS";
  std::string skeleton_channel = "IMUPOSE_SKELETON";
  long max_count = 0;
  double timeout_s = 0;
  bool csv = false;
  bool frames = false;
  bool status = false;
  bool radians = false;
  app.add_option("--url", url, "LCM URL (default: LCM_DEFAULT_URL or LCM's default)");
  app.add_option("--channel", pose_channel, "pose channel")->capture_default_str();
  app.add_option("--sensor-channel", sensor_channel, "sensor_frame_t channel (with --frames)")
      ->capture_default_str();
  app.add_option("--status-channel", status_channel, "status channel (with --status)")->capture_default_str();
  app.add_option("--skeleton-channel", skeleton_channel, "skeleton channel")->capture_default_str();
  app.add_option("-n,--count", max_count, "exit after this many poses (0: run until interrupted)");
  app.add_option("--timeout", timeout_s, "exit after this many seconds (0: no limit)");
  app.add_flag("--csv", csv, "machine-readable lines, full precision");
  app.add_flag("--frames", frames, "also print the sensor frames (imupose.sensor_frame_t)");
  app.add_flag("--status", status, "also print status messages (with --csv)");
  app.add_flag("--radians", radians, "text mode: angles in radians");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "posesub: cannot create LCM instance for '%s'\n", url.c_str());
    return 1;
  }
  Printer printer;
  printer.csv = csv;
  printer.degrees = !radians;
  lcm.subscribe(pose_channel, &Printer::pose, &printer);
  lcm.subscribe(skeleton_channel, &Printer::skeleton, &printer);
  if (frames) lcm.subscribe(sensor_channel, &Printer::frame, &printer);
  if (status) lcm.subscribe(status_channel, &Printer::status, &printer);
  if (csv) std::printf("ready\n");
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  while (g_stop == 0) {
    if (max_count > 0 && printer.count >= max_count) break;
    if (timeout_s > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= timeout_s)
      break;
    lcm.handleTimeout(50);
  }
  return 0;
}
