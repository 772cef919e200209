// Body model YAML files (models/body/*.yaml, schema in models/body/README.md), read with
// io/yaml_reader.hpp, and auto-detection of the shipped body model that fits a skeleton.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "imupose/motion/body_model.hpp"
#include "imupose/motion/bvh.hpp"

namespace imupose::io {

/// Loads and validates a body model. Throws Error when the file cannot be read and FormatError
/// listing every problem (each naming the file and the key, e.g. "joints[3].dofs[1].component")
/// when it is malformed or does not define exactly BodyModel::kNumDofs dofs.
[[nodiscard]] BodyModel load_body_model(const std::filesystem::path& path);

/// Parses body-model YAML text; `source` names it in messages ("body model <source>: N problem(s):").
/// A missing "%YAML" header is added.
[[nodiscard]] BodyModel parse_body_model(const std::string& yaml_text, const std::string& source = "<yaml>");

/// The folders default_body_model_dir() considers, in order: $IMUPOSE_BODY_MODEL_DIR (only when
/// set and non-empty), the source tree's models/body (a build tree), the configured install
/// prefix's <datadir>/imupose/body, and the same relative to the running executable
/// (<exe dir>/<bindir-to-datadir>/imupose/body), which finds the models of a prefix that was
/// chosen at install time (`cmake --install --prefix`) or moved afterwards.
[[nodiscard]] std::vector<std::filesystem::path> body_model_dir_candidates();

/// Where the shipped body models live: $IMUPOSE_BODY_MODEL_DIR when set (as given, even if it
/// does not exist, so that a wrong value fails naming it), else the first existing folder of
/// body_model_dir_candidates(); when none exists, the configured install path.
[[nodiscard]] std::filesystem::path default_body_model_dir();

struct BodyModelMatch {
  std::filesystem::path path;
  BodyModel model;
};

/// The body model in `dir` (*.yaml) that fits `skeleton` (every joint it names exists); when
/// several fit, the one naming the most joints. Unreadable/malformed files are skipped (their
/// messages go to `problems` if given). nullopt when none fits.
[[nodiscard]] std::optional<BodyModelMatch> detect_body_model(
    const Skeleton& skeleton, const std::filesystem::path& dir = default_body_model_dir(),
    std::vector<std::string>* problems = nullptr);

}  // namespace imupose::io
