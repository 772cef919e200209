// poseserver: the real-time daemon (orientation sensors in, poses out on LCM). See docs/poseserver.md.
#include "server/cli.hpp"
#include "server/model_loader.hpp"

int main(int argc, char** argv) {
  return imupose::server::poseserver_main(
      argc, argv, [](const std::string& path) { return imupose::server::load_model_estimator(path); });
}
