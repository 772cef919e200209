// Writes poseeval's outputs from the typed study result: report.md (tables with the reference run's and
// the paper's numbers beside ours), report.json (every number; StudyResult's JSON form, which
// `poseeval --render` reads back) and the SVG plots.
#pragma once

#include <string>
#include <vector>

#include "eval/study.hpp"

namespace imupose::eval {

/// The report as markdown (links the SVG files written by write_study_report by relative name).
std::string study_markdown(const StudyResult& study);

/// Writes report.md, report.json and the SVG plots into `out_dir` (created if missing), each file
/// atomically. Returns the paths written.
std::vector<std::string> write_study_report(const StudyResult& study, const std::string& out_dir);

}  // namespace imupose::eval
