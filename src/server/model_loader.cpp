#include "server/model_loader.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>

#include "imupose/core/error.hpp"
#include "imupose/learn/estimator.hpp"
#include "imupose/model/detail/crc32.hpp"
#include "imupose/model/model_file.hpp"
#include "io/body_skeleton_file.hpp"

namespace imupose::server {

namespace {

/// imupose::Estimator (Eq. 7) behind the daemon's FrameEstimator seam.
class ModelEstimator final : public FrameEstimator {
 public:
  ModelEstimator(Model model, ModelInfo info, const EstimatorOptions& options)
      : info_(std::move(info)),
        est_(std::move(model.activities), std::move(model.classifier),
             model.window.value_or(WindowSettings{}), options, model.uncertainty) {
    set_joint_variance(options.joint_variance);
  }

  const ModelInfo& info() const noexcept override { return info_; }
  void reset() noexcept override { est_.reset(); }
  bool update(const Eigen::Ref<const Eigen::VectorXd>& x, PoseOutput& out) noexcept override {
    if (!est_.update(x)) return false;
    out.mean = est_.mean();  // same size: a copy, no allocation
    if (out.variance.size() > 1)
      out.variance = est_.joint_variance();  // same size: a copy, no allocation
    else
      out.variance(0) = est_.variance();
    out.uncertainty = est_.uncertainty();
    out.activity_weights = est_.weights();
    out.frame_class = static_cast<int>(est_.frame_class());
    out.window_class = static_cast<int>(est_.window_class());
    return true;
  }

  // output.variance: false must save the O(M^2) solve per active GP, not just hide its result.
  void set_compute_variance(bool on) override { est_.set_variance(on); }
  bool computes_variance() const noexcept override { return est_.options().variance; }
  void set_joint_variance(bool on) override {
    est_.set_joint_variance(on);
    const bool per_joint = on && est_.joint_factors().size() > 0;
    info_.variance_dim = per_joint ? static_cast<int>(est_.output_dim()) : 1;
  }

 private:
  ModelInfo info_;
  Estimator est_;
};

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path + ": cannot open the model file");
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

std::unique_ptr<FrameEstimator> load_model_estimator(const std::string& path, bool variance,
                                                     bool joint_variance) {
  const std::vector<std::uint8_t> bytes = read_bytes(path);
  Model model = model_from_bytes(bytes, path);  // FormatError naming section/offset
  const ModelMetadata& md = model.metadata;
  ModelInfo info;
  char crc[16];
  std::snprintf(crc, sizeof crc, "%08x", detail::crc32(bytes.data(), bytes.size()));
  const auto slash = path.rfind('/');
  info.id = (slash == std::string::npos ? path : path.substr(slash + 1)) + " crc32=" + crc;
  if (md.feature_representation.empty())
    throw FormatError(
        path +
        ": the model records no sensor feature representation (metadata feature_representation): "
        "poseserver cannot compute its inputs from sensor orientations");
  try {
    info.representation = parse_feature_representation(md.feature_representation);
  } catch (const InvalidArgument& e) {
    throw FormatError(path + ": metadata feature_representation: " + e.what());
  }
  if (md.sensor_sites.empty())
    throw FormatError(path + ": the model records no sensor sites (metadata sensor_sites)");
  info.site_names = md.sensor_sites;
  info.input_dim = static_cast<int>(model.input_dim());
  // The daemon computes x in SensorFeatures order; the model's inputs must be exactly that.
  if (!md.feature_names.empty() && md.feature_names != feature_names(md.sensor_sites, info.representation)) {
    std::string expect;
    for (const auto& n : feature_names(md.sensor_sites, info.representation))
      expect += (expect.empty() ? "" : ", ") + n;
    throw FormatError(path + ": metadata feature_names are not in the order poseserver computes them (" +
                      expect + ")");
  }
  const auto d = static_cast<Eigen::Index>(model.output_dim());
  info.joint_names = md.joint_names;
  if (info.joint_names.empty())
    for (Eigen::Index j = 0; j < d; ++j) info.joint_names.push_back("y" + std::to_string(j));
  for (const auto& a : model.activities) info.activity_names.push_back(a.activity);
  info.body = io::model_body(model);
  for (const auto& kv : md.extra) {
    if (kv.first != "roll_centres") continue;
    // Optional: per-site roll centres (radians, comma-separated), see sensor_features.hpp.
    std::vector<double> c;
    std::stringstream ss(kv.second);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0')
        throw FormatError(path + ": metadata roll_centres: '" + cell + "' is not a number");
      c.push_back(v);
    }
    if (c.size() != md.sensor_sites.size())
      throw FormatError(path + ": metadata roll_centres: " + std::to_string(c.size()) + " values for " +
                        std::to_string(md.sensor_sites.size()) + " sites");
    info.roll_centres = Eigen::Map<const Eigen::VectorXd>(c.data(), static_cast<Eigen::Index>(c.size()));
  }
  info.variance_dim = 1;  // set_joint_variance() makes it the joint count when the model has factors
  if (model.uncertainty) info.low_confidence_sigma = model.uncertainty->low_confidence_sigma;
  EstimatorOptions opt;
  opt.variance = variance;  // pose_t carries the blended predictive variance (Eq. 4 per active GP)
  opt.joint_variance = joint_variance;
  try {
    return std::make_unique<ModelEstimator>(std::move(model), std::move(info), opt);
  } catch (const InvalidArgument& e) {
    throw FormatError(path + ": " + e.what());
  }
}

}  // namespace imupose::server
