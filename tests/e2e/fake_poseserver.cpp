// poseserver with the test estimator (tests/support/fake_estimator.hpp) instead of the model-file
// loader: the daemon's whole I/O path (ptys, RVC, frames, LCM, signals, reload) is exercised by the
// fault tests independently of the model code. Same CLI and exit codes as poseserver.
#include "server/builtin_source_factories.hpp"
#include "server/cli.hpp"
#include "support/fake_estimator.hpp"

int main(int argc, char** argv) {
  return imupose::server::poseserver_main(argc, argv, imupose::test::load_fake_model,
                                          imupose::server::builtin_source_factories());
}
