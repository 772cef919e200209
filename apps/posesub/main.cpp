// posesub: prints live imupose poses (and optionally the sensor frames and status) from LCM.
//
// Text mode (default) is for people; --csv prints one line per message with full double precision
// (%.17g, exact round trip), which the end-to-end tests parse:
//   pose,<seq>,<utime>,<status>,<degraded_sites>,<frame_class>,<window_class>,<latency_us>,<variance0>,<n>,<angle_0..n-1>,<m>,<variance_0..m-1>
//     (variance0 = the first variance, kept in its place for older parsers; m = num_variance: 1 shared,
//     else one per joint; status bit 16 = STATUS_LOW_CONFIDENCE)
//   frame,<seq>,<utime>,<degraded_sites>,<n_sites>,<yaw,pitch,roll per site>,<age_us per site>
//   status,<utime>,<frames_published>,<frames_degraded>,<calibrating>,<n>,<name,state,packets,corrupt,skipped,read_errors,reconnects
//   per sensor>,<m>,<site,site_state per body site>   (site_state: 0 ok, 1 degraded, 2 missing)
//   gap,<last seq>,<seq>,<missed>   poses whose seq numbers never arrived (dropped on the network or
//                                   never published), before the pose line that reveals them
// At exit a summary on stderr counts the poses received and the gaps.
#include <poll.h>
#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include "imupose/pose_t.hpp"
#include "imupose/sensor_frame_t.hpp"
#include "imupose/skeleton_t.hpp"
#include "imupose/status_t.hpp"

