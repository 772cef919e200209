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

/// One file of the report: its name in the report folder and its content.
struct ReportFile {
  std::string name, content;
};
/// report.json (when `with_json`), the SVG plots of the experiments that ran, and report.md.
std::vector<ReportFile> study_report_files(const StudyResult& study, bool with_json = true);

/// Writes study_report_files() into `out_dir` (created if missing), each file atomically. Returns
/// the paths written. (poseeval stages the files in an io::OutputSet instead, so that a run writes
/// all of them or none.)
std::vector<std::string> write_study_report(const StudyResult& study, const std::string& out_dir);

}  // namespace imupose::eval
