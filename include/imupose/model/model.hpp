// The trained model as one object: metadata (what the inputs and outputs mean), one GP per activity,
// the activity classifier (one-vs-all SVM, svm_model.hpp) and the activity-window settings
// (activity_window.hpp). It is what the binary model file (model_file.hpp, format in models/README.md)
// stores and what an Estimator (estimator.hpp) loads.
//
// The classifier (section kind 3) and the window settings (section kind 4) are optional members: a
// single-activity model needs neither, and an Estimator uses WindowSettings{} when none is stored.
// So is the person's body skeleton (section kind 5, body_skeleton.hpp): what the angles drive, for
// viewers, BVH export and joint-position errors; prediction does not use it.
// So are the per-joint uncertainty factors (section kind 6, joint_uncertainty.hpp): without them an
// Estimator publishes the shared predictive variance of Eq. 4, as before they existed.
// Sections this build does not know and that are flagged optional are kept verbatim in
// `unknown_sections`, so loading and re-saving a file written by a newer build loses nothing.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "imupose/core/error.hpp"
#include "imupose/learn/activity_window.hpp"
#include "imupose/learn/gp_model.hpp"
#include "imupose/learn/joint_uncertainty.hpp"
#include "imupose/learn/svm_model.hpp"
#include "imupose/motion/body_skeleton.hpp"

namespace imupose {

struct ModelMetadata {
  std::vector<std::string> feature_names;  ///< GP input names in input order (d), e.g. "l_wrist.pitch"
  std::string
      feature_representation;  ///< how sensor orientations become features: "pitch_roll", "gravity", ...
  std::vector<std::string> sensor_sites;  ///< body sites carrying a sensor, e.g. "l_wrist"
  std::vector<std::string> joint_names;   ///< GP output names in output order (D), e.g. "lknee.rx"
  std::string body_model;                 ///< name of the body model the outputs belong to
  std::string units = "rad";              ///< units of the outputs (and angle features)
  double sample_rate_hz = 0.0;            ///< training frame rate, 0 if unknown
  std::string tool;                       ///< creating tool, e.g. "posetrain"
  std::string tool_version;               ///< its version, e.g. "0.1.0"
  std::vector<std::pair<std::string, std::string>> extra;  ///< free-form key/value pairs
};

/// A section of a kind this build does not interpret, kept verbatim (see model_file.hpp).
struct RawSection {
  std::uint32_t kind = 0;
  std::uint32_t flags = 0;
  std::vector<std::uint8_t> payload;
};

struct Model {
  ModelMetadata metadata;
  std::vector<GpModel> activities;     ///< one GP per activity, all with the same input and output dimension
  std::optional<SvmModel> classifier;  ///< activity classifier: one class per activity GP (by name)
  std::optional<WindowSettings> window;         ///< how classifications become activity weights
  std::optional<BodySkeleton> body;             ///< the person's skeleton the outputs drive
  std::optional<JointUncertainty> uncertainty;  ///< per-joint variance factors, low-confidence default
  std::vector<RawSection> unknown_sections;

  [[nodiscard]] Eigen::Index input_dim() const noexcept {
    return activities.empty() ? 0 : activities.front().input_dim();
  }
  [[nodiscard]] Eigen::Index output_dim() const noexcept {
    return activities.empty() ? 0 : activities.front().output_dim();
  }
  /// The GP of `activity`, or nullptr.
  [[nodiscard]] const GpModel* find(const std::string& activity) const noexcept {
    for (const auto& a : activities)
      if (a.activity == activity) return &a;
    return nullptr;
  }

  /// Throws InvalidArgument unless the model is complete and consistent: at least one activity, unique
  /// non-empty activity names, equal dimensions across activities, each GP valid, names (when given)
  /// matching the dimensions and each listed once, sensor sites unique, finite sample rate >= 0.
  void validate() const {
    if (activities.empty()) throw InvalidArgument("Model: no activity GP");
    for (std::size_t i = 0; i < activities.size(); ++i) {
      const GpModel& g = activities[i];
      if (g.activity.empty())
        throw InvalidArgument("Model: activity " + std::to_string(i) + " has an empty name");
      for (std::size_t j = 0; j < i; ++j)
        if (activities[j].activity == g.activity)
          throw InvalidArgument("Model: activity '" + g.activity + "' appears twice");
      g.validate();
      if (g.input_dim() != input_dim() || g.output_dim() != output_dim())
        throw InvalidArgument("Model: activity '" + g.activity + "' has " + std::to_string(g.input_dim()) +
                              " inputs / " + std::to_string(g.output_dim()) + " outputs, activity '" +
                              activities.front().activity + "' has " + std::to_string(input_dim()) + " / " +
                              std::to_string(output_dim()));
    }
    const auto& md = metadata;
    if (!md.feature_names.empty() && static_cast<Eigen::Index>(md.feature_names.size()) != input_dim())
      throw InvalidArgument("Model: " + std::to_string(md.feature_names.size()) + " feature names for " +
                            std::to_string(input_dim()) + " inputs");
    require_unique(md.sensor_sites, "sensor site");
    require_unique(md.feature_names, "feature name");
    require_unique(md.joint_names, "joint name");
    if (!md.joint_names.empty() && static_cast<Eigen::Index>(md.joint_names.size()) != output_dim())
      throw InvalidArgument("Model: " + std::to_string(md.joint_names.size()) + " joint names for " +
                            std::to_string(output_dim()) + " outputs");
    if (!std::isfinite(md.sample_rate_hz) || md.sample_rate_hz < 0)
      throw InvalidArgument("Model: sample rate must be finite and >= 0 (0 = unknown)");
    if (classifier) {
      classifier->validate();
      if (classifier->dim() != input_dim())
        throw InvalidArgument("Model: classifier takes " + std::to_string(classifier->dim()) +
                              " features, the GPs " + std::to_string(input_dim()));
      if (classifier->num_classes() != static_cast<Eigen::Index>(activities.size()))
        throw InvalidArgument("Model: classifier has " + std::to_string(classifier->num_classes()) +
                              " classes for " + std::to_string(activities.size()) + " activity GPs");
      for (const auto& name : classifier->class_names)
        if (find(name) == nullptr)
          throw InvalidArgument("Model: classifier class '" + name + "' has no activity GP");
    }
    if (window) window->validate();
    if (uncertainty) {
      std::vector<std::string> names;
      for (const auto& g : activities) names.push_back(g.activity);
      uncertainty->validate(names, output_dim());
    }
    if (body) {
      body->validate();
      if (body->num_dofs() != output_dim())
        throw InvalidArgument("Model: body skeleton has " + std::to_string(body->num_dofs()) + " dofs for " +
                              std::to_string(output_dim()) + " outputs");
      if (!md.joint_names.empty() && body->dof_names() != md.joint_names)
        throw InvalidArgument("Model: body skeleton dof names differ from the joint names");
    }
  }

  /// Throws InvalidArgument naming the first empty or repeated entry of `names`: a site (or feature)
  /// listed twice would make frame assembly wait for a reading that never comes under its own name.
  static void require_unique(const std::vector<std::string>& names, const std::string& what) {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i].empty()) throw InvalidArgument("Model: " + what + " " + std::to_string(i) + " is empty");
      for (std::size_t j = 0; j < i; ++j)
        if (names[j] == names[i])
          throw InvalidArgument("Model: " + what + " '" + names[i] + "' appears twice");
    }
  }
};

}  // namespace imupose