#include "cli/numeric_option.hpp"
#include "cli/tool_main.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <optional>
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
  std::optional<std::int64_t> last_seq;
  long gaps = 0;
  std::int64_t missed = 0;

  // A forward jump of seq is a gap; a smaller seq is a restarted server, whose numbering starts anew.
  std::string check_sequence(std::int64_t seq) {
    std::string note;
    if (last_seq && seq > *last_seq + 1) {
      const std::int64_t n = seq - *last_seq - 1;
      ++gaps;
      missed += n;
      if (csv)
        std::printf("gap,%lld,%lld,%lld\n", static_cast<long long>(*last_seq), static_cast<long long>(seq),
                    static_cast<long long>(n));
      else
        note = "  (gap: " + std::to_string(n) + " missed)";
    } else if (last_seq && seq <= *last_seq && !csv) {
      note = "  (sequence restarted)";
    }
    last_seq = seq;
    return note;
  }
  std::vector<std::string> joints;
  std::vector<std::string> activities;

  void pose(const lcm::ReceiveBuffer*, const std::string&, const imupose::pose_t* p) {
    ++count;
    const std::string gap_note = check_sequence(p->seq);
    if (csv) {
      std::printf("pose,%lld,%lld,%d,%d,%d,%d,%d,%.17g,%d", static_cast<long long>(p->seq),
                  static_cast<long long>(p->utime), p->status, p->degraded_sites, p->frame_class,
                  p->window_class, p->latency_us, p->num_variance > 0 ? p->variance[0] : 0.0, p->num_joints);
      for (double a : p->joint_angles) std::printf(",%.17g", a);
      std::printf(",%d", p->num_variance);
      for (double v : p->variance) std::printf(",%.17g", v);
      std::printf("\n");
    } else {
      std::string act = p->window_class >= 0 && static_cast<std::size_t>(p->window_class) < activities.size()
                            ? activities[static_cast<std::size_t>(p->window_class)]
                            : std::to_string(p->window_class);
      std::printf("seq %lld%s  activity %s  latency %d us%s%s%s  ", static_cast<long long>(p->seq),
                  gap_note.c_str(), act.c_str(), p->latency_us,
                  (p->status & imupose::pose_t::STATUS_DEGRADED) ? "  DEGRADED" : "",
                  (p->status & imupose::pose_t::STATUS_CALIBRATING) ? "  CALIBRATING" : "",
                  (p->status & imupose::pose_t::STATUS_LOW_CONFIDENCE) ? "  LOW_CONFIDENCE" : "");
      const int shown = std::min(p->num_joints, 6);
      for (int j = 0; j < shown; ++j) {
        const std::string name = static_cast<std::size_t>(j) < joints.size()
                                     ? joints[static_cast<std::size_t>(j)]
                                     : "j" + std::to_string(j);
        std::printf(" %s=%.1f%s", name.c_str(),
                    degrees ? p->joint_angles[static_cast<std::size_t>(j)] * 180.0 / M_PI
                            : p->joint_angles[static_cast<std::size_t>(j)],
                    degrees ? "deg" : "rad");
        // The joint's predictive sigma: its own with a per-joint variance, else the shared one.
        if (p->num_variance > 0) {
          const double v =
              p->num_variance == p->num_joints ? p->variance[static_cast<std::size_t>(j)] : p->variance[0];
          const double sd = std::sqrt(std::max(v, 0.0));
          std::printf("±%.1f", degrees ? sd * 180.0 / M_PI : sd);
        }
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
      std::printf(",%d", s->num_sites);
      for (int i = 0; i < s->num_sites; ++i) {
        const auto k = static_cast<std::size_t>(i);
        std::printf(",%s,%d", s->body_sites[k].c_str(), s->site_state[k]);
      }
      std::printf("\n");
      std::fflush(stdout);
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  namespace cli = imupose::cli;
  CLI::App app{"posesub: print live imupose poses from LCM (imupose.pose_t)"};
  cli::standard_options(app, "posesub");
  std::string url;
  std::string pose_channel = "IMUPOSE_POSE";
  std::string sensor_channel = "IMUPOSE_SENSORS";
  std::string status_channel = "IMUPOSE_STATUS";
  std::string skeleton_channel = "IMUPOSE_SKELETON";
  std::optional<long> max_count;
  std::optional<double> timeout_s;
  bool csv = false;
  bool frames = false;
  bool status = false;
  bool radians = false;
  app.add_option("--url", url, "LCM URL (default: LCM_DEFAULT_URL or LCM's default)");
  app.add_option("--channel", pose_channel, "pose channel");
  app.add_option("--sensor-channel", sensor_channel, "sensor_frame_t channel (with --frames)");
  app.add_option("--status-channel", status_channel, "status channel (with --status)");
  app.add_option("--skeleton-channel", skeleton_channel, "skeleton channel");
  cli::add_integer(app, "-n,--count", max_count, {1, 1'000'000'000'000, ""},
                   {"unlimited", "until interrupted"}, "exit after this many poses;");
  // A year of seconds is the longest limit that still means a limit.
  cli::add_real(app, "--timeout", timeout_s, {0.001, 31'536'000.0, "s"}, {"none", "no time limit"},
                "exit after this long;");
  app.add_flag("--csv", csv, "machine-readable lines, full precision");
  app.add_flag("--frames", frames, "also print the sensor frames (imupose.sensor_frame_t)");
  app.add_flag("--status", status, "also print status messages (with --csv)");
  app.add_flag("--radians", radians, "text mode: angles in radians");
  if (const auto rc = cli::parse(app, argc, argv)) return *rc;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    // A URL the LCM library cannot open is a usage error (bad scheme, address or option).
    cli::print_error("posesub",
                     "--url '" + url + "': LCM cannot open this URL (e.g. udpm://239.255.76.67:7667?ttl=0)");
    return cli::kExitBadInput;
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
    if (max_count && printer.count >= *max_count) break;
    if (timeout_s &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= *timeout_s)
      break;
    lcm.handleTimeout(50);
  }
  std::fprintf(stderr, "posesub: %ld poses, %ld sequence gaps (%lld poses missed)\n", printer.count,
               printer.gaps, static_cast<long long>(printer.missed));
  return 0;
}
