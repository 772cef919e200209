// libFuzzer entry point for the model-file loader: any byte string must either load into a model that
// passes Model::validate() and predicts finite values, or be rejected with FormatError. Anything else
// (a crash, a sanitizer report, another exception type escaping) is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "imupose/learn/estimator.hpp"
#include "imupose/model/model_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const imupose::Model model = imupose::model_from_bytes(data, size, "fuzz");
    model.validate();
    // A loaded model must be usable: one allocation-free prediction per activity.
    for (const auto& gp : model.activities) {
      imupose::GpScratch scratch(gp);
      Eigen::VectorXd out(gp.output_dim());
      double var = 0;
      if (!imupose::predict_frame(gp, Eigen::VectorXd::Zero(gp.input_dim()), out, scratch, &var))
        std::abort();
    }
    // With a classifier (or a single GP) the model must drive an Estimator: one frame through SVM,
    // window and blend, returning finite values.
    if (model.classifier || model.activities.size() == 1) {
      imupose::EstimatorOptions variance;
      variance.variance = true;  // with per-joint factors (section 6) the per-joint variance too
      imupose::Estimator est(model, variance);
      if (!est.update(Eigen::VectorXd::Zero(model.input_dim())) || !est.mean().allFinite() ||
          !est.joint_variance().allFinite() || !std::isfinite(est.uncertainty()))
        std::abort();
    }
    // Saving a loaded model and loading it again is a fixed point (nothing lost, nothing invented).
    const std::vector<std::uint8_t> once = imupose::model_to_bytes(model);
    if (imupose::model_to_bytes(imupose::model_from_bytes(once, "fuzz-resaved")) != once) std::abort();
  } catch (const imupose::FormatError&) {
    // rejected: fine
  }
  return 0;
}
