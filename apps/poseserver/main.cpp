// poseserver: the real-time daemon (orientation sensors in, poses out on LCM). See docs/poseserver.md.
#include "sensors/hid/hid_devices.hpp"
#include "sensors/hid/hid_factory.hpp"
#include "server/cli.hpp"
#include "server/model_loader.hpp"

int main(int argc, char** argv) {
  // Input types beyond the built-in RVC/replay ones: USB HID sensors and the body hub.
  imupose::hid::register_hid_sensor_factory();
  return imupose::server::poseserver_main(
      argc, argv, [](const std::string& path) { return imupose::server::load_model_estimator(path); },
      [] { return imupose::hid::list_hid_devices(); });
}
