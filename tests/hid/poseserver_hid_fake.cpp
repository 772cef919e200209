// poseserver built for tests: the real command line and daemon (server/cli.hpp), the HID input linked
// against the fake hidapi (devices scripted through IMUPOSE_FAKE_HID_SCRIPT, see tests/fakes/
// fake_hidapi.hpp) and the fake estimator of tests/server (pose = W x + b), so that an end-to-end test
// can recompute every published pose offline.
#include "fake_estimator.hpp"
#include "sensors/hid/hid_factory.hpp"
#include "server/cli.hpp"

int main(int argc, char** argv) {
  imupose::hid::register_hid_sensor_factory();
  return imupose::server::poseserver_main(argc, argv, imupose::test::load_fake_model);
}
