// Writes poseeval's outputs from the study's JSON: report.md (tables with the paper's / the reference
// run's numbers beside ours), report.json (every number) and the SVG plots.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace imupose::eval {

/// The report as markdown (links the SVG files written by write_study_report by relative name).
std::string study_markdown(const nlohmann::json& study);

/// Writes report.md, report.json and the SVG plots into `out_dir` (created if missing). Returns the
/// paths written.
std::vector<std::string> write_study_report(const nlohmann::json& study, const std::string& out_dir);

}  // namespace imupose::eval
