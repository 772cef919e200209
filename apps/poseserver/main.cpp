// poseserver: the real-time daemon (orientation sensors in, poses out on LCM). See docs/poseserver.md.
// The one place that composes the server with the HID input.
#include "sensors/hid/hid_devices.hpp"
#include "sensors/hid/hid_source_factory.hpp"
#include "server/builtin_source_factories.hpp"
#include "server/cli.hpp"
#include "server/model_loader.hpp"

int main(int argc, char** argv) {
  using namespace imupose;
  // Input types beyond the built-in RVC/replay ones: USB HID sensors and the body hub.
  sensors::SourceFactories factories = server::builtin_source_factories();
  factories.merge(sensors::hid::hid_source_factories());
  return server::poseserver_main(
      argc, argv, [](const std::string& path) { return server::load_model_estimator(path); }, factories,
      [] { return sensors::hid::list_hid_devices(); });
}
