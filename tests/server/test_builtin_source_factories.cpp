// The server's built-in sensor inputs (rvc_tty, rvc_serial, replay, lcm_log) through the injected
// factory map: params are validated without opening a device; an unknown type names the known ones.
#include "server/builtin_source_factories.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "imupose/core/error.hpp"
#include "sensors/source_factory.hpp"
#include "server/config.hpp"

namespace {

using namespace imupose;
using namespace imupose::server;

const char* kConfig = R"(
model: models/demo.imp
sites: [left_forearm, right_forearm]
sensors:
  - { type: rvc_tty, site: left_forearm, path: /dev/ttyUSB0 }
  - { type: rvc_serial, site: right_forearm, usb_serial: "A1B2", baud: 115200 }
)";

std::string message_of(const sensors::SourceSpec& spec, const sensors::SourceFactories& factories) {
  try {
    (void)sensors::make_source(spec, factories, sensors::SystemClock::instance());
  } catch (const FormatError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(BuiltinSourceFactories, ValidateParamsWithoutOpening) {
  const ServerConfig c = parse_server_config(kConfig, "/etc/imupose/test.yaml");
  const sensors::SourceFactories factories = builtin_source_factories();
  // /dev/ttyUSB0 does not exist here: constructing must not open it.
  auto src = sensors::make_source(c.sensors[0], factories, sensors::SystemClock::instance());
  ASSERT_TRUE(src);
  EXPECT_EQ(src->state(), sensors::SourceState::kClosed);
  EXPECT_EQ(src->name(), "rvc:tty:/dev/ttyUSB0");

  sensors::SourceSpec bad = c.sensors[0];
  bad.params["bauds"] = "9600";
  EXPECT_NE(message_of(bad, factories)
                .find("/etc/imupose/test.yaml: sensors[0].bauds: unknown key for type 'rvc_tty'"),
            std::string::npos)
      << message_of(bad, factories);
  bad = c.sensors[0];
  bad.params["baud"] = "12345";
  EXPECT_NE(message_of(bad, factories).find("sensors[0].baud: "), std::string::npos);
  bad = c.sensors[1];
  bad.params["port"] = "/dev/ttyUSB9";
  EXPECT_NE(message_of(bad, factories).find("sensors[1].usb_serial: give either 'port' or 'usb_serial'"),
            std::string::npos)
      << message_of(bad, factories);
}

TEST(BuiltinSourceFactories, UnknownTypeNamesTheKnownOnes) {
  sensors::SourceSpec spec = parse_server_config(kConfig, "/etc/imupose/test.yaml").sensors[0];
  spec.type = "carrier_pigeon";
  EXPECT_NE(message_of(spec, builtin_source_factories())
                .find("sensors[0].type: unknown sensor type 'carrier_pigeon' (known: lcm_log, replay, "
                      "rvc_serial, rvc_tty)"),
            std::string::npos)
      << message_of(spec, builtin_source_factories());
}

TEST(BuiltinSourceFactories, InjectedTypeIsUsedAndListed) {
  sensors::SourceSpec spec = parse_server_config(kConfig, "/etc/imupose/test.yaml").sensors[0];
  spec.type = "test_null";
  sensors::SourceFactories factories = builtin_source_factories();
  const sensors::SourceSpec* seen = nullptr;
  factories["test_null"] = [&seen](const sensors::SourceSpec& s,
                                   const sensors::Clock&) -> std::unique_ptr<sensors::SensorSource> {
    seen = &s;
    return nullptr;
  };
  EXPECT_EQ(sensors::make_source(spec, factories, sensors::SystemClock::instance()), nullptr);
  EXPECT_EQ(seen, &spec);
  spec.type = "carrier_pigeon";
  EXPECT_NE(message_of(spec, factories).find("(known: lcm_log, replay, rvc_serial, rvc_tty, test_null)"),
            std::string::npos)
      << message_of(spec, factories);
  // Nothing global: another map does not know the type.
  spec.type = "test_null";
  EXPECT_NE(message_of(spec, builtin_source_factories()).find("unknown sensor type 'test_null'"),
            std::string::npos);
}

}  // namespace
