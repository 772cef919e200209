// poseserver built for tests: the real command line and daemon (server/cli.hpp), the HID input linked
// against the fake hidapi (devices scripted through IMUPOSE_FAKE_HID_SCRIPT, see tests/fakes/
// fake_hidapi.hpp). Model files are loaded by the production loader (imupose::Estimator), except the
// text "fake-model ..." files of tests/support/fake_estimator.hpp, which give the fake estimator.
#include <fstream>
#include <string>

#include "sensors/hid/hid_source_factory.hpp"
#include "server/builtin_source_factories.hpp"
#include "server/cli.hpp"
#include "server/model_loader.hpp"
#include "support/fake_estimator.hpp"

int main(int argc, char** argv) {
  using namespace imupose;
  const server::EstimatorLoader loader = [](const std::string& path) {
    std::string magic;
    std::ifstream(path) >> magic;
    return magic == "fake-model" ? test::load_fake_model(path) : server::load_model_estimator(path);
  };
  sensors::SourceFactories factories = server::builtin_source_factories();
  factories.merge(sensors::hid::hid_source_factories());
  return server::poseserver_main(argc, argv, loader, factories);
}
