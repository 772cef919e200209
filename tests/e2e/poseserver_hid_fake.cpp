// poseserver built for tests: the real command line and daemon (server/cli.hpp), the HID input linked
// against the fake hidapi (devices scripted through IMUPOSE_FAKE_HID_SCRIPT, see tests/fakes/
// fake_hidapi.hpp). Model files are loaded by the production loader (imupose::Estimator), except the
// text "fake-model ..." files of tests/server/fake_estimator.hpp, which give the fake estimator.
#include <fstream>
#include <string>

#include "sensors/hid/hid_factory.hpp"
#include "server/cli.hpp"
#include "server/model_loader.hpp"
#include "support/fake_estimator.hpp"

int main(int argc, char** argv) {
  imupose::hid::register_hid_sensor_factory();
  const imupose::server::EstimatorLoader loader = [](const std::string& path) {
    std::string magic;
    std::ifstream(path) >> magic;
    return magic == "fake-model" ? imupose::test::load_fake_model(path)
                                 : imupose::server::load_model_estimator(path);
  };
  return imupose::server::poseserver_main(argc, argv, loader);
}
