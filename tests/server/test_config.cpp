#include "server/config.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <string>
#include <vector>

#include "imupose/core/error.hpp"

namespace {

using namespace imupose;
using namespace imupose::server;

const char* kGood = R"(
model: models/demo.imp
sites: [left_forearm, right_forearm, left_shin, right_shin]
sensors:
  - { type: rvc_tty, site: left_forearm, path: /dev/ttyUSB0 }
  - { type: rvc_serial, site: right_forearm, usb_serial: "A1B2", baud: 115200 }
  - { type: rvc_tty, site: left_shin, path: /tmp/pty2 }
  - { type: rvc_tty, site: right_shin, path: /tmp/pty3 }
output: { trigger: master, master_site: left_shin, rate_hz: 120 }
lcm: { url: "udpm://239.255.76.67:7667?ttl=0", pose_channel: MY_POSE }
latency: { cpu_dma_latency_us: 20 }
timeouts: { degraded_ms: 30, hold_ms: 250 }
calibration:
  on_start: 1
  duration_s: 2.5
  file: cal.yaml
  reference: { left_forearm: [0, 90, 0] }
)";

std::string message_of(const std::string& yaml) {
  try {
    (void)parse_server_config(yaml, "/etc/imupose/test.yaml");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

TEST(ServerConfig, ParsesEverySection) {
  const ServerConfig c = parse_server_config(kGood, "/etc/imupose/test.yaml");
  EXPECT_EQ(c.model_path, "/etc/imupose/models/demo.imp");  // relative to the config file
  ASSERT_EQ(c.sites.size(), 4u);
  EXPECT_EQ(c.site_index("left_shin"), 2);
  ASSERT_EQ(c.sensors.size(), 4u);
  EXPECT_EQ(c.sensors[0].type, "rvc_tty");
  EXPECT_EQ(c.sensors[0].get("path"), "/dev/ttyUSB0");
  EXPECT_EQ(c.sensors[1].get("usb_serial"), "A1B2");
  EXPECT_EQ(c.sensors[1].get_int("baud", 0, 0, 1000000), 115200);
  // What a factory needs besides the params: the sites' global indices and where messages point.
  EXPECT_EQ(c.sensors[2].site_indices, std::vector<int>{2});
  EXPECT_EQ(c.sensors[2].site_count, 4u);
  EXPECT_EQ(c.sensors[2].origin, "/etc/imupose/test.yaml: sensors[2]");
  EXPECT_EQ(c.output.trigger, TriggerMode::kMaster);
  EXPECT_EQ(c.output.master_site, "left_shin");
  EXPECT_DOUBLE_EQ(c.output.rate_hz, 120.0);
  EXPECT_EQ(c.lcm.pose_channel, "MY_POSE");
  EXPECT_EQ(c.lcm.status_channel, "IMUPOSE_STATUS");  // default kept
  EXPECT_EQ(c.timeouts.degraded_us, 30000);
  EXPECT_EQ(c.timeouts.hold_us, 250000);
  EXPECT_TRUE(c.calibration.on_start);
  EXPECT_DOUBLE_EQ(c.calibration.duration_s, 2.5);
  EXPECT_EQ(c.calibration.file, "/etc/imupose/cal.yaml");
  EXPECT_EQ(c.latency.cpu_dma_latency_us, 20);
  EXPECT_EQ(parse_server_config(replace(kGood, "latency: { cpu_dma_latency_us: 20 }\n", ""), "/t.yaml")
                .latency.cpu_dma_latency_us,
            -1);  // no request unless asked for
  ASSERT_EQ(c.calibration.reference_ypr.count("left_forearm"), 1u);
  EXPECT_NEAR(c.calibration.reference_ypr.at("left_forearm")[1], EIGEN_PI / 2, 1e-15);
}

TEST(ServerConfig, VarianceKeysAndTheirDefaults) {
  const ServerConfig d = parse_server_config(kGood, "/t.yaml");
  EXPECT_TRUE(d.output.variance);
  EXPECT_TRUE(d.output.joint_variance);                     // per joint when the model has the factors
  EXPECT_FALSE(d.output.low_confidence_sigma.has_value());  // the model's default
  const ServerConfig c = parse_server_config(
      replace(kGood, "rate_hz: 120", "rate_hz: 120, joint_variance: false, low_confidence_sigma: 0.05"),
      "/t.yaml");
  EXPECT_FALSE(c.output.joint_variance);
  ASSERT_TRUE(c.output.low_confidence_sigma.has_value());
  EXPECT_DOUBLE_EQ(*c.output.low_confidence_sigma, 0.05);
  EXPECT_DOUBLE_EQ(
      *parse_server_config(replace(kGood, "rate_hz: 120", "rate_hz: 120, low_confidence_sigma: 0"), "/t.yaml")
           .output.low_confidence_sigma,
      0.0);  // 0: never
}

TEST(ServerConfig, ErrorsNameTheKey) {
  const std::string g = kGood;
  struct Case {
    std::string yaml;
    std::string expect;
  };
  const Case cases[] = {
      {replace(g, "model: models/demo.imp\n", ""), "test.yaml: model: missing"},
      {replace(g, "site: right_shin", "site: left_knee"), "sensors[3].site: unknown site 'left_knee'"},
      {replace(g, "site: right_shin", "site: left_shin"),
       "sensors[3].site: site 'left_shin' is already served by sensors[2]"},
      {replace(g, "rate_hz: 120", "rate_hz: 0"), "output.rate_hz: value 0 out of range"},
      {replace(g, "rate_hz: 120", "rate_hz: fast"),
       "output.rate_hz: found the string 'fast', expected a number"},
      {replace(g, "trigger: master", "trigger: sometimes"),
       "output.trigger: 'sometimes', expected 'rate' or 'master'"},
      {replace(g, "master_site: left_shin", "master_site: nose"), "output.master_site: unknown site 'nose'"},
      {replace(g, "hold_ms: 250", "hold_ms: 10"), "timeouts.hold_ms: shorter than timeouts.degraded_ms"},
      {replace(g, "degraded_ms: 30", "degraded_msec: 30"), "timeouts.degraded_msec: unknown key"},
      {replace(g, "on_start: 1", "on_start: perhaps"), "calibration.on_start: found the string 'perhaps'"},
      {replace(g, "[0, 90, 0]", "[0, 90]"), "calibration.reference.left_forearm: found a sequence"},
      {replace(g, "sites: [left_forearm, right_forearm, left_shin, right_shin]",
               "sites: [left_forearm, left_forearm]"),
       "sites[1]: duplicate site 'left_forearm'"},
      {replace(g, "  - { type: rvc_tty, site: right_shin, path: /tmp/pty3 }\n", ""),
       "sites[3]: site 'right_shin' is served by no sensor"},
      {replace(g, "{ type: rvc_tty, site: left_forearm, path: /dev/ttyUSB0 }",
               "{ site: left_forearm, path: /dev/ttyUSB0 }"),
       "sensors[0].type: missing"},
      {replace(g, "lcm:", "lcmm:"), "lcmm: unknown key"},
      {replace(g, "cpu_dma_latency_us: 20", "cpu_dma_latency_us: 2.5"),
       "latency.cpu_dma_latency_us: not a whole number"},
      {replace(g, "cpu_dma_latency_us: 20", "cpu_dma_latency_us: -2"),
       "latency.cpu_dma_latency_us: value -2 out of range"},
      {replace(g, "cpu_dma_latency_us: 20", "cpu_dma_us: 20"), "latency.cpu_dma_us: unknown key"},
      {"model: [1, 2\n", "test.yaml: not a valid YAML file"},
      // Passed --check-config and failed only at start-up (liblcm: provider "bogus" not found).
      {replace(g, "udpm://239.255.76.67:7667?ttl=0", "bogus://x"),
       "test.yaml: lcm.url: unknown provider 'bogus' (expected udpm, mpudpm, memq, file or tcpq)"},
      {replace(g, "udpm://239.255.76.67:7667?ttl=0", "udpm://239.255.76.67:7667?ttl=300"),
       "lcm.url: ttl '300' out of range, expected 0 .. 255"},
      {replace(g, "pose_channel: MY_POSE", "pose_channel: " + std::string(64, 'P')),
       "lcm.pose_channel: 64 characters, expected 1 .. 63"},
      {g + "on_replay_end: maybe\n",
       "on_replay_end: found the string 'maybe', expected exit or keep_running"},
      {g + "on_replay_ends: exit\n", "on_replay_ends: unknown key (did you mean 'on_replay_end'?"},
      {replace(g, "rate_hz: 120", "rate_hz: 120, low_confidence_sigma: 3.5"),
       "output.low_confidence_sigma: value 3.5 out of range"},
      {replace(g, "rate_hz: 120", "rate_hz: 120, low_confidence_sigma: -0.1"),
       "output.low_confidence_sigma: value -0.1 out of range"},
      {replace(g, "rate_hz: 120", "rate_hz: 120, low_confidence_sigma: high"),
       "output.low_confidence_sigma: found the string 'high', expected a number"},
      {replace(g, "rate_hz: 120", "rate_hz: 120, low_confidence: 0.1"), "output.low_confidence: unknown key"},
      {replace(g, "rate_hz: 120", "rate_hz: 120, joint_variance: sometimes"),
       "output.joint_variance: found the string 'sometimes'"},
  };
  for (const auto& c : cases) {
    const std::string m = message_of(c.yaml);
    EXPECT_NE(m.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in: " << m;
  }
}

TEST(ServerConfig, TtyPathsAreRelativeToTheConfigFile) {
  // The docs promise it for every relative path; a relative rvc_tty path used to follow the cwd.
  const ServerConfig c =
      parse_server_config(replace(kGood, "path: /tmp/pty3", "path: ptys/right"), "/etc/imupose/test.yaml");
  EXPECT_EQ(c.sensors[3].get("path"), "/etc/imupose/ptys/right");
  EXPECT_EQ(c.sensors[0].get("path"), "/dev/ttyUSB0");
  EXPECT_TRUE(c.exit_when_replays_end);
  EXPECT_FALSE(parse_server_config(std::string(kGood) + "on_replay_end: keep_running\n", "/t.yaml")
                   .exit_when_replays_end);
}

TEST(ServerConfig, MissingFileNamesIt) {
  try {
    (void)load_server_config("/nonexistent/poseserver.yaml");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/poseserver.yaml"), std::string::npos);
  }
}

}  // namespace
