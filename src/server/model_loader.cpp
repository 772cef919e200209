#include "server/model_loader.hpp"

#include "imupose/error.hpp"

namespace imupose::server {

// Placeholder until the model file reader (model_file.hpp) and imupose::Estimator (estimator.hpp) are
// in the header library: fail loudly, as a corrupt model would, rather than estimate anything.
std::unique_ptr<FrameEstimator> load_model_estimator(const std::string& path) {
  throw FormatError(path +
                    ": this build cannot load model files yet (imupose::Estimator / model_file.hpp missing)");
}

}  // namespace imupose::server
