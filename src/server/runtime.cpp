#include "server/runtime.hpp"

#include <unistd.h>

#include "imupose/core/error.hpp"
#include "sensors/source_factory.hpp"
#include "server/lcm_url.hpp"

namespace imupose::server {

void check_model_against_config(const ModelInfo& m, const ServerConfig& c) {
  const int per_site = features_per_site(m.representation);
  const int expected = static_cast<int>(c.sites.size()) * per_site;
  if (m.input_dim != expected)
    throw FormatError(c.path + ": sites: " + std::to_string(c.sites.size()) + " sites give " +
                      std::to_string(expected) + " features (" +
                      std::string(representation_name(m.representation)) + "), but the model " +
                      c.model_path + " expects " + std::to_string(m.input_dim));
  if (!m.site_names.empty() && m.site_names != c.sites) {
    std::string ms;
    for (const auto& s : m.site_names) ms += (ms.empty() ? "" : ", ") + s;
    throw FormatError(c.path + ": sites: must list the model's sites in its order: [" + ms + "] (model " +
                      c.model_path + ")");
  }
  if (m.joint_names.empty()) throw FormatError(c.model_path + ": the model has no joints");
  if (m.roll_centres.size() != 0 && m.roll_centres.size() != static_cast<Eigen::Index>(c.sites.size()))
    throw FormatError(c.model_path + ": roll centres for " + std::to_string(m.roll_centres.size()) +
                      " sites, config has " + std::to_string(c.sites.size()));
}

Eigen::Matrix3Xd reference_matrix(const ServerConfig& c) {
  Eigen::Matrix3Xd ref = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(c.sites.size()));
  for (const auto& kv : c.calibration.reference_ypr) {
    const int i = c.site_index(kv.first);
    if (i >= 0) ref.col(i) = Eigen::Vector3d(kv.second[0], kv.second[1], kv.second[2]);
  }
  return ref;
}

Runtime::Runtime(ServerConfig config, std::unique_ptr<FrameEstimator> estimator)
    : cfg(std::move(config)),
      est(std::move(estimator)),
      assembler(FrameAssembler::Settings{static_cast<int>(cfg.sites.size()), cfg.timeouts.degraded_us,
                                         cfg.timeouts.hold_us}),
      calibration(reference_matrix(cfg)),
      features(est->info().representation, static_cast<int>(cfg.sites.size())) {
  const ModelInfo& m = est->info();
  if (m.roll_centres.size() != 0) features.set_roll_centres(m.roll_centres);
  if (cfg.output.trigger == TriggerMode::kMaster) master_site = cfg.site_index(cfg.output.master_site);
  frame = assembler.make_frame();
  corrected = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(cfg.sites.size()));
  x = Eigen::VectorXd::Zero(features.dimension());
  out = est->make_output();
  // The model's default is stated for its per-joint variance; with the shared one only a configured
  // threshold applies.
  const bool per_joint = m.variance_dim > 1;
  low_confidence_sigma = !cfg.output.variance              ? 0.0
                         : cfg.output.low_confidence_sigma ? *cfg.output.low_confidence_sigma
                         : per_joint                       ? m.low_confidence_sigma
                                                           : 0.0;
  samples.reserve(4096);
}

std::unique_ptr<Runtime> build_runtime(const std::string& config_path, const ServerOptions& options,
                                       LcmLink::CalibrateHandler on_calibrate) {
  ServerConfig cfg = load_server_config(config_path);
  if (!options.lcm_url_override.empty()) {
    if (const std::string problem = lcm_url_problem(options.lcm_url_override); !problem.empty())
      throw InvalidArgument("--lcm-url: " + problem);
    cfg.lcm.url = options.lcm_url_override;
  }
  std::unique_ptr<FrameEstimator> est = options.loader(cfg.model_path);
  if (!est) throw FormatError(cfg.model_path + ": the model could not be loaded");
  check_model_against_config(est->info(), cfg);
  est->set_compute_variance(cfg.output.variance);
  est->set_joint_variance(cfg.output.joint_variance);
  auto r = std::make_unique<Runtime>(std::move(cfg), std::move(est));
  for (const sensors::SourceSpec& spec : r->cfg.sensors)
    r->slots.emplace_back(sensors::make_source(spec, options.source_factories, *options.clock),
                          spec.site_indices, r->cfg.timeouts);
  if (!r->cfg.calibration.file.empty() && ::access(r->cfg.calibration.file.c_str(), R_OK) == 0) {
    r->calibration.load(r->cfg.calibration.file, r->cfg.sites);  // a corrupt file is a config error
  }
  r->lcm = std::make_unique<LcmLink>(options.lcm, r->cfg, r->est->info(), r->out);
  r->lcm->subscribe_calibrate(std::move(on_calibrate));
  r->poll_set.reserve(r->slots.size() + 4);
  r->slot_ready.assign(r->slots.size(), 0);
  return r;
}

}  // namespace imupose::server
